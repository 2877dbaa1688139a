# Fixture: events not in increasing time.
name: out-of-order
duration: 100 s
events:
  - {t: 20 s, handle: full_service}
  - {t: 10 s, handle: release}
