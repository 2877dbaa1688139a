#!/usr/bin/env bash
# e2e_signal_flood: SIGTERM, then (a second run) SIGINT to `brake-hil run --can vcan0` while
# cangen floods vcan0 with other IDs (as flood_test.sh does) and a stand commands release.
# Each run must stop as README "Stopping" says: exit status 0 within 2 s of the signal (see
# below for UML stalls), the whole exit summary printed (its six lines), --stats-json written
# completely (valid JSON, no .partial left, the same tick count as the summary), and the
# final statistics published: the lcm-logger log holds a BRAKE_HIL_STATS with exactly the
# final tick and CAN counts of the JSON.
# The exit time is measured in the guest from just before kill to the end of wait (bash
# builtins, no fork). The bound is 2 s plus the sandbox's timer stall over that time. Under
# UML on an overloaded host a timed sleep of the guest wakes late by up to seconds (the loop's
# 1 ms sleeps woke 750 ms late at the median in a trial), and the stop waits on timers that
# are no fault of the emulator: the publisher thread's 0.5 ms poll sleep before it drains and
# joins. So a monitor shell sleeps 5 ms at a time (builtin read -t) through the stop and
# records how late it woke at worst; that stall widens the bound. A hang (the signal ignored,
# the drain stuck) still fails: the monitor wakes on time meanwhile.
#
# Run by ctest inside tools/vcan-sandbox:
#   signal_flood_test.sh BRAKE_HIL VIRTUAL_STAND LCM_PROBE LCMLOG_DUMP CANDECODE
source "$(dirname "${BASH_SOURCE[0]}")/e2e_lib.sh" signal_flood "$@"

cars=20 # the stop path is under test, not the train: a cheap tick
exit_bound_ms=2000
start_logger_rt run
bg stand "${stand_prio[@]}" "$stand" --can vcan0 --once release --duration 120
stand_pid=$bg_pid
wait_stand_frames 20 || fail "virtual-stand sent nothing within 20 s: $(cat "$tmp/stand.err")"
# The flood runs through both stops (nice 10: see flood_test.sh); ended at the end.
flood_pids=()
for id in 100 5A5 7E0; do
  bg "cangen_$id" nice -n 10 cangen vcan0 -g 0 -i -I $id -L 8
  flood_pids+=("$bg_pid")
done

