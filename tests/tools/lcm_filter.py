#!/usr/bin/env python3
"""Copies an LCM log (.lcmlog), leaving out events: the tests' way to make logs with a
channel missing or with lost messages, without a network.

  lcm_filter.py IN OUT [--drop CHANNEL]... [--thin CHANNEL:N]...

--drop CHANNEL leaves out every event of CHANNEL; --thin CHANNEL:N keeps only every N-th
event of CHANNEL (the first, the N+1-th, ...). Event numbers are kept as they were (a log
with gaps in them is what a logger that lost datagrams writes).
Format (LCM log-file format): 28-byte big-endian header (uint32 sync 0xEDA1DA01, int64 event
number, int64 timestamp, int32 channel length, int32 data length), channel, data.
"""
import struct
import sys


def main():
    args = sys.argv[1:]
    if len(args) < 2:
        sys.exit("usage: lcm_filter.py IN OUT [--drop CHANNEL]... [--thin CHANNEL:N]...")
    src, dst, rest = args[0], args[1], args[2:]
    drop, thin = set(), {}
    while rest:
        if rest[0] == "--drop" and len(rest) > 1:
            drop.add(rest[1])
        elif rest[0] == "--thin" and len(rest) > 1:
            name, n = rest[1].rsplit(":", 1)
            thin[name] = int(n)
        else:
            sys.exit("lcm_filter.py: bad argument '%s'" % rest[0])
        rest = rest[2:]
    data = open(src, "rb").read()
    out, seen, pos, kept = bytearray(), {}, 0, 0
    while pos < len(data):
        sync, _, _, clen, dlen = struct.unpack(">IqqII", data[pos:pos + 28])
        if sync != 0xEDA1DA01:
            sys.exit("lcm_filter.py: %s: bad sync word at byte %d" % (src, pos))
        end = pos + 28 + clen + dlen
        channel = data[pos + 28:pos + 28 + clen].decode()
        k = seen.get(channel, 0)
        seen[channel] = k + 1
        if channel not in drop and (channel not in thin or k % thin[channel] == 0):
            out += data[pos:end]
            kept += 1
        pos = end
    open(dst, "wb").write(out)
    print("lcm_filter.py: %s: kept %d events" % (dst, kept))


if __name__ == "__main__":
    main()
