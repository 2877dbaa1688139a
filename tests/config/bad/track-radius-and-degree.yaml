# Fixture: a curve given both a radius and a degree.
name: radius-and-degree
segments:
  - {type: curve, length: 100 m, grade: 0 %, radius: 500 m, degree: 3 deg, direction: left, superelevation: 1 in}