# stall_monitor FILE: sleeps 5 ms at a time and writes to FILE the worst lateness (ms) of its
# wake-ups so far (builtins only). Run in the background, killed when done.
stall_monitor() {
  local max=0 a b l
  while :; do
    a=${EPOCHREALTIME/[.,]/}
    read -r -t 0.005 -u "$e2e_sleep_fd"
    b=${EPOCHREALTIME/[.,]/}
    l=$(((10#$b - 10#$a) / 1000 - 5))
    if ((l > max)) || [ ! -e "$1" ]; then
      ((l > max)) && max=$l
      echo "$max" >"$1"
    fi
  done
}

runs=()
for sig in TERM INT; do
  name=hil_$sig
  out=$tmp/$name.out
  phase "run with SIG$sig"
  now_us_v
  ts=$now_us
  start_hil "$name" --cars $cars --max-catchup 1000 --cars-hz 0 --pipe-hz 0 --stats-json "$tmp/$name.json"
  # (--cars-hz 0 --pipe-hz 0: the channels no check reads are off, less for the logger.)
  # Running with statistics (a status line with them), in release: the stand is established.
  wait_line_after "$out" 1 '^t=.* release .*\| tick' 30 'PENALTY' ||
    fail "no status line in release with statistics: $(tail -n 3 "$out")"
  sleep_s 1
  rx0=$(</sys/class/net/vcan0/statistics/rx_packets)
  sleep_s 0.5
  rx1=$(</sys/class/net/vcan0/statistics/rx_packets)
  kill -0 "$hil_pid" 2>/dev/null || fail "brake-hil died in the flood: $(tail -n 5 "$out") $(cat "$tmp/$name.err")"
  # The stall monitor from just before the signal (its first wake-up writes the file).
  stall_monitor "$tmp/$name.stall" &
  monitor_pid=$!
  bg_pids+=("$monitor_pid")
  for ((i = 0; i < 1000; i++)); do
    [ -s "$tmp/$name.stall" ] && break
    sleep_s 0.01
  done
  [ -s "$tmp/$name.stall" ] || fail "the stall monitor did not start"
  now_us_v
  t0=$now_us
  kill "-$sig" "$hil_pid"
  wait "$hil_pid"
  rc=$?
  now_us_v
  t1=$now_us
  rx2=$(</sys/class/net/vcan0/statistics/rx_packets)
  kill -TERM "$monitor_pid"
  wait "$monitor_pid" 2>/dev/null
  stall_ms=$(<"$tmp/$name.stall")
  stall_ms=${stall_ms:-0} # empty if killed while rewriting it: then no widening
  exit_ms=$(((t1 - t0) / 1000))
  measured "SIG$sig: exit status $rc after $exit_ms ms (bound $exit_bound_ms ms + the sandbox's worst timer stall meanwhile, $stall_ms ms); flood: $(((rx1 - rx0) * 2)) frames/s on vcan0 before the signal, $((rx2 - rx1)) frames from then to the exit"
  # The flood was on (flood_test.sh's floor: 200 frames/s of other IDs).
  [ $((rx1 - rx0)) -gt 100 ] || fail "no flood on vcan0 when the signal was sent ($((rx1 - rx0)) frames in 0.5 s)"
  [ "$rc" = 0 ] || fail "SIG$sig: exit status $rc, expected 0: $(tail -n 5 "$out") $(cat "$tmp/$name.err")"
  [ "$exit_ms" -le $((exit_bound_ms + stall_ms)) ] ||
    fail "SIG$sig: exited $exit_ms ms after the signal (bound $exit_bound_ms ms + stall $stall_ms ms)"
  for re in '^brake-hil run: [0-9]+ ticks \(' '^  compute per tick' '^  wake-up lateness' \
    '^  overruns [0-9]+' '^  CAN: [0-9]+ frames' '^  stand timeouts [0-9]+'; do
    grep -qE "$re" "$out" || fail "SIG$sig: exit summary line /$re/ missing: $(tail -n 6 "$out")"
  done
  [ -s "$tmp/$name.json" ] && [ ! -e "$tmp/$name.json.partial" ] ||
    fail "SIG$sig: --stats-json not written (or .partial left)"
  grep -qi error "$tmp/$name.err" && fail "SIG$sig: brake-hil reported an error: $(cat "$tmp/$name.err")"
  ticks=$(sed -n 's/^brake-hil run: \([0-9]*\) ticks (.*/\1/p' "$out")
  pass "SIG$sig: exit 0 in $exit_ms ms, exit summary and JSON written ($ticks ticks)"
  runs+=("$name:$ts:$t0:$ticks")
done
for p in "${flood_pids[@]}"; do kill -TERM "$p" 2>/dev/null; done
sleep_s 0.3
stop_logger
stop "$stand_pid" INT >/dev/null 2>&1
measured "LCM receive: $(udp_drops)"
printf '%s\n' "${runs[@]}" >"$tmp/runs"

"$py" - "$e2e_dir" "$tmp" "${runs[@]}" <<'PY' ||
import json, sys
sys.path.insert(0, sys.argv[1])
import lcmlog_fields as lf
tmp = sys.argv[2]
stats = lf.Rows(tmp + "/run.lcm", "stats")
bad = []
keys = ("ticks", "wakeups", "overruns", "catchup_ticks", "resyncs", "deadline_faults",
        "can_frames", "can_accepted", "can_other_ids", "stand_timeouts", "penalties", "ring_drops")
runs = [r.split(":") for r in sys.argv[3:]]
for i, (name, ts, t0, ticks) in enumerate(runs):
    ts, t0, ticks = int(ts), int(t0), int(ticks)
    t_next = int(runs[i + 1][1]) if i + 1 < len(runs) else 1 << 62
    try:
        js = json.load(open("%s/%s.json" % (tmp, name)))  # complete: it parses
    except ValueError as e:
        bad.append("%s: --stats-json is not valid JSON: %s" % (name, e))
        continue
    # This run's messages (the logger's receive stamps: from its start to the next run's);
    # the last one must be the final statistics, published after the signal.
    mine = sorted((s for s in stats if ts <= s["log_utime"] < t_next), key=lambda s: s["ticks"])
    final = mine[-1] if mine else None
    print("[measured] %s: JSON ticks %d (summary %d), %d keys; %d BRAKE_HIL_STATS, the last: %s"
          % (name, js["ticks"], ticks, len(js), len(mine),
             "ticks %d, can_accepted %d, received %.3f s after the signal"
             % (final["ticks"], final["can_accepted"], (final["log_utime"] - t0) * 1e-6)
             if final else "none"))
    if js["ticks"] != ticks:
        bad.append("%s: JSON ticks %d, summary %d" % (name, js["ticks"], ticks))
    if final is None or final["log_utime"] < t0 or any(final[k] != js[k] for k in keys):
        bad.append("%s: the last BRAKE_HIL_STATS of the run is not the final statistics of the "
                   "JSON: %s" % (name, {k: (final[k], js[k]) for k in keys} if final else None))
for b in bad:
    print("FAIL: " + b)
sys.exit(1 if bad else 0)
PY
  fail "final statistics (above)"
pass "SIGTERM and SIGINT in a flood: clean exit, summary, JSON and final statistics"
done_ok
