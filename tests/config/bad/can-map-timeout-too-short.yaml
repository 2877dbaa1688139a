# Fixture: the timeout does not exceed the command period.
name: timeout-too-short
command: {id: 0x210, period: 20 ms, timeout: 20 ms}
gauges: {id: 0x310, period: 50 ms}
status: {id: 0x311, period: 50 ms}
penalty: full_service
