# Fixture: a 40 m radius curve (the models allow 1/50 m at most).
name: too-sharp
segments:
  - {type: tangent, length: 100 m, grade: 0 %}
  - {type: spiral, length: 30 m, grade: 0 %}
  - {type: tangent, length: 100 m, grade: 0 %}
  - {type: curve, length: 100 m, grade: 0 %, radius: 40 m, direction: right, superelevation: 0 in}
