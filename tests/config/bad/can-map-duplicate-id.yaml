# Fixture: status uses the gauges identifier.
name: duplicate-id
command: {id: 0x210, period: 20 ms, timeout: 500 ms}
gauges: {id: 0x310, period: 50 ms}
status: {id: 784, period: 50 ms}
penalty: full_service
