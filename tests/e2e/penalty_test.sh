#!/usr/bin/env bash
# e2e_penalty: the stand falls silent (virtual-stand --silent-after); `brake-hil run` applies
# the penalty (full service, config/can/can-map.yaml) 500 ms after the last accepted command,
# counted in model steps; the ER then falls; the status frame on CAN (0x311) shows
# PenaltyActive and StandTimeout; a full_service command later does not clear the latch, a
# release command does.
#
# Why steps: the supervisor compares each tick's *scheduled* time with the last accepted
# frame's tick, and catch-up ticks keep the model locked to that grid, so the timeout is
# exactly 500 ticks after the last accepted command whatever the wake-up lateness. Only a
# resync (lateness beyond --max-catchup ticks: the grid jumps, the skipped steps are never
# run) breaks the lock; the test reads the loop's resync counter (BRAKE_HIL_STATS) over the
# window and relaxes the check only then.
#
# Run by ctest inside tools/vcan-sandbox:
#   penalty_test.sh BRAKE_HIL VIRTUAL_STAND LCM_PROBE LCMLOG_DUMP CANDECODE
source "$(dirname "${BASH_SOURCE[0]}")/e2e_lib.sh" penalty "$@"

# 20 cars: the penalty is the loop's and the valve's business, not the train's; a shorter
# train keeps the tick cheap on the sandbox's single CPU.
cars=20

start_logger run
start_candump status vcan0,311:7FF
# The first stand: release, silent after 4 s (it keeps running, listening, to 60 s).
bg stand1 "$stand" --can vcan0 --once release --duration 60 --silent-after 4
stand1_pid=$bg_pid
wait_stand_frames 20 || fail "virtual-stand sent nothing within 20 s: $(cat "$tmp/stand1.err")"
start_hil hil --cars $cars --valve-hz 1000 --stats-json "$tmp/hil.json"
wait_for "$tmp/hil.out" 'PENALTY' 20 || fail "no penalty within 20 s: $(tail -n 3 "$tmp/hil.out")"
sleep_s 1
# A full_service command must not clear the latch...
"$stand" --can vcan0 --once full_service --count 50 >"$tmp/stand2.out" 2>&1 ||
  fail "virtual-stand --once full_service: $(cat "$tmp/stand2.out")"
sleep_s 0.2
# ...a release command must.
"$stand" --can vcan0 --once release --count 50 >"$tmp/stand3.out" 2>&1 ||
  fail "virtual-stand --once release: $(cat "$tmp/stand3.out")"
# The stand falls silent again after these 50 frames: a second penalty 500 ms later.
sleep_s 1.5
stop_hil hil
sleep_s 0.3
stop_logger
stop "$candump_pid" >/dev/null 2>&1
stop "$stand1_pid" INT >/dev/null 2>&1

check_decoder "$tmp/run.lcm"
fields "$tmp/run.lcm" command >"$tmp/command.csv"
fields "$tmp/run.lcm" stats >"$tmp/stats.csv"
cp "$tmp/run.lcm.valve.csv" "$tmp/valve.csv"
measured "brake-hil: $(grep -E '^  (overruns|CAN|stand)' "$tmp/hil.out" | tr -s ' ' | tr '\n' ';')"

"$py" - "$tmp" <<'EOF' || fail "penalty timeline (above)"
import csv, sys
tmp = sys.argv[1]
rd = lambda n: list(csv.DictReader(open("%s/%s.csv" % (tmp, n))))
valve = {int(r["step"]): r for r in rd("valve")}
cmds = sorted((int(r["step"]), int(r["handle"])) for r in rd("command"))
stats = rd("stats")
bad = []
def check(ok, what):
    print(("PASS: " if ok else "FAIL: ") + what)
    if not ok: bad.append(what)

full = [s for s, h in cmds if h == 3]
if not full:
    sys.exit("FAIL: no accepted full_service command (the second stand)")
stand1 = [s for s, h in cmds if h == 0 and s < full[0]]
stand3 = [s for s, h in cmds if h == 0 and s > full[-1]]
if not stand1 or not stand3:
    sys.exit("FAIL: accepted release commands: %d before, %d after the full_service stand"
             % (len(stand1), len(stand3)))
k_last = stand1[-1]
check(k_last - stand1[0] >= 500, "the first stand was accepted for %d steps before its silence "
      "(>= 500: brake-hil ran in release before the penalty)" % (k_last - stand1[0]))

# 1. Timeout: the first valve message with penalty_active and stand_timeout after k_last.
# The supervisor trips in the tick of step k_last + 500 (500 ms of scheduled ticks after the
# one that accepted the last frame); that step's valve message is labelled k_last + 501 (a
# valve message carries the step count after the step). 500 ms +- 1 tick: 500..502.
p1 = next((s for s in sorted(valve) if s > k_last and valve[s]["penalty_active"] == "1"
           and valve[s]["stand_timeout"] == "1"), None)
if p1 is None:
    sys.exit("FAIL: no valve message with penalty_active and stand_timeout after step %d" % k_last)
missing = [s for s in range(k_last + 1, p1) if s not in valve]
before = [s["resyncs"] for s in stats if int(s["ticks"]) <= k_last]
after = [s["resyncs"] for s in stats if int(s["ticks"]) >= p1]
r0 = int(before[-1]) if before else 0
r1 = int(after[0]) if after else None
d = p1 - k_last
print("[measured] last accepted command at step %d, first penalty valve message at step %d: "
      "%d steps (%d valve messages missing in between); resyncs %s -> %s over the window"
      % (k_last, p1, d, len(missing), r0, r1))
