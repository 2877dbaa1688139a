# Fixture: a period without its unit.
name: period-no-unit
command: {id: 0x210, period: 20, timeout: 500 ms}
gauges: {id: 0x310, period: 50 ms}
status: {id: 0x311, period: 50 ms}
penalty: full_service
