# Format: config/README.md.
name: full-service
description: "Starts from a fully charged train with the handle in release; full service at t = 10 s, held to 250 s."
# 250 s: long enough for the rear of a 100-car train to equalise after the reduction
duration: 250 s
events:
  # 10 s of release first, so the start is visibly steady
  - {t: 10 s, handle: full_service}
