# Format: config/README.md.
name: emergency-40mph
description: "freight-100 at 40 mph on level tangent track; emergency at t = 10 s, run to standstill."
# upper bound: the train stops well before this (the run ends at standstill)
duration: 300 s
initial_speed: 40 mph
track: ../tracks/level-tangent.yaml
until_standstill: true
events:
  # 10 s coasting in release first (throttle idle)
  - {t: 10 s, handle: emergency}
