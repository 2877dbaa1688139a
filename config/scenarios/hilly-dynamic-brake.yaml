# Format: config/README.md.
name: hilly-dynamic-brake
description: "freight-100 over config/tracks/hilly-curve.yaml, starting over the summit curve at 25 mph: dynamic brake down the -1.2 % grade, a minimum reduction to hold the speed, release, then notch 8 on the level."
duration: 300 s
# assumed: a typical heavy-freight speed over a graded, curved main line
initial_speed: 25 mph
# the locomotive at the top of the -1.2 % grade (it starts at 3080 m), the train behind it over
# the exit spiral, the 3 deg curve, the entry spiral and the 1 % grade
start_position: 3100 m
track: ../tracks/hilly-curve.yaml
events:
  - {t: 0 s, dynamic_brake: 8}
  # the dynamic brake alone cannot hold 13,000 t on 1.2 % (1.5 MN of grade force): air too
  - {t: 30 s, handle: minimum_reduction}
  - {t: 60 s, handle: service_zone, service_fraction: 0.3}
  - {t: 150 s, handle: release}
  # on the level: power
  - {t: 200 s, dynamic_brake: 0, throttle: 8}
