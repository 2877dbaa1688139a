# Fixture: a grade given as a length.
name: grade-wrong-unit
segments:
  - {type: tangent, length: 100 m, grade: 1 m}
