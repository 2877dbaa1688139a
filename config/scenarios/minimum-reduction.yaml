# Format: config/README.md.
name: minimum-reduction
description: "Starts from a fully charged train with the handle in release; minimum reduction at t = 10 s, held to 250 s."
# 250 s: long enough for the whole train to apply (or not) after a minimum reduction
duration: 250 s
events:
  # 10 s of release first, so the start is visibly steady
  - {t: 10 s, handle: minimum_reduction}
