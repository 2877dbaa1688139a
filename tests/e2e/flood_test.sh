#!/usr/bin/env bash
# e2e_flood: cangen floods vcan0 with other IDs at full rate (-g 0, several IDs, -i to ignore
# ENOBUFS) for 5 s while a stand commands release: the loop keeps running (ticks advance,
# BRAKE_HIL_STATS keeps arriving, no stand timeout once the stand is established, the command
# stream keeps being accepted) and reports its statistics at exit.
# BRAKE_HIL_STATS is published once per second of MODEL time; under UML load model time lags
# wall time, so the check is that they keep coming (no wall gap over 5 s) with exactly 1000
# ticks between consecutive ones. A stand timeout at start-up (the loop may start more than
# 500 ms before the first valid command) is correct behaviour and not counted.
# brake-hil's RX socket has a kernel filter for the stand's ID (0x210): the flood costs the
# kernel, not the loop's reads. The generators run at nice 10: on a real bus the flood comes
# from other nodes, not from the emulator's CPU; here everything shares the sandbox's one CPU,
# and an un-niced generator would starve the stand process itself (a stand timeout that is
# the test bench's, not the emulator's).
#
# Run by ctest inside tools/vcan-sandbox:
#   flood_test.sh BRAKE_HIL VIRTUAL_STAND LCM_PROBE LCMLOG_DUMP CANDECODE
source "$(dirname "${BASH_SOURCE[0]}")/e2e_lib.sh" flood "$@"

cars=20  # the loop under load is tested, not the train: a cheap tick
flood_s=5
start_logger run
bg stand "${stand_prio[@]}" "$stand" --can vcan0 --once release --duration 60
stand_pid=$bg_pid
wait_stand_frames 20 || fail "virtual-stand sent nothing within 20 s: $(cat "$tmp/stand.err")"
start_hil hil --cars $cars --max-catchup 1000 --stats-json "$tmp/hil.json"
sleep_s 2
rx0=$(cat /sys/class/net/vcan0/statistics/rx_packets)
t0=$(date +%s%6N)
flood_pids=()
for id in 100 5A5 7E0; do
  bg "cangen_$id" nice -n 10 timeout $flood_s cangen vcan0 -g 0 -i -I $id -L 8
  flood_pids+=("$bg_pid")
