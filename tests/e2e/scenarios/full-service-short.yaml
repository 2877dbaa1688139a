# Format: config/README.md. Used by tests/e2e/full_service_test.sh.
name: full-service-short
description: "Charged train in release; full service at t = 3 s, held to 10 s (the e2e test's short run)."
# 3 s of release first: the stand starts before brake-hil, which takes up to a couple of
# seconds to start under User-Mode Linux, and the comparison needs some steady release
# before the application. 7 s of full service: the ER falls most of the way to its
# full-service pressure and the head of the pipe follows.
duration: 10 s
events:
  - {t: 3 s, handle: full_service}
