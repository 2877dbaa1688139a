#!/usr/bin/env bash
# e2e_full_service: a full-service command from a stand on vcan0 makes the real `brake-hil
# run` process drop the ER and the pipe exactly as `brake-hil simulate` predicts for the same
# scenario (same model, same numbers), seen by lcm-probe in a separate process and by
# lcm-logger (its file read back with lcmlog-dump).
#   (a) the stand is tools/virtual-stand playing tests/e2e/scenarios/full-service-short.yaml;
#   (b) the stand is can-utils, with frames this script computes (alive counter sequence and
#       CRC-8 from e2e_lib.sh, independent of drivers/can): released for 4 s, then full
#       service. canplayer sends them from one process every 20 ms; cansend would be one
#       exec per frame, and an exec costs 30-260 ms under UML (measured), longer than the
#       period and, on a loaded machine, close to the 500 ms stand timeout.
# The charged release state is steady, so the only difference between the HIL and simulate is
# when the application happens: HIL step k_a + j is compared with simulate's t_e + j dt
# (compare_sim.py; tolerance one step's change plus CSV rounding). simulate writes every step
# (--every 0.001); the HIL publishes the valve at its default 50 Hz (every 20th step): at
# 1000 Hz two subscribers (lcm-probe and lcm-logger) in the sandbox's single-CPU guest made
# the loop fall seconds behind wall time (UML syscalls are slow), which is not under test here.
#
# Run by ctest inside tools/vcan-sandbox:
#   full_service_test.sh BRAKE_HIL VIRTUAL_STAND LCM_PROBE LCMLOG_DUMP CANDECODE
source "$(dirname "${BASH_SOURCE[0]}")/e2e_lib.sh" full_service "$@"

train=config/trains/freight-100.yaml
# --max-catchup 1000: under UML the loop stalls for tens of ms at times (the default of 10
# catch-up ticks then resyncs, dropping model time: in a trial the model fell 3.7 s behind in
# 13 s); catching up keeps model time on the wall clock, so the stands' commands cover the
# compared window. The physics compared does not depend on it (the model steps the same).
hil_opts=(--train "$train" --max-catchup 1000)
scenario=tests/e2e/scenarios/full-service-short.yaml
t_event=3  # the scenario's full-service time, s
# Window compared: 0.3 s of release before the application and 5 s of full service after it.
# brake-hil stops itself by model time (--duration), the stands keep commanding full service
# until it has: under load the model can lag the wall clock by seconds (stalls beyond even
# 1000 catch-up ticks resync), so a stand's wall-clock end would cut the window short.
j_min=-300
j_max=5000

# --- simulate: the prediction (every step; only the first five columns are kept). -------
phase "simulate"
"$hil" simulate --train "$train" --scenario "$scenario" --out - --every 0.001 |
  cut -d, -f1-5 >"$tmp/sim.csv"
[ "${PIPESTATUS[0]}" = 0 ] || fail "brake-hil simulate failed"
[ "$(wc -l <"$tmp/sim.csv")" = 10002 ] || fail "simulate: $(wc -l <"$tmp/sim.csv") lines, expected 10002"

# --- (a) virtual-stand playing the scenario. -----------------------------------------------
phase "(a) virtual-stand"
start_logger a
start_probe a 120
bg stand_a "${stand_prio[@]}" "$stand" --can vcan0 --scenario "$scenario" --duration 60
stand_pid=$bg_pid
wait_stand_frames 20 || fail "virtual-stand sent nothing within 20 s: $(cat "$tmp/stand_a.err")"
# The application reaches brake-hil before its model step 3000 (it starts after the stand):
# 8.5 s of model time covers k_a + j_max.
start_hil hil_a "${hil_opts[@]}" --duration 8.5 --stats-json "$tmp/hil_a.json"
wait_hil hil_a
stop "$stand_pid" INT || fail "virtual-stand exited $?: $(cat "$tmp/stand_a.out" "$tmp/stand_a.err")"
sleep_s 0.3  # the last datagrams reach the subscribers
stop "$probe_pid" INT || fail "lcm-probe exited $?: $(cat "$tmp/a.probe.err")"
stop_logger
measured "(a) brake-hil: $(grep -E '^  (overruns|CAN)' "$tmp/hil_a.out" | tr -s ' ' | tr '\n' ';')"

# --- (b) can-utils with frames computed here. ------------------------------------------------
phase "(b) canplayer"
declare -a release full
for c in $(seq 0 15); do
  command_frame_v 0 "$c"
  release[c]=$frame
  command_frame_v 3 "$c"
  full[c]=$frame
done
# 200 release frames (4 s), then 2800 full-service frames (56 s; canplayer is stopped when
# brake-hil is done: 9.5 s of model time, which under load takes longer), counter cycling.
n_release=200
n_frames=3000
for ((i = 0; i < n_frames; i++)); do
  if [ "$i" -lt $n_release ]; then f=${release[i % 16]}; else f=${full[i % 16]}; fi
  printf '(%d.%06d) vcan0 %s\n' $((i / 50)) $((i % 50 * 20000)) "$f"
