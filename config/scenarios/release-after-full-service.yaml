# Format: config/README.md.
name: release-after-full-service
description: "Starts from a fully charged train with the handle in release; full service at t = 10 s, release at t = 130 s, run to 700 s to watch the release and recharge."
# 700 s: 570 s after the release, for the cylinders to exhaust and the reservoirs to recharge
duration: 700 s
events:
  # 10 s of release first, so the start is visibly steady
  - {t: 10 s, handle: full_service}
  # 120 s after the application: the whole train has applied and lapped
  - {t: 130 s, handle: release}
