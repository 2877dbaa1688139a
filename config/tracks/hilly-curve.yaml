# A freight main line of ~5.9 km exercising every track feature: a ruling up grade, a
# superelevated left curve with spirals each side, a down grade and a right curve.
# Sources: AREMA Manual for Railway Engineering, ch. 5 (track geometry), as commonly quoted:
# freight superelevation is held to ~4-6 in at most, typical main-line curves are 1-4 deg
# (arc definition: R = 100 ft / D), ruling grades are ~1-1.5 %, and a spiral should be at least
# 62 ft long per inch of superelevation run off (and >= 1.63 Eu V ft, Eu the unbalanced
# superelevation in in, V in mph).
name: hilly-curve
description: "tangent, 1 % up grade, 3 deg left curve with spirals, -1.2 % down grade, 2 deg right curve"
gauge: 60 in      # AREMA practice: 60 in between the rails' contact points for cant
start: {s: 0 m, x: 0 m, y: 0 m, z: 100 m, heading: 0 deg}   # assumed: 100 m datum, heading east
segments:
  # 0: approach, level tangent. assumed: 1000 m of level run before the grade.
  - {type: tangent, length: 1000 m, grade: 0 %}
  # 1: up grade. 1 %: AREMA-typical ruling grade (1-1.5 %); assumed: 1500 m long (15 m rise).
  - {type: tangent, length: 1500 m, grade: 1 %}
  # 2: entry spiral, level summit. 90 m: >= 62 ft/in x 3 in = 186 ft = 57 m and
  # >= 1.63 x 3 in x 50 mph = 245 ft = 75 m (AREMA); assumed: rounded up to 90 m.
  - {type: spiral, length: 90 m, grade: 0 %}
  # 3: left curve. 3 deg (R = 582 m): AREMA-typical main-line curve (1-4 deg); 3 in: below the
  # ~4-6 in freight maximum (AREMA); assumed: 400 m long (39 deg of turn), level.
  - {type: curve, length: 400 m, grade: 0 %, degree: 3 deg, direction: left, superelevation: 3 in}
  # 4: exit spiral, same length as the entry (symmetric run-off, AREMA practice).
  - {type: spiral, length: 90 m, grade: 0 %}
  # 5: down grade. -1.2 %: within the 1-1.5 % ruling range (AREMA); assumed: 1200 m (14.4 m fall).
  - {type: tangent, length: 1200 m, grade: -1.2 %}
  # 6: level tangent between the curves. assumed: 500 m.
  - {type: tangent, length: 500 m, grade: 0 %}
  # 7: entry spiral. 60 m: >= 62 ft/in x 2 in = 124 ft = 38 m and >= 1.63 x 2 in x 50 mph =
  # 163 ft = 50 m (AREMA); assumed: rounded up to 60 m.
  - {type: spiral, length: 60 m, grade: 0 %}
  # 8: right curve. 2 deg (R = 873 m): AREMA-typical main-line curve; 2 in: assumed, a lighter
  # cant for the flatter curve, well below the ~4-6 in maximum; assumed: 500 m long, level.
  - {type: curve, length: 500 m, grade: 0 %, radius: 873 m, direction: right, superelevation: 2 in}
  # 9: exit spiral, same as the entry (AREMA practice).
  - {type: spiral, length: 60 m, grade: 0 %}
  # 10: departure, level tangent. assumed: 500 m.
  - {type: tangent, length: 500 m, grade: 0 %}
