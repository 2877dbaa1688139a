# Fixture: an empty segment list.
name: no-segments
segments: []
