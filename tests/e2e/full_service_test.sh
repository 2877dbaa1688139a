#!/usr/bin/env bash
# e2e_full_service: a full-service command from a stand on vcan0 makes the real `brake-hil
# run` process drop the ER and the pipe exactly as `brake-hil simulate` predicts for the same
# scenario (same model, same numbers), seen by lcm-probe in a separate process and by
# lcm-logger (its file read back with lcmlog-dump).
#   (a) the stand is tools/virtual-stand playing tests/e2e/scenarios/full-service-short.yaml;
#   (b) the stand is can-utils, with frames this script computes (alive counter sequence and
#       CRC-8 from e2e_lib.sh, independent of drivers/can): released for 5 s, then full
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
t_event=4  # the scenario's full-service time, s
# Window compared: 0.3 s of release before the application and 6 s of full service after it
# (the stands command full service for 8 s after it; when they stop, brake-hil is stopped,
# and its model time may lag the wall clock by up to a second after resyncs under UML).
j_min=-300
j_max=6000

# --- simulate: the prediction (every step; only the first five columns are kept). -------
phase "simulate"
"$hil" simulate --train "$train" --scenario "$scenario" --out - --every 0.001 |
  cut -d, -f1-5 >"$tmp/sim.csv"
[ "${PIPESTATUS[0]}" = 0 ] || fail "brake-hil simulate failed"
[ "$(wc -l <"$tmp/sim.csv")" = 12002 ] || fail "simulate: $(wc -l <"$tmp/sim.csv") lines, expected 12002"

# --- (a) virtual-stand playing the scenario. -----------------------------------------------
phase "(a) virtual-stand"
start_logger a
start_probe a 120
bg stand_a "$stand" --can vcan0 --scenario "$scenario"
stand_pid=$bg_pid
wait_stand_frames 20 || fail "virtual-stand sent nothing within 20 s: $(cat "$tmp/stand_a.err")"
start_hil hil_a "${hil_opts[@]}" --stats-json "$tmp/hil_a.json"
wait "$stand_pid" || fail "virtual-stand exited $?: $(cat "$tmp/stand_a.out" "$tmp/stand_a.err")"
stop_hil hil_a
sleep_s 0.3  # the last datagrams reach the subscribers
stop "$probe_pid" INT || fail "lcm-probe exited $?: $(cat "$tmp/a.probe.err")"
stop_logger
measured "(a) brake-hil: $(grep -E '^  (overruns|CAN)' "$tmp/hil_a.out" | tr -s ' ' | tr '\n' ';')"
phase "(a) analysis"
"$py" "$e2e_dir/compare_sim.py" "(a) virtual-stand, lcm-probe" "$tmp/sim.csv" "$tmp/a.csv" \
  "$t_event" 3 "$j_min" "$j_max" 20 || fail "(a) lcm-probe: the HIL does not follow simulate"
check_decoder "$tmp/a.lcm"
"$dump" "$tmp/a.lcm" >"$tmp/a.lcm.all.csv" || fail "lcmlog-dump $tmp/a.lcm failed"
"$py" "$e2e_dir/compare_sim.py" "(a) virtual-stand, lcm-logger" "$tmp/sim.csv" \
  "$tmp/a.lcm.all.csv" "$t_event" 3 "$j_min" "$j_max" 20 ||
  fail "(a) lcm-logger file: the HIL does not follow simulate"

# --- (b) can-utils with frames computed here. ------------------------------------------------
declare -a release full
for c in $(seq 0 15); do
  release[c]=$(command_frame 0 "$c")
  full[c]=$(command_frame 3 "$c")
done
# 250 release frames (5 s), then 400 full-service frames (8 s), counter 0..15 cycling.
t_b=5
for i in $(seq 0 649); do
  if [ "$i" -lt $((t_b * 50)) ]; then f=${release[i % 16]}; else f=${full[i % 16]}; fi
  printf '(%d.%06d) vcan0 %s\n' $((i / 50)) $((i % 50 * 20000)) "$f"
done >"$tmp/b.canplayer.log"
phase "(b) canplayer"
start_logger b
start_probe b 120
start_candump b_bus vcan0,210:7FF
bg canplayer_b canplayer -I "$tmp/b.canplayer.log"
player_pid=$bg_pid
wait_stand_frames 20 || fail "canplayer sent nothing within 20 s: $(cat "$tmp/canplayer_b.err")"
start_hil hil_b "${hil_opts[@]}" --stats-json "$tmp/hil_b.json"
wait "$player_pid" || fail "canplayer exited $?: $(cat "$tmp/canplayer_b.err")"
stop_hil hil_b
sleep_s 0.3
stop "$probe_pid" INT || fail "lcm-probe exited $?: $(cat "$tmp/b.probe.err")"
stop_logger
stop "$candump_pid" >/dev/null 2>&1
# The frames on the bus are the ones computed here: every one decodes through the DBC with a
# good CRC, and the alive counter steps by one.
phase "(b) analysis"
grep ' 210#' "$tmp/b_bus.log" >"$tmp/b_bus.210"
"$candecode" --dbc config/can/brake-stand.dbc <"$tmp/b_bus.210" >"$tmp/b_bus.decoded" ||
  fail "candecode rejected a frame this script computed: $(grep -v 'crc=ok' "$tmp/b_bus.decoded" | head -n 3)"
n_bus=$(grep -c 'crc=ok' "$tmp/b_bus.decoded")
period_b=$(awk '{ t = substr($1, 2, length($1) - 2) } NR == 1 { t0 = t } END { printf "%.2f", (t - t0) / (NR - 1) * 1000 }' "$tmp/b_bus.210")
measured "(b) canplayer: $n_bus of 650 frames on the bus, mean period $period_b ms, all CRC ok"
[ "$n_bus" = 650 ] || fail "(b) $n_bus frames on the bus, expected 650"
measured "(b) brake-hil: $(grep -E '^  (overruns|CAN)' "$tmp/hil_b.out" | tr -s ' ' | tr '\n' ';')"
"$py" "$e2e_dir/compare_sim.py" "(b) canplayer, lcm-probe" "$tmp/sim.csv" "$tmp/b.csv" \
  "$t_event" 3 "$j_min" "$j_max" 20 || fail "(b) lcm-probe: the HIL does not follow simulate"
check_decoder "$tmp/b.lcm"
"$dump" "$tmp/b.lcm" >"$tmp/b.lcm.all.csv" || fail "lcmlog-dump $tmp/b.lcm failed"
"$py" "$e2e_dir/compare_sim.py" "(b) canplayer, lcm-logger" "$tmp/sim.csv" \
  "$tmp/b.lcm.all.csv" "$t_event" 3 "$j_min" "$j_max" 20 ||
  fail "(b) lcm-logger file: the HIL does not follow simulate"

# Neither run was penalised before its application (a stand timeout applies full service
# too, and would have moved the application without a command).
for r in a b; do
  fields "$tmp/$r.lcm" valve | "$py" -c '
import csv, sys
cmds = [int(x) for x in sys.argv[1].split()]
rows = list(csv.DictReader(sys.stdin))
bad = [r["step"] for r in rows if r["penalty_active"] == "1" and int(r["step"]) <= min(cmds)]
sys.exit("penalty before the application at steps %s" % bad[:5] if bad else 0)
' "$(awk -F, '$3 == "BRAKE_HIL_COMMAND" && $10 == 3 { print $8 }' "$tmp/$r.lcm.all.csv")" ||
    fail "($r) the stand timeout penalty was applied before the full-service command"
done
pass "(a) and (b): no penalty before the application"
phase "end"
done_ok
