# Fixture: not valid YAML (line 4 has a map value where none may start).
name: malformed
simulation: {step: 1 ms}
air: temperature: 10 degC
cars: {count: 1}
