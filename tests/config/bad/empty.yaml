# Fixture: a YAML document with nothing in it (no top-level map).
