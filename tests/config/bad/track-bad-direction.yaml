# Fixture: a curve direction that is neither left nor right.
name: bad-direction
segments:
  - {type: curve, length: 100 m, grade: 0 %, radius: 500 m, direction: up, superelevation: 1 in}
