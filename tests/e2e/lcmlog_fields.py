#!/usr/bin/env python3
"""Reads an lcm-logger file and prints every field of the brake_hil messages on one channel.

  lcmlog_fields.py LOG valve|stats|command   -> CSV on stdout, one row per event

lcmlog-dump (tools/lcmlog) prints only the headline columns; the e2e tests also need the
valve's penalty/timeout flags and the statistics' CAN counters, so this decodes the LCM
encodings of drivers/lcm/types/*.lcm directly (big-endian, 8-byte fingerprint first, boolean
as one byte). The layout is checked by size here and by the tests against lcmlog-dump's
decoding of the same file (CheckAgainstDump in the tests' e2e_lib.sh).
Standard library only.
"""
import struct
import sys

SYNC = 0xEDA1DA01

# valve_state_t, in declaration order.
VALVE = [
    ("utime", "q"), ("step", "q"), ("t_s", "d"), ("handle", "b"), ("service_fraction", "d"),
    ("stand_handle", "b"), ("independent_fraction", "d"), ("bail_off", "b"), ("er_kpag", "d"),
    ("mr_kpag", "d"), ("bp_head_kpag", "d"), ("p13_kpag", "d"), ("er_target_kpag", "d"),
    ("relay_state", "b"), ("cutoff_open", "b"), ("flow_kg_s", "d"), ("loco_bc_kpag", "d"),
    ("penalty_active", "b"), ("stand_timeout", "b"), ("deadline_fault", "b"),
    ("emergency", "b"),
]
COMMAND = [
    ("utime", "q"), ("frame_utime", "q"), ("step", "q"), ("counter", "b"), ("handle", "b"),
    ("service_fraction", "d"), ("independent_fraction", "d"), ("bail_off", "b"),
    ("er_kpag", "d"), ("bp_head_kpag", "d"),
]
STATS_HEAD = [
    ("utime", "q"), ("ticks", "q"), ("wakeups", "q"), ("period_s", "d"), ("budget_s", "d"),
    ("overruns", "q"), ("catchup_ticks", "q"), ("resyncs", "q"), ("deadline_faults", "q"),
    ("cpu_p50_s", "d"), ("cpu_p99_s", "d"), ("cpu_max_s", "d"), ("wall_p50_s", "d"),
    ("wall_p99_s", "d"), ("wall_max_s", "d"), ("late_p50_s", "d"), ("late_p99_s", "d"),
    ("late_p999_s", "d"), ("late_max_s", "d"), ("cpu_hist_bin_s", "d"),
]
STATS_TAIL = [
    ("can_frames", "q"), ("can_accepted", "q"), ("can_rejected_crc", "q"),
    ("can_rejected_counter", "q"), ("can_rejected_length", "q"), ("can_rejected_range", "q"),
    ("can_other_ids", "q"), ("can_error_frames", "q"), ("can_link_down_events", "q"),
    ("can_bus_off_events", "q"), ("can_link_state", "b"), ("stand_timeouts", "q"),
    ("penalties", "q"), ("ring_drops", "q"), ("lcm_publish_errors", "q"), ("can_tx_errors", "q"),
]
CHANNELS = {"valve": "BRAKE_HIL_VALVE", "stats": "BRAKE_HIL_STATS", "command": "BRAKE_HIL_COMMAND"}


def Events(path):
    with open(path, "rb") as f:
        data = f.read()
    pos = 0
    while pos + 28 <= len(data):
        sync, number, utime, clen, dlen = struct.unpack_from(">IqqII", data, pos)
        if sync != SYNC:
            raise SystemExit("%s: no sync word at byte %d" % (path, pos))
        pos += 28
        if pos + clen + dlen > len(data):
            break  # a truncated last event (the logger was stopped mid-write)
        channel = data[pos:pos + clen].decode("ascii", "replace")
        pos += clen
        yield number, utime, channel, data[pos:pos + dlen]
        pos += dlen


def Unpack(fields, payload, offset):
    fmt = ">" + "".join(t for _, t in fields)
    values = struct.unpack_from(fmt, payload, offset)
    return dict(zip((n for n, _ in fields), values)), offset + struct.calcsize(fmt)


def Decode(kind, payload):
    if kind == "valve":
        row, end = Unpack(VALVE, payload, 8)
    elif kind == "command":
        row, end = Unpack(COMMAND, payload, 8)
    else:
        row, end = Unpack(STATS_HEAD, payload, 8)
        (n,) = struct.unpack_from(">i", payload, end)
        end += 4 + 8 * n
        tail, end = Unpack(STATS_TAIL, payload, end)
        row.update(tail)
    if end != len(payload):
        raise ValueError("%d bytes, layout gives %d" % (len(payload), end))
    return row


def Rows(path, kind):
    """Every event of KIND in the log as a dict (plus event and log_utime)."""
    rows = []
    for number, utime, channel, payload in Events(path):
        if channel == CHANNELS[kind]:
            row = Decode(kind, payload)
            row["event"], row["log_utime"] = number, utime
            rows.append(row)
    return rows


def CheckAgainstDump(path, dump_csv):
    """Raises AssertionError unless this decoder and lcmlog-dump (tools/lcmlog, which checks
    the fingerprint and the exact size) agree on every valve event of the log: same events,
    steps, and ER/BP to the dump's three decimals. Returns the number of events compared."""
    import csv
    with open(dump_csv) as f:
        d = [r for r in csv.DictReader(f) if r["channel"] == CHANNELS["valve"]]
    v = Rows(path, "valve")
    assert len(d) == len(v) and v, "%d events in lcmlog-dump, %d decoded" % (len(d), len(v))
    for a, b in zip(d, v):
        assert a["decoded"] == "1", a
        assert int(a["event"]) == b["event"] and int(a["step"]) == b["step"], (a, b)
        for k in ("er_kpag", "bp_head_kpag"):
            assert abs(float(a[k]) - b[k]) <= 0.0005 + 1e-9, (k, a, b)
    return len(v)


def main():
    if len(sys.argv) != 3 or sys.argv[2] not in CHANNELS:
        raise SystemExit("usage: lcmlog_fields.py LOG valve|stats|command")
    kind = sys.argv[2]
    names = [n for n, _ in {"valve": VALVE, "command": COMMAND,
                            "stats": STATS_HEAD + STATS_TAIL}[kind]]
    out = sys.stdout
    out.write("event,log_utime," + ",".join(names) + "\n")
    for number, utime, channel, payload in Events(sys.argv[1]):
        if channel != CHANNELS[kind]:
            continue
        try:
            row = Decode(kind, payload)
        except (ValueError, struct.error) as e:
            raise SystemExit("%s: event %d on %s: cannot decode: %s" % (sys.argv[1], number,
                                                                         channel, e))
        cells = []
        for n in names:
            v = row[n]
            cells.append("%.6f" % v if isinstance(v, float) else str(v))
        out.write("%d,%d,%s\n" % (number, utime, ",".join(cells)))


if __name__ == "__main__":
    main()
