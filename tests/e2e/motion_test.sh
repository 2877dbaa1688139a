#!/usr/bin/env bash
# e2e_motion: the stand's throttle travels the whole CAN path into the train dynamics and the
# speed comes back to the stand. virtual-stand sends release with throttle notch 8 on vcan0;
# `brake-hil run --cars 20 --initial-speed-mph 30` drives the train; EMULATOR_GAUGES (0x310)
# decoded through the DBC (candecode) must show the locomotive's speed above the start speed
# all the time, and lcm-probe must see BRAKE_HIL_MOTION.
#
# Why above: at 30 mph (13.41 m/s) notch 8 gives P / v = 2000 kW / 13.41 m/s = 149 kN at the
# rail; Davis resistance of the 20 cars and the locomotive is 20 * 2.37 + 3.3 = 51 kN
# (config/trains/freight-100.yaml: 302 lbf + 6.435 lbf/mph * 30 + 0.0425 lbf/mph2 * 900 per car),
# so the 2.76 Gg train gains ~0.035 m/s^2 = 0.08 mph/s on average. The locomotive's own speed
# (the speedometer) is not monotonic: it first runs through its free slack alone (149 kN on
# 167 t), then slows while it takes up the cars' slack, then climbs with the train (natively,
# 20 s: 30.6, 30.4 at 6 s, 31.5 mph at 20 s); it never falls back to the start speed. Without
# throttle it would fall below 30 mph from the first tick (Davis resistance, no traction).
#
# Run by ctest inside tools/vcan-sandbox:
#   motion_test.sh BRAKE_HIL VIRTUAL_STAND LCM_PROBE LCMLOG_DUMP CANDECODE
source "$(dirname "${BASH_SOURCE[0]}")/e2e_lib.sh" motion "$@"

bg stand "$stand" --can vcan0 --once release --throttle 8 --duration 60
stand_pid=$bg_pid
wait_stand_frames 20 || fail "virtual-stand sent nothing within 20 s: $(cat "$tmp/stand.err")"
start_probe motion 12
start_hil hil --cars 20 --initial-speed-mph 30 --stats-json "$tmp/hil.json"
sleep_s 1
start_candump emu vcan0,310:7FF
sleep_s 5
stop "$candump_pid" >/dev/null 2>&1
stop_hil hil
stop "$stand_pid" INT >/dev/null 2>&1
stop "$probe_pid" >/dev/null 2>&1

grep -E ' 310#' "$tmp/emu.log" >"$tmp/emu.frames"
"$candecode" --dbc config/can/brake-stand.dbc <"$tmp/emu.frames" >"$tmp/emu.decoded" ||
  fail "candecode failed: $(head -n 3 "$tmp/emu.decoded")"
# Speed is the 5th signal ("Speed=29.87 mph").
read -r n vmin vmax <<<"$(awk '/ EMULATOR_GAUGES / { v = $12; sub("Speed=", "", v); v += 0;
  if (n == 0 || v < lo) lo = v; if (n == 0 || v > hi) hi = v; n++ }
  END { print n + 0, lo + 0, hi + 0 }' "$tmp/emu.decoded")"
measured "gauge frames: $n; locomotive speed $vmin..$vmax mph (start 30.00)"
[ "$n" -ge 50 ] || fail "only $n gauge frames in 5 s"
# 30.05: above the start by more than the 0.01 mph resolution and rounding; 32: what notch 8
# could add in the ~8 s from the start at the locomotive's own 0.9 m/s^2 during its slack.
awk -v lo="$vmin" -v hi="$vmax" 'BEGIN { exit !(lo >= 30.05 && hi <= 32.0) }' ||
  fail "locomotive speed $vmin..$vmax mph: expected above 30.05 (notch 8 from 30 mph) and below 32"
grep -q '"can_accepted"' "$tmp/hil.json" || fail "no stats json"
n_motion=$(grep -c ',BRAKE_HIL_MOTION,' "$tmp/motion.csv")
measured "lcm-probe: $n_motion BRAKE_HIL_MOTION messages; last: $(grep ',BRAKE_HIL_MOTION,' "$tmp/motion.csv" | tail -n 1 | cut -c 1-160)"
[ "$n_motion" -gt 0 ] || fail "lcm-probe saw no BRAKE_HIL_MOTION: $(head -n 3 "$tmp/motion.csv") $(cat "$tmp/motion.probe.err" | head -n 3)"
done_ok
