# Format: config/README.md.
name: emergency
description: "Starts from a fully charged train with the handle in release; emergency at t = 10 s, held to 120 s."
# 120 s: the emergency front and the cylinder build-up are over well before this
duration: 120 s
events:
  # 10 s of release first, so the start is visibly steady
  - {t: 10 s, handle: emergency}
