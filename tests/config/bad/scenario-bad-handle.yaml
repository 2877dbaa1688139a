# Fixture: misspelt handle name in the second event.
name: bad-handle
duration: 100 s
events:
  - {t: 10 s, handle: full_service}
  - {t: 20 s, handle: full_servce}
