# Fixture: a start heading without a unit.
name: bad-start
start: {s: 0 m, heading: 90}
segments:
  - {type: tangent, length: 100 m, grade: 0 %}
