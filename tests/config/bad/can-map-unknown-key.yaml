# Fixture: misspelt key in the command map.
name: unknown-key
command: {id: 0x210, period: 20 ms, timout: 500 ms}
gauges: {id: 0x310, period: 50 ms}
status: {id: 0x311, period: 50 ms}
penalty: full_service