done >"$tmp/b.canplayer.log"
start_logger b
start_probe b 120
start_candump b_bus vcan0,210:7FF
bg canplayer_b "${stand_prio[@]}" canplayer -I "$tmp/b.canplayer.log"
player_pid=$bg_pid
wait_stand_frames 20 || fail "canplayer sent nothing within 20 s: $(cat "$tmp/canplayer_b.err")"
# The application reaches brake-hil before its model step 4000: 9.5 s covers k_a + j_max.
start_hil hil_b "${hil_opts[@]}" --duration 9.5 --stats-json "$tmp/hil_b.json"
wait_hil hil_b
kill -0 "$player_pid" || fail "canplayer ended before brake-hil: $(cat "$tmp/canplayer_b.err")"
stop "$player_pid" >/dev/null 2>&1
sleep_s 0.3
stop "$probe_pid" INT || fail "lcm-probe exited $?: $(cat "$tmp/b.probe.err")"
stop_logger
stop "$candump_pid" >/dev/null 2>&1
measured "(b) brake-hil: $(grep -E '^  (overruns|CAN)' "$tmp/hil_b.out" | tr -s ' ' | tr '\n' ';')"

# --- Analysis. -------------------------------------------------------------------------------
phase "analysis"
# The frames on the bus are the ones computed here, in order: every one decodes through the
# DBC with a good CRC, and the alive counter steps by one.
grep ' 210#' "$tmp/b_bus.log" >"$tmp/b_bus.210"
"$candecode" --dbc config/can/brake-stand.dbc <"$tmp/b_bus.210" >"$tmp/b_bus.decoded" ||
  fail "candecode rejected a frame this script computed: $(grep -v 'crc=ok' "$tmp/b_bus.decoded" | head -n 3)"
n_bus=$(grep -c 'crc=ok' "$tmp/b_bus.decoded")
period_b=$(awk '{ t = substr($1, 2, length($1) - 2) } NR == 1 { t0 = t } END { printf "%.2f", (t - t0) / (NR - 1) * 1000 }' "$tmp/b_bus.210")
steps_ok=$(awk '{ c = substr($3, length($3) - 2, 1) } NR > 1 && c != sprintf("%X", (p + 1) % 16) { bad++ }
  { p = index("0123456789ABCDEF", c) - 1 } END { print bad + 0 }' "$tmp/b_bus.210")
measured "(b) canplayer: $n_bus frames on the bus (of the first $n_frames computed), mean period $period_b ms, all CRC ok, counter jumps: $steps_ok"
[ "$n_bus" -ge 400 ] && [ "$steps_ok" = 0 ] || fail "(b) $n_bus frames on the bus, $steps_ok counter jumps"
for r in a b; do
  "$dump" "$tmp/$r.lcm" >"$tmp/$r.lcm.csv" || fail "lcmlog-dump $tmp/$r.lcm failed"
done
# One interpreter for all of it (each start costs ~0.5 s under UML).
"$py" - "$e2e_dir" "$tmp" "$t_event" "$j_min" "$j_max" <<'EOF' || fail "see above"
import sys
sys.path.insert(0, sys.argv[1])
import compare_sim, lcmlog_fields
tmp = sys.argv[2]
t_e, j_min, j_max = float(sys.argv[3]), int(sys.argv[4]), int(sys.argv[5])
sim = compare_sim.LoadSim(tmp + "/sim.csv")
failures = []
for run, stand in (("a", "virtual-stand"), ("b", "canplayer")):
    log = "%s/%s.lcm" % (tmp, run)
    try:
        n = lcmlog_fields.CheckAgainstDump(log, log + ".csv")
        print("PASS: (%s) lcmlog_fields.py and lcmlog-dump agree on all %d valve events" % (run, n))
    except AssertionError as e:
        failures.append("(%s) lcmlog_fields.py disagrees with lcmlog-dump: %s" % (run, e))
    k = []
    for observer, path in (("lcm-probe", "%s/%s.csv" % (tmp, run)), ("lcm-logger", log + ".csv")):
        k_a, f = compare_sim.Compare("(%s) %s, %s" % (run, stand, observer), sim,
                                     compare_sim.LoadHil(path), t_e, 3, j_min, j_max, 20)
        failures += f
        k.append(k_a)
    if k[0] != k[1]:
        failures.append("(%s) lcm-probe and lcm-logger disagree on k_a: %s" % (run, k))
    # No stand-timeout penalty before the application (it applies full service too, and would
    # have moved the application without a command), once the stand is established: a penalty
    # at start-up (the loop may start more than 500 ms before the first valid command) is
    # correct behaviour, cleared by the stand's first release command; the compared window
    # must begin after that.
    if k[0] is not None:
        rows = lcmlog_fields.Rows(log, "valve")
        est = lcmlog_fields.Established(rows, lcmlog_fields.Rows(log, "command"))
        if est is None or est["step"] > k[0] + j_min:
            failures.append("(%s) the stand was not established before the compared window "
                            "(established at step %s, window from %d)"
                            % (run, est["step"] if est else None, k[0] + j_min))
        else:
            early = [r["step"] for r in rows
                     if r["penalty_active"] and est["step"] <= r["step"] <= k[0]]
            if early:
                failures.append("(%s) penalty before the application, at steps %s"
                                % (run, early[:5]))
            else:
                print("PASS: (%s) no penalty from the stand's establishment (step %d) to the "
                      "application" % (run, est["step"]))
for f in failures:
    print("FAIL: " + f)
sys.exit(1 if failures else 0)
EOF
phase "end"
done_ok
