# Format: config/README.md. 20 s for tests/packaging/install_test.sh: full service at 5 s.
name: short-service
description: "Charged train in release; full service at t = 5 s, held to 20 s."
duration: 20 s
events:
  - {t: 5 s, handle: full_service}
