# Fixture: two spirals in a row.
name: two-spirals
segments:
  - {type: tangent, length: 100 m, grade: 0 %}
  - {type: spiral, length: 50 m, grade: 0 %}
  - {type: spiral, length: 50 m, grade: 0 %}
  - {type: curve, length: 100 m, grade: 0 %, radius: 500 m, direction: left, superelevation: 2 in}
