#!/usr/bin/env bash
# e2e_gauges: `brake-hil run` sends EMULATOR_GAUGES (0x310) and EMULATOR_STATUS (0x311) to the
# stand every 50 ms (config/can/can-map.yaml); they decode through the DBC (candecode): on a
# charged train in release ER and BP read 90 psi, MR 140 psi, the speed 0.00 mph (the train
# stands on level track with the throttle idle), every status frame's CRC is ok.
#
# Run by ctest inside tools/vcan-sandbox:
#   gauges_test.sh BRAKE_HIL VIRTUAL_STAND LCM_PROBE LCMLOG_DUMP CANDECODE
source "$(dirname "${BASH_SOURCE[0]}")/e2e_lib.sh" gauges "$@"

cars=20
bg stand "$stand" --can vcan0 --once release --duration 60
stand_pid=$bg_pid
wait_stand_frames 20 || fail "virtual-stand sent nothing within 20 s: $(cat "$tmp/stand.err")"
start_hil hil --cars $cars --stats-json "$tmp/hil.json"
sleep_s 1
start_candump emu vcan0,310:7FE
sleep_s 5
stop "$candump_pid" >/dev/null 2>&1
stop_hil hil
stop "$stand_pid" INT >/dev/null 2>&1

grep -E ' 31[01]#' "$tmp/emu.log" >"$tmp/emu.frames"
"$candecode" --dbc config/can/brake-stand.dbc <"$tmp/emu.frames" >"$tmp/emu.decoded"
rc=$?
[ $rc = 0 ] || fail "candecode exit $rc: $(grep -v 'crc=ok' "$tmp/emu.decoded" | grep -v GAUGES | head -n 3)"
# Period per ID from the kernel receive times candump prints: mean = span / (n - 1). The
# publisher keeps an absolute 50 ms schedule (a late send does not shift the next), so the
# mean is 50 ms up to the first and last frames' lateness; 10 % is the issue's bound.
for id in 310 311; do
  read -r n mean <<<"$(awk -v id=$id '$3 ~ "^" id "#" { t = substr($1, 2, length($1) - 2);
    if (n == 0) t0 = t; n++ } END { printf "%d %.3f", n, (n > 1 ? (t - t0) / (n - 1) * 1000 : 0) }' "$tmp/emu.log")"
  measured "0x$id: $n frames, mean period $mean ms"
  awk -v m="$mean" -v n="$n" 'BEGIN { exit !(n >= 50 && m >= 45 && m <= 55) }' ||
    fail "0x$id: $n frames, mean period $mean ms (expected >= 50 frames, 45..55 ms)"
done
n_status=$(grep -c ' EMULATOR_STATUS ' "$tmp/emu.decoded")
n_status_ok=$(grep ' EMULATOR_STATUS ' "$tmp/emu.decoded" | grep -c 'crc=ok$')
measured "status frames: $n_status, CRC ok: $n_status_ok; $(grep ' EMULATOR_STATUS ' "$tmp/emu.decoded" | tail -n 1)"
[ "$n_status" -gt 0 ] && [ "$n_status" = "$n_status_ok" ] || fail "status CRC: $n_status_ok of $n_status ok"
grep ' EMULATOR_STATUS ' "$tmp/emu.decoded" | grep -q 'PenaltyActive=1' && fail "status shows a penalty"
# Gauges: 0.1 psi per bit. The charged train sits at the feed valve's 90 psi (620.528 kPa:
# ER 90.0 exactly); the head of the pipe equals it in release with no leakage modelled;
# +-0.2 psi covers rounding and a tick of flow. MR is the train file's 140 psi (12-bit
# signals, 0..409.5 psi). Speed (signed, 0.01 mph/bit) is the 5th signal: the scenario-less
# run starts at rest and nothing moves it, so it reads 0.00 mph exactly.
read -r n_g bad_g sample <<<"$(awk '/ EMULATOR_GAUGES / { n++;
  er = $4; bp = $6; mr = $8; v = $12; sub("ER=", "", er); sub("BP=", "", bp); sub("MR=", "", mr);
  ok_v = (v ~ /^Speed=-?[0-9]+\.[0-9][0-9]$/ && $13 == "mph"); sub("Speed=", "", v);
  er += 0; bp += 0; mr += 0; v += 0;
  if (er < 89.8 || er > 90.2 || bp < 89.8 || bp > 90.2 || mr != 140.0 || !ok_v || v != 0) bad++
  s = $4 "," $6 "," $8 "," $12 }
  END { print n + 0, bad + 0, s }' "$tmp/emu.decoded")"
measured "gauge frames: $n_g, outside ER/BP 90 +- 0.2 psi, MR != 140 or speed != 0.00 mph: $bad_g; last: $sample"
[ "$n_g" -gt 0 ] && [ "$bad_g" = 0 ] || fail "gauges: $bad_g of $n_g frames off: $(grep GAUGES "$tmp/emu.decoded" | head -n 2)"
done_ok
