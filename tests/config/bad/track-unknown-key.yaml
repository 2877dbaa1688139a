# Fixture: misspelt segment key.
name: unknown-key
segments:
  - {type: tangent, length: 100 m, grade: 0 %}
  - {type: curve, length: 100 m, grade: 0 %, raduis: 500 m, direction: left, superelevation: 1 in}
