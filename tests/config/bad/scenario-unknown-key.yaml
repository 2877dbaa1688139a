# Fixture: misspelt top-level key.
name: unknown-key
durration: 100 s
events: []
