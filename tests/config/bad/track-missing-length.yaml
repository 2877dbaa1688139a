# Fixture: a segment without its length.
name: missing-length
segments:
  - {type: tangent, length: 100 m, grade: 0 %}
  - {type: tangent, grade: 0 %}
