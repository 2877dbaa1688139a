#!/usr/bin/env python3
"""Writes the seed corpora of tests/fuzz (corpus/can_frame, corpus/config).

    tests/fuzz/make_seeds.py          # from the repository root or anywhere

Seeds are rewritten from scratch each time (files named seed-*; inputs that tools/fuzz --merge
added are kept). The formats are described at the top of can_frame_fuzzer.cc and
config_fuzzer.cc.
"""
import pathlib
import re

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parents[1]


def crc8_j1850(data):
    crc = 0xFF
    for byte in data:
        crc ^= byte
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1D) & 0xFF if crc & 0x80 else (crc << 1) & 0xFF
    return crc ^ 0xFF


assert crc8_j1850(b"123456789") == 0x4B

# --- can_frame ------------------------------------------------------------------------------
EXT, RTR, ERR, CMD_ID, FIX_CRC, FIX_COUNTER = 1, 2, 4, 8, 16, 32


def header(command_id=0x210, timeout_ms=500, emergency=False):
    t = timeout_ms // 10 - 1
    assert 0 <= t <= 0x7F
    return bytes([command_id & 0xFF, command_id >> 8, t | (0x80 if emergency else 0)])


def record(data7, flags=CMD_ID | FIX_CRC | FIX_COUNTER, can_id=0, dlc=8, dt_ms=20, crc=None):
    """A frame record: data7 = bytes 0..6 (byte 6 is replaced when FIX_COUNTER is set)."""
    data = bytes(data7) + bytes([crc if crc is not None else crc8_j1850(bytes(data7))])
    assert len(data) == 8
    return bytes([flags, can_id & 0xFF, (can_id >> 8) & 0xFF, dlc]) + data + bytes([dt_ms // 4])


def cmd(handle=0, service=0, independent=0, flags=0, power=0, reserved=0, counter=0):
    return [handle, service, independent, flags, power, reserved, counter]


def can_frame_seeds():
    seeds = {}
    # A stand talking normally: every handle, fractions, bail-off, notches; counters from the
    # harness (FIX_COUNTER).
    s = header()
    for h in range(7):
        s += record(cmd(handle=h, service=100 if h == 2 else 0, independent=h * 30))
    s += record(cmd(handle=0, independent=200, flags=1))
    s += record(cmd(handle=0, power=0x08))  # throttle 8
    s += record(cmd(handle=3, power=0x80))  # dynamic brake 8
    seeds["seed-valid-sequence"] = s
    # Every rejection: bad CRC, DLC, ranges, reserved bits, interlock, remote, extended, error
    # frame, another id, repeated and skipped counters.
    s = header()
    s += record(cmd())  # sets the counter reference
    s += record(cmd(), flags=CMD_ID | FIX_COUNTER, crc=0x00)  # bad CRC (unless 0 is right)
    s += record(cmd(), dlc=7)
    s += record(cmd(handle=7))
    s += record(cmd(service=201))
    s += record(cmd(independent=255))
    s += record(cmd(flags=2))
    s += record(cmd(power=0x09))
    s += record(cmd(power=0x11))
    s += record(cmd(reserved=1))
    s += record(cmd(), flags=CMD_ID | FIX_CRC | FIX_COUNTER | RTR)
    s += record(cmd(), flags=CMD_ID | FIX_CRC | FIX_COUNTER | EXT)
    s += record(cmd(), flags=ERR, can_id=0x40)
    s += record(cmd(), flags=FIX_CRC | FIX_COUNTER, can_id=0x310)
    s += record(cmd(counter=5), flags=CMD_ID | FIX_CRC)
    s += record(cmd(counter=5), flags=CMD_ID | FIX_CRC)  # repeated
    s += record(cmd(counter=9), flags=CMD_ID | FIX_CRC)  # skipped
    s += record(cmd(counter=0x15), flags=CMD_ID | FIX_CRC)  # counter byte out of range
    seeds["seed-rejects"] = s
    # Timeout, penalty and its clearing: silence longer than the timeout, then full service
    # (penalty stays), emergency (applies), release (clears).
    for emergency in (False, True):
        s = header(timeout_ms=200, emergency=emergency)
        s += record(cmd(handle=0))
        s += record(cmd(handle=0))
        s += record(cmd(handle=3), dt_ms=1000)
        s += record(cmd(handle=6))
        s += record(cmd(handle=4))
        s += record(cmd(handle=2, service=50), dt_ms=400)
        s += record(cmd(handle=0))
        seeds["seed-penalty-" + ("emergency" if emergency else "full-service")] = s
    # Another command id and frames for the status and gauges decoders (own identifier).
    s = header(command_id=0x7FF, timeout_ms=1280)
    status = [0x65, 0x02, 0x09, 0, 0, 0, 0x0C]
    s += record(status, flags=FIX_CRC, can_id=0x311)
    s += record([0x84, 0xF3, 0x37, 0x78, 0x05, 0x00, 0xF6], flags=0, can_id=0x310, crc=0x09)
    s += record(cmd(handle=1), flags=CMD_ID | FIX_CRC | FIX_COUNTER)
    s += record(cmd(handle=1), flags=CMD_ID | FIX_CRC | FIX_COUNTER)
    seeds["seed-status-gauges"] = s
    # candump text.
    for name in ("good", "bad"):
        log = (ROOT / "tests/drivers/can/candecode" / (name + ".log")).read_bytes()
        seeds["seed-candump-" + name] = b"L" + log
    frames = [bytes(cmd(counter=c)) + bytes([crc8_j1850(bytes(cmd(counter=c)))]) for c in range(3)]
    seeds["seed-candump-screen"] = (
        b"L  vcan0  210   [8]  " + " ".join("%02X" % b for b in frames[0]).encode() + b"\n" +
        b"(1700000000.1) vcan0  210   [8]  " + " ".join("%02X" % b for b in frames[1]).encode() +
        b"\n(1700000000.2) vcan0 210#" + ".".join("%02X" % b for b in frames[2]).encode() +
        b" R\n(1700000000.3) vcan0 210#R\n(1700000000.4) vcan0 210#R8\n"
        b"(1700000000.5) vcan0 1F334455#1122\n(1700000000.6) vcan0 210##1.00\n")
    # Timestamps that overflowed int64 arithmetic in ParseTimestamp (found by this fuzzer):
    # 20 digits, 12 digits (s * 1e9), a bad character among many digits; then the largest valid.
    seeds["seed-candump-timestamps"] = (
        b"L(17000000000000000000.0) vcan0 210#00\n(999999999999.5) vcan0 210#00\n"
        b"(1(0000000000000000000000.0) vcan0 210#00\n(9223372035.999999999) vcan0 210#00\n")
    return seeds


# --- config ---------------------------------------------------------------------------------


def strip_comments(text):
    """Drops whole-line comments and blank lines (smaller seeds, the same documents)."""
    lines = [l for l in text.splitlines() if l.strip() and not l.lstrip().startswith("#")]
    return "\n".join(lines) + "\n"


def config_seeds():
    seeds = {}
    for kind, folder in (("T", "trains"), ("S", "scenarios"), ("K", "tracks")):
        for p in sorted((ROOT / "config" / folder).glob("*.yaml")):
            text = strip_comments(p.read_text())
            seeds["seed-%s-%s" % (folder[:-1], p.stem)] = kind + "\n" + text
    seeds["seed-canmap"] = "C\n" + strip_comments((ROOT / "config/can/can-map.yaml").read_text())
    dbc = (ROOT / "config/can/brake-stand.dbc").read_text()
    seeds["seed-dbc-brake-stand"] = "D" + dbc
    # A smaller DBC: Motorola and signed signals, value tables, a comment and a cycle time.
    seeds["seed-dbc-small"] = "D" + (
        'VERSION "1"\nBU_: A B\n'
        "BO_ 291 M1: 8 A\n"
        ' SG_ S1 : 7|12@0+ (0.5,-10) [0|100] "psi" B\n'
        ' SG_ S2 : 16|16@1- (1,0) [-100|100] "" B\n'
        ' SG_ S3 : 63|1@0+ (1,0) [0|1] "" B\n'
        "BO_ 2147488000 M2: 2 B\n"
        ' SG_ T1 : 0|16@1+ (1,0) [0|0] "" A\n'
        'CM_ BO_ 291 "m one";\nCM_ SG_ 291 S1 "s one";\n'
        'BA_DEF_ BO_ "GenMsgCycleTime" INT 0 10000;\n'
        'BA_ "GenMsgCycleTime" BO_ 291 20;\n'
        'VAL_ 291 S3 0 "off" 1 "on" ;\n')
    # Finite values whose derived parameters overflowed or underflowed and left LoadTrain as
    # inf, 0 or NaN (found with this fuzzer's checks); each must now be a ConfigError.
    car = strip_comments((ROOT / "config/trains/single-car.yaml").read_text())
    for name, old, new in (
            ("loco-piston-huge", "    piston_diameter: 8 in", "    piston_diameter: 1.7e308 in"),
            ("loco-piston-tiny", "    piston_diameter: 8 in", "    piston_diameter: 1e-300 in"),
            ("ccu-piston-huge", "    piston_diameter: 10 in", "    piston_diameter: 1e200 m"),
            ("spring-travel-huge", "    piston_travel:", "    piston_travel: 1.7e308 in\n#"),
            ("gear-travel-tiny", "  gear_travel: 6.5 in", "  gear_travel: 1e-300 in"),
            ("gear-force-huge", "  force_at_travel: 2200 kN", "  force_at_travel: 1e308 N")):
        assert old in car, name
        seeds["seed-train-overflow-" + name] = "T\n" + car.replace(old, new, 1)
    # An empty key made a ConfigError whose key was "" (found by this fuzzer).
    seeds["seed-empty-key"] = 'C\n"": x\n'
    seeds["seed-empty-key-nested"] = 'S\nname: x\nduration: 10 s\nevents:\n  - {"": 1 s}\n'
    prefixes = (("can-map-", "C"), ("scenario-", "S"), ("track-", "K"))
    for p in sorted((ROOT / "tests/config/bad").glob("*.yaml")):
        kind = next((k for pre, k in prefixes if p.name.startswith(pre)), "T")
        seeds["seed-bad-" + p.stem] = kind + "\n" + p.read_text()
    return {k: v.encode() for k, v in seeds.items()}


def config_dict():
    """libFuzzer dictionary: the loaders' key names, units, handle names and DBC keywords."""
    words = set()
    for src in ("train_config", "scenario", "track_config", "can_map"):
        text = (ROOT / "config/loader" / (src + ".cc")).read_text()
        words.update(re.findall(r'"([a-z][a-z0-9_]*)"', text))
    quantity = (ROOT / "config/loader/quantity.cc").read_text()
    units = re.findall(r'Unit\{"([^"]+)"', quantity)
    words.update(" " + u for u in units)
    words.update(["true", "false", "0x", ": ", "- ", "\\x0A", "{", "}", "[", "]", "&a", "*a", "!!str",
                  "---", "...", "1e308", "-0", "nan", ".inf"])
    words.update(["BO_ ", "SG_ ", "CM_ ", "BA_ ", "BA_DEF_ ", "VAL_ ", "BU_:", "VERSION ",
                  "SIG_VALTYPE_ ", "NS_ :", "BS_:", "@1+", "@1-", "@0+", "@0-", "GenMsgCycleTime",
                  "Vector__XXX", " m0 ", " M "])
    # (no word holds a backslash or a quote but the \x0A escape above)
    return "".join('kw%d="%s"\n' % (i, w) for i, w in enumerate(sorted(words)))


def write(folder, seeds):
    folder.mkdir(parents=True, exist_ok=True)
    for old in folder.glob("seed-*"):
        old.unlink()
    for name, data in seeds.items():
        (folder / name).write_bytes(data)
    print("%s: %d seeds, %d bytes" % (folder.relative_to(ROOT), len(seeds),
                                      sum(len(d) for d in seeds.values())))


if __name__ == "__main__":
    write(HERE / "corpus/can_frame", can_frame_seeds())
    write(HERE / "corpus/config", config_seeds())
    (HERE / "config.dict").write_text(config_dict())
    can_words = ["L", "vcan0 ", "210#", "310#", "311#", "#R", "##", "  [8]  ", "(1700000000.000000) ",
                 " remote request", "20000080#", "\\x0A"]
    (HERE / "can_frame.dict").write_text(
        "".join('kw%d="%s"\n' % (i, w) for i, w in enumerate(can_words)))
    print("tests/fuzz/config.dict: %d entries" % len(config_dict().splitlines()))
