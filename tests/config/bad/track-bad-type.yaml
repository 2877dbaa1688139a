# Fixture: an unknown segment type.
name: bad-type
segments:
  - {type: vertical_curve, length: 100 m, grade: 0 %}
