# Fixture: a curve-only key on a tangent.
name: tangent-with-radius
segments:
  - {type: tangent, length: 100 m, grade: 0 %, radius: 500 m}
