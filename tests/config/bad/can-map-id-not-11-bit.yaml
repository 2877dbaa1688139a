# Fixture: a 29-bit identifier where an 11-bit one is required.
name: id-not-11-bit
command: {id: 0x18FF0210, period: 20 ms, timeout: 500 ms}
gauges: {id: 0x310, period: 50 ms}
status: {id: 0x311, period: 50 ms}
penalty: full_service
