# Fixture: a 12 % grade (the models allow 10 % at most).
name: steep-grade
segments:
  - {type: tangent, length: 100 m, grade: 0 %}
  - {type: tangent, length: 100 m, grade: -12 %}