done
for p in "${flood_pids[@]}"; do wait "$p"; done  # timeout ends them (status 124)
t1=$(date +%s%6N)
rx1=$(cat /sys/class/net/vcan0/statistics/rx_packets)
kill -0 "$hil_pid" 2>/dev/null || fail "brake-hil died during the flood: $(tail -n 5 "$tmp/hil.out") $(cat "$tmp/hil.err")"
sleep_s 2
stop_hil hil
sleep_s 0.3
stop_logger
stop "$stand_pid" INT >/dev/null 2>&1
flood_frames=$((rx1 - rx0))
measured "flood: $flood_frames frames on vcan0 in $(((t1 - t0) / 1000)) ms ($((flood_frames * 1000000 / (t1 - t0))) frames/s, stand and gauges included)"
# Other IDs at several times the stand's rate: the generators get what CPU the sandbox's one
# CPU leaves (measured 300 frames/s at nice 10 under ctest -j2 on a busy machine, 85 at nice
# 19); 200 frames/s (4 times the stand's 50) is the floor below which this is no flood.
[ "$flood_frames" -gt $((flood_s * 200)) ] || fail "the flood was only $flood_frames frames"
measured "LCM receive: $(udp_drops)"
measured "brake-hil at exit: $(grep -E '^  (overruns|CAN|stand)' "$tmp/hil.out" | tr -s ' ' | tr '\n' ';')"
measured "stats-json: ticks $(json "$tmp/hil.json" ticks), can_accepted $(json "$tmp/hil.json" can_accepted), can_other_ids $(json "$tmp/hil.json" can_other_ids), stand_timeouts $(json "$tmp/hil.json" stand_timeouts), ring_drops $(json "$tmp/hil.json" ring_drops)"
silence=$("$py" -c 'import sys; sys.path.insert(0, sys.argv[1]); import lcmlog_fields as lf
print("%.3f s after step %s" % lf.LongestStandSilence(sys.argv[2]))' "$e2e_dir" "$tmp/run.lcm")
measured "longest time between accepted stand frames: $silence"
"$dump" "$tmp/run.lcm" >"$tmp/run.lcm.csv" || fail "lcmlog-dump $tmp/run.lcm failed"
"$py" - "$e2e_dir" "$tmp/run.lcm" "$t0" "$t1" "$flood_s" "$(json "$tmp/hil.json" stand_timeouts)" <<'PY' || fail "the loop during the flood (above)"
import sys
sys.path.insert(0, sys.argv[1])
import lcmlog_fields as lf
log, t0, t1, flood_s = sys.argv[2], int(sys.argv[3]), int(sys.argv[4]), int(sys.argv[5])
print("PASS: lcmlog_fields.py and lcmlog-dump agree on all %d valve events"
      % lf.CheckAgainstDump(log, log + ".csv"))
stats = lf.Rows(log, "stats")
during = [s for s in stats if t0 <= s["log_utime"] <= t1]
# Received around the flood: from the last one before it to the first one after it.
around = [s for s in stats if s["log_utime"] < t0][-1:] + during + \
         [s for s in stats if s["log_utime"] > t1][:1]
gaps = [(b["log_utime"] - a["log_utime"]) * 1e-6 for a, b in zip(around, around[1:])]
dticks = [b["ticks"] - a["ticks"] for a, b in zip(around, around[1:])]
cmds = [c for c in lf.Rows(log, "command") if t0 <= c["utime"] <= t1]
valve = lf.Rows(log, "valve")
print("[measured] %d BRAKE_HIL_STATS during the %.2f s flood; gaps %s s; ticks between them %s"
      % (len(during), (t1 - t0) * 1e-6, ["%.2f" % g for g in gaps], dticks))
print("[measured] %d commands accepted during the flood (%.1f per s); valve stand_timeout in "
      "%d of %d messages" % (len(cmds), len(cmds) / ((t1 - t0) * 1e-6),
                             sum(v["stand_timeout"] for v in valve), len(valve)))
bad = []
# One per second of model time; model time lags wall time under UML load (catch-up, resyncs),
# so only "they keep coming": no wall gap over 5 s around the flood, and exactly one model
# second (1000 ticks) between consecutive ones, the ticks advancing.
if not during or not gaps or max(gaps) > 5.0:
    bad.append("statistics did not keep arriving during the flood (a gap over 5 s)")
if not dticks or any(d != 1000 for d in dticks):
    bad.append("ticks between statistics messages are not 1000 (one second of model time)")
# The stand sends every 20 ms: 50 per s. Half of that is the bound (the stand process shares
# the CPU with the flood; what matters is that the stream keeps being accepted).
if len(cmds) < 25 * (t1 - t0) * 1e-6:
    bad.append("the command stream was not accepted during the flood")
# No stand timeout once the stand is established: none in the valve messages from then on,
# no gap of 500 ms between the ticks that accepted consecutive commands (what the supervisor
# measures) up to the first statistics message after it, and the stand_timeouts counter at exit equals the one in the first statistics
# message after the establishment.
all_cmds = lf.Rows(log, "command")
est = lf.Established(valve, all_cmds)
if est is None:
    bad.append("the stand was never established")
else:
    late = [v for v in valve if v["utime"] >= est["utime"]]
    to_est = lf.CounterAt(stats, est["utime"], "stand_timeouts", after=True)
    # The gap check covers the time up to that statistics message (the counter the rest).
    u_s = next((s["utime"] for s in stats if s["utime"] >= est["utime"]), est["utime"])
    cu = sorted(c["utime"] for c in all_cmds if est["utime"] <= c["utime"] <= u_s + 500000)
    cgap = max(((b - a) * 1e-6 for a, b in zip(cu, cu[1:])), default=0.0)
    to_end = int(sys.argv[6])
    print("[measured] established at step %d; after it: %d valve messages with stand_timeout "
          "or penalty, longest gap between accepting ticks %.3f s, stand_timeouts %s -> %d"
          % (est["step"], sum(1 for v in late if v["stand_timeout"] or v["penalty_active"]),
             cgap, to_est, to_end))
    if any(v["stand_timeout"] or v["penalty_active"] for v in late) or cgap >= 0.5 or \
            to_est is None or to_end != to_est:
        bad.append("stand timeout or penalty after the stand was established")
for b in bad:
    print("FAIL: " + b)
sys.exit(1 if bad else 0)
PY
pass "the loop kept running through the flood"
done_ok
