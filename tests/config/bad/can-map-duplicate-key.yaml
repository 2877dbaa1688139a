# Fixture: the gauges map twice.
name: duplicate-key
command: {id: 0x210, period: 20 ms, timeout: 500 ms}
gauges: {id: 0x310, period: 50 ms}
gauges: {id: 0x312, period: 50 ms}
status: {id: 0x311, period: 50 ms}
penalty: full_service