if r1 is not None and r1 == r0:
    check(500 <= d <= 502 and not missing,
          "penalty %d steps after the last accepted command (expected 501 = 500 ms + the valve "
          "message's one-step label offset, +- 1 tick), every step seen" % d)
else:
    # A resync skipped grid ticks (never stepped): fewer steps for the same 500 ms.
    check(0 < d <= 502, "RELAXED (resync %s -> %s in the window): penalty %d steps after the "
          "last accepted command, expected at most 502" % (r0, r1, d))
check(valve[p1]["handle"] == "3", "the penalty applies full service (handle %s)"
      % valve[p1]["handle"])

# 2. The ER falls: 1 s of full service. brake-hil simulate (100 cars, full service from
# charge) drops the ER by 27 kPa in the first second; that drop is the 26C's ER exhaust, set
# by the valve, not the train length (measured on 20 cars too); half of it is the bound.
er0 = float(valve[p1]["er_kpag"])
s1 = min((s for s in valve if s >= p1 + 1000), default=None)
er1 = float(valve[s1]["er_kpag"]) if s1 is not None else None
pen = [valve[s] for s in sorted(valve) if p1 <= s <= p1 + 1000]
print("[measured] ER %.3f kPa at the penalty, %s kPa %s steps later"
      % (er0, "%.3f" % er1 if er1 is not None else "-", (s1 - p1) if s1 else "-"))
check(er1 is not None and er0 - er1 >= 13.5 and
      all(v["handle"] == "3" and v["penalty_active"] == "1" for v in pen),
      "the ER falls >= 13.5 kPa in 1 s of penalty, handle full_service throughout")

# 3. A full_service command does not clear the latch (the timeout flag, yes: frames flow).
fs = [valve[s] for s in sorted(valve) if full[0] < s <= full[-1] + 1]
check(len(fs) > 0 and all(v["penalty_active"] == "1" for v in fs),
      "penalty stays latched through %d accepted full_service commands (steps %d..%d)"
      % (len(full), full[0], full[-1]))
check(all(v["stand_timeout"] == "0" for v in fs),
      "stand_timeout clears while full_service frames are accepted")
# 4. The first release command afterwards clears it, at once.
k_r = stand3[0]
v_r = valve.get(k_r + 1)
check(v_r is not None and v_r["penalty_active"] == "0" and v_r["handle"] == "0" and
      valve.get(k_r, {}).get("penalty_active") == "1",
      "the first accepted release command (step %d) clears the penalty at step %d"
      % (k_r, k_r + 1))
print("[measured] penalty latched %d steps until the release command at step %d"
      % (k_r + 1 - p1, k_r))
# 5. Silence again after the third stand: a second penalty.
p2 = next((s for s in sorted(valve) if s > stand3[-1] and valve[s]["penalty_active"] == "1"),
          None)
check(p2 is not None, "second silence: penalty again at step %s (%s steps after the last "
      "command)" % (p2, p2 - stand3[-1] if p2 else "-"))
sys.exit(1 if bad else 0)
EOF
pass "penalty timeline in the valve messages"

# Counters: timeouts at the first silence, after the full_service stand (the latch is still
# on: no new penalty) and after the release stand (a new penalty).
to=$(json "$tmp/hil.json" stand_timeouts)
pe=$(json "$tmp/hil.json" penalties)
measured "stats-json: stand_timeouts $to, penalties $pe"
[ "$to" = 3 ] && [ "$pe" = 2 ] || fail "stand_timeouts $to (expected 3), penalties $pe (expected 2)"

# The status frames: decoded through the DBC, CRC ok; PenaltyActive and StandTimeout while
# the penalty holds.
grep ' 311#' "$tmp/status.log" >"$tmp/status.311"
"$candecode" --dbc config/can/brake-stand.dbc <"$tmp/status.311" >"$tmp/status.decoded" ||
  fail "candecode: a bad status frame: $(grep -v 'crc=ok' "$tmp/status.decoded" | head -n 3)"
n=$(wc -l <"$tmp/status.decoded")
both=$(grep -c 'PenaltyActive=1(Active) StandTimeout=1' "$tmp/status.decoded")
none=$(grep -c 'PenaltyActive=0(Inactive) StandTimeout=0' "$tmp/status.decoded")
measured "status frames: $n, with PenaltyActive and StandTimeout: $both, with neither: $none"
# The first penalty holds >= 1 s (the script waits 1 s after seeing it, then starts a stand):
# at the 50 ms status period that is >= 20 frames; 10 allows for status-line polling slack.
[ "$both" -ge 10 ] && [ "$none" -ge 10 ] ||
  fail "status frames: expected >= 10 with both flags and >= 10 with neither"
# Order: the first frame with both flags comes after frames with neither.
first_both=$(grep -n 'PenaltyActive=1(Active) StandTimeout=1' "$tmp/status.decoded" | head -n 1 | cut -d: -f1)
[ "$(head -n $((first_both - 1)) "$tmp/status.decoded" | grep -c 'PenaltyActive=0(Inactive) StandTimeout=0')" -ge 1 ] ||
  fail "status: the penalty is shown from the first frame on"
pass "status frames 0x311 show PenaltyActive and StandTimeout during the penalty, CRC ok on all $n"
done_ok
