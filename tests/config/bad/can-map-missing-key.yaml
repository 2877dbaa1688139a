# Fixture: status has no period.
name: missing-key
command: {id: 0x210, period: 20 ms, timeout: 500 ms}
gauges: {id: 0x310, period: 50 ms}
status: {id: 0x311}
penalty: full_service
