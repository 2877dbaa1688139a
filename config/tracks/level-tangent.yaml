# A straight, level track: the reference case (no grade or curve forces).
name: level-tangent
description: "20 km of level tangent track"
# gauge: not given, the model's default (1.5 m between rail contact points) applies.
# start: not given, s = 0 m at the origin, heading 0 deg (east, +X).
segments:
  # assumed: 20 km, longer than any brake stop of a 100-car train from mainline speed (a full
  # service stop from 50 mph takes ~1-2 km), so the train never reaches the end.
  - {type: tangent, length: 20000 m, grade: 0 %}   # assumed: level (0 %) by definition
