# Format: config/README.md. Used by tests/e2e/full_service_test.sh.
name: full-service-short
description: "Charged train in release; full service at t = 4 s, held to 12 s (the e2e test's short run)."
# 4 s of release first: the stand starts before brake-hil, which takes up to a couple of
# seconds to start under User-Mode Linux on a loaded machine, and the comparison needs some
# steady release before the application. 8 s of full service: the ER has fallen most of the
# way to its full-service pressure and the head of the pipe has followed.
duration: 12 s
events:
  - {t: 4 s, handle: full_service}
