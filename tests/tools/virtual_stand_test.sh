#!/usr/bin/env bash
# Checks tools/virtual-stand on a vcan0 (inside tools/vcan-sandbox) against candump: frames
# every period on an absolute schedule, alive counter 0..15 cycling, CRC-8 J1850 valid (an
# independent implementation here, checked on "123456789" = 0x4B), the scenario's handle at
# the right time, the scenario's throttle / dynamic brake notches (byte 4), --throttle and
# --dynamic-brake with --once (and their interlock), each --corrupt fault, --silent-after,
# gauges/status decoding (with the signed speed), exit status 3
# for a missing interface and 0 on SIGINT. Layout from config/can/brake-stand.dbc.
#
#   tests/tools/virtual_stand_test.sh PATH_TO_virtual-stand
set -uo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
src=$(cd "$here/../.." && pwd)

if [ "${1:-}" != --inside ]; then
  stand=${1:?usage: virtual_stand_test.sh PATH_TO_virtual-stand}
  stand=$(cd "$(dirname "$stand")" && pwd)/$(basename "$stand")
  exec "$src/tools/vcan-sandbox" --timeout 300 -- bash "${BASH_SOURCE[0]}" --inside "$stand"
fi
stand=$2
tmp=$(mktemp -d "${TMPDIR:-/tmp}/virtual_stand_test.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
failures=0
pass() { echo "PASS: $*"; }
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }

# CRC-8 SAE J1850 (poly 0x1D, init 0xFF, xorout 0xFF) over hex bytes given as arguments.
crc8() {
  local crc=255 b i
  for b in "$@"; do
    crc=$((crc ^ 16#$b))
    for i in 1 2 3 4 5 6 7 8; do
      if ((crc & 128)); then crc=$((((crc << 1) ^ 0x1D) & 255)); else crc=$(((crc << 1) & 255)); fi
    done
  done
  echo $((crc ^ 255))
}
check_value=$(crc8 31 32 33 34 35 36 37 38 39)
[ "$check_value" = 75 ] && pass "test CRC-8 J1850 check value 0x4B" ||
  fail "test CRC implementation gives $check_value for 123456789, expected 75"

# capture FILE CMD...: candump of ID 0x210 on vcan0 while CMD runs. candump is known to be
# listening once it has logged a marker frame (0x7FF) sent here (a fixed sleep is not enough
# under load: exec is slow in UML); FILE gets the 0x210 frames only.
capture() {
  local file=$1 i
  shift
  stdbuf -oL candump -L vcan0,210:7FF,7FF:7FF >"$file.raw" &
  local dump=$!
  for i in $(seq 1 100); do
    cansend vcan0 7FF#00
    grep -q ' 7FF#' "$file.raw" && break
    sleep 0.1
  done
  local s0
  s0=$(date +%s%N)
  "$@" >"$file.out" 2>&1
  echo $? >"$file.rc"
  echo $((($(date +%s%N) - s0) / 1000000)) >"$file.ms"
  sleep 0.2
  kill $dump
  wait $dump 2>/dev/null
  grep ' 210#' "$file.raw" >"$file"
  true
}
# late FILE: the stand's "late ticks skipped" count (ticks it woke more than a period late for).
late() { sed -n 's/.*late ticks skipped: \([0-9]*\).*/\1/p' "$1.out"; }

# analyse FILE: prints "n first_t last_t" and writes FILE.tsv: t_us dlc b0..b7 per frame.
analyse() {
  local file=$1 ts frame id data
  : >"$file.tsv"
  while read -r ts _ frame; do
    ts=${ts#(}; ts=${ts%)}
    id=${frame%%#*}; data=${frame#*#}
    local us=$((10#${ts%.*} * 1000000 + 10#${ts#*.}))
    local bytes=() i
    for ((i = 0; i < ${#data}; i += 2)); do bytes+=("${data:i:2}"); done
    echo "$us $id ${#bytes[@]} ${bytes[*]}" >>"$file.tsv"
  done <"$file"
}

# 1. --once: 100 frames, period, counter, CRC, handle byte, DLC.
capture "$tmp/once" "$stand" --can vcan0 --once full_service --count 100
analyse "$tmp/once"
n=$(wc -l <"$tmp/once.tsv")
[ "$(cat "$tmp/once.rc")" = 0 ] && [ "$n" = 100 ] && pass "--once --count 100 sent 100 frames" ||
  fail "--once: rc $(cat "$tmp/once.rc"), $n frames: $(cat "$tmp/once.out")"
grep -q 'frames sent: 100, TX errors: 0' "$tmp/once.out" && pass "summary: 100 sent, 0 TX errors" ||
  fail "summary: $(tail -n 1 "$tmp/once.out")"
bad_crc=0; bad_counter=0; bad_shape=0; k=0
while read -r us id dlc b0 b1 b2 b3 b4 b5 b6 b7; do
  [ "$id" = 210 ] && [ "$dlc" = 8 ] && [ "$b0" = 03 ] && [ "$b1$b2$b3$b4$b5" = 0000000000 ] ||
    bad_shape=$((bad_shape + 1))
  [ $((16#$b6)) = $((k % 16)) ] || bad_counter=$((bad_counter + 1))
  [ "$(crc8 $b0 $b1 $b2 $b3 $b4 $b5 $b6)" = $((16#$b7)) ] || bad_crc=$((bad_crc + 1))
  k=$((k + 1))
done <"$tmp/once.tsv"
[ $bad_shape = 0 ] && pass "every frame: id 0x210, DLC 8, full_service (3), reserved 0" ||
  fail "$bad_shape frames with a wrong id/DLC/handle/reserved byte"
[ $bad_counter = 0 ] && pass "alive counter 0,1,..,15,0,.. in all $k frames" ||
  fail "$bad_counter frames with an unexpected counter"
[ $bad_crc = 0 ] && pass "CRC valid in all $k frames" || fail "$bad_crc frames with a bad CRC"
# Period: tick k is due at start + k * 20 ms (absolute), so the span of 100 frames is
# (99 + L) * 20 ms, L = ticks the stand skipped because it woke more than a period late,
# up to the wake-up lateness of the first and last frame (under UML p99 lateness is
# 1.5-3 ms on a quiet machine), and single intervals are 20 ms +- two wake-ups' lateness.
late_once=$(late "$tmp/once")
late_once=${late_once:-0}
read -r span_us max_dev_us within5 <<<"$(awk 'NR > 1 { d = $1 - prev; e = d - 20000;
  if (e < 0) e = -e; if (e > m) m = e; if (e <= 5000) w++ } NR == 1 { first = $1 }
  { prev = $1 } END { print prev - first, m, w }' "$tmp/once.tsv")"
nominal=$(((99 + late_once) * 20000))
echo "[measured] 99 intervals: span $span_us us (nominal $nominal, $late_once late ticks skipped), max |interval - 20 ms| $max_dev_us us, $within5 of 99 within 5 ms"
# Bounds are loose on purpose (CI machines are loaded; timing targets live in benchmarks and
# tools/timing-run): the absolute schedule must not drift by more than one period over 100
# frames (ticks it skipped after a stall are counted in the nominal span).
[ "$span_us" -ge $((nominal - 20000)) ] && [ "$span_us" -le $((nominal + 20000)) ] &&
  pass "span of 100 frames $((nominal / 1000)) +- 20 ms (absolute schedule, no drift)" ||
  fail "span $span_us us, expected $nominal +- 20000"
# No interval may come near the emulator's 500 ms stand timeout (a longer gap would apply the
# penalty brake); CI machines have stalled the sandbox for 140 ms, so the bound is 400 ms.
[ "$max_dev_us" -le 380000 ] && pass "every interval under 400 ms, max |interval - 20 ms| $max_dev_us us ($within5 of 99 within 5 ms)" ||
  fail "intervals: max deviation $max_dev_us us"

# 2. A scenario in real time: release, throttle notch 4 at 0.25 s, full service at 0.5 s,
# throttle off and dynamic brake notch 6 at 0.75 s, service zone 0.5 at 1 s, dynamic brake
# off at 1.25 s, emergency at 1.5 s, end at 2 s. Frame k carries HandleAt(k * 20 ms) in byte
# 0-1 and PowerAt(k * 20 ms) in byte 4 (throttle bits 0-3, dynamic brake bits 4-7).
cat >"$tmp/scenario.yaml" <<'EOF'
name: stand-test
description: "virtual-stand test"
duration: 2 s
events:
  - {t: 0.25 s, throttle: 4}
  - {t: 0.5 s, handle: full_service}
  - {t: 0.75 s, throttle: 0, dynamic_brake: 6}
  - {t: 1 s, handle: service_zone, service_fraction: 0.5}
  - {t: 1.25 s, dynamic_brake: 0}
  - {t: 1.5 s, handle: emergency}
EOF
capture "$tmp/scn" "$stand" --can vcan0 --scenario "$tmp/scenario.yaml"
analyse "$tmp/scn"
wrong=0; wrong_power=0; frames=0; first_us=""; k=0
while read -r us id dlc b0 b1 b2 b3 b4 rest; do
  # The tick a frame belongs to, from its time since the first frame (robust to a skipped
  # tick on a loaded machine; lateness is far below half a period).
  [ -n "$first_us" ] || first_us=$us
  k=$((((us - first_us) + 10000) / 20000))
  t_ms=$((k * 20))
  if [ $t_ms -lt 500 ]; then want=0000; elif [ $t_ms -lt 1000 ]; then want=0300
  elif [ $t_ms -lt 1500 ]; then want=0264; else want=0600; fi  # 0x64 = 100 * 0.5 % = 50 %
  [ "$b0$b1" = $want ] || wrong=$((wrong + 1))
  if [ $t_ms -lt 250 ]; then power=00; elif [ $t_ms -lt 750 ]; then power=04
  elif [ $t_ms -lt 1250 ]; then power=60; else power=00; fi
  [ "$b4" = $power ] || wrong_power=$((wrong_power + 1))
  frames=$((frames + 1))
done <"$tmp/scn.tsv"
late_scn=$(late "$tmp/scn")
[ "$(cat "$tmp/scn.rc")" = 0 ] && [ $k = 100 ] && [ $frames = $((101 - ${late_scn:-0})) ] &&
  [ $wrong = 0 ] && [ $wrong_power = 0 ] &&
  pass "scenario: ticks 0..100 over 0..2 s ($frames frames), handle, service position and notches as scheduled" ||
  fail "scenario: rc $(cat "$tmp/scn.rc"), last tick $k, $frames frames, $wrong with the wrong handle, $wrong_power with the wrong notches: $(cat "$tmp/scn.out")"
grep -q '^t=1.0 handle=service_zone@0.5 power=DB6 ER=- ' "$tmp/scn.out" &&
  pass "once-a-second line shows t, handle and power" || fail "gauge line: $(cat "$tmp/scn.out")"

# 2b. --once with a notch: byte 4 carries it in every frame; both at once is refused (2).
capture "$tmp/notch" "$stand" --can vcan0 --once release --count 10 --dynamic-brake 8
analyse "$tmp/notch"
n=$(awk '$8 == "80"' "$tmp/notch.tsv" | wc -l)  # columns: us id dlc b0 b1 b2 b3 b4 ...
[ "$(cat "$tmp/notch.rc")" = 0 ] && [ "$n" = 10 ] && pass "--dynamic-brake 8: byte 4 = 0x80 in all 10 frames" ||
  fail "--dynamic-brake 8: $n of 10 frames with byte 4 = 0x80: $(cat "$tmp/notch.out")"
"$stand" --can vcan0 --once release --throttle 2 --dynamic-brake 1 >"$tmp/both" 2>&1; rc=$?
[ $rc = 2 ] && grep -q interlock "$tmp/both" && pass "--throttle with --dynamic-brake -> 2 (interlock)" ||
  fail "--throttle 2 --dynamic-brake 1: rc $rc: $(cat "$tmp/both")"

# 3. Faults: each frame carries exactly the requested fault.
for fault in crc counter dlc range notch interlock; do
  capture "$tmp/$fault" "$stand" --can vcan0 --once release --count 20 --corrupt $fault
  analyse "$tmp/$fault"
  ok=0; k=0
  while read -r us id dlc b0 b1 b2 b3 b4 b5 b6 b7; do
    crc_ok=0
    [ "$dlc" = 8 ] && [ "$(crc8 $b0 $b1 $b2 $b3 $b4 $b5 $b6)" = $((16#$b7)) ] && crc_ok=1
    case $fault in
      crc) [ $crc_ok = 0 ] && [ "$dlc" = 8 ] && [ $((16#$b6)) = $((k % 16)) ] && ok=$((ok + 1)) ;;
      counter) [ $crc_ok = 1 ] && [ "$b6" = 00 ] && ok=$((ok + 1)) ;;
      dlc) [ "$dlc" = 7 ] && ok=$((ok + 1)) ;;
      range) [ $crc_ok = 1 ] && [ $((16#$b0)) -gt 6 ] && [ $((16#$b6)) = $((k % 16)) ] && ok=$((ok + 1)) ;;
      # Throttle 9 (out of range), dynamic brake 0; then both notches nonzero (the interlock).
      notch) [ $crc_ok = 1 ] && [ "$b4" = 09 ] && [ $((16#$b6)) = $((k % 16)) ] && ok=$((ok + 1)) ;;
      interlock) [ $crc_ok = 1 ] && [ $((16#$b4 & 15)) -ge 1 ] && [ $((16#$b4 >> 4)) -ge 1 ] &&
        [ $((16#$b6)) = $((k % 16)) ] && ok=$((ok + 1)) ;;
    esac
    k=$((k + 1))
  done <"$tmp/$fault.tsv"
  [ $k = 20 ] && [ $ok = 20 ] && pass "--corrupt $fault: all 20 frames carry the fault" ||
    fail "--corrupt $fault: $ok of $k frames as expected"
done

# 4. --silent-after: sends 0.5 s worth, keeps running (listening) to --duration.
capture "$tmp/silent" "$stand" --can vcan0 --once release --duration 1.5 --silent-after 0.5
n=$(wc -l <"$tmp/silent")
run_ms=$(cat "$tmp/silent.ms")
late_silent=$(late "$tmp/silent")
[ "$n" -ge $((25 - ${late_silent:-0})) ] && [ "$n" -le 25 ] && [ $run_ms -ge 1500 ] &&
  pass "--silent-after 0.5: $n frames, the stand ran $run_ms ms" ||
  fail "--silent-after: $n frames, $run_ms ms"

# 5. Gauges and status coming back: ER 90.0, BP 85.0, MR 140.0, BC 12.5 psi (12 bits each at
# 0.1 psi: 900, 850, 1400, 125 packed from bit 0), speed -12.34 mph (int16 -1234 = 0xFB2E in
# bytes 6-7); flow 12.3 cfm, penalty; every 50 ms.
status="7B 00 01 00 00 00 00"
status_frame="311#$(tr -d ' ' <<<"$status")$(printf '%02X' "$(crc8 $status)")"
# cangen (one process, 50 ms gaps) rather than a cansend loop: exec is slow under UML.
"$stand" --can vcan0 --once release --duration 3.5 >"$tmp/gauges.out" 2>&1 &
stand_pid=$!
sleep 0.5
cangen vcan0 -I 310 -L 8 -D 84233578D5072EFB -g 50 -n 40 &
g1=$!
cangen vcan0 -I 311 -L 8 -D "${status_frame#311#}" -g 50 -n 40 &
g2=$!
wait $g1 $g2 $stand_pid
if grep -q 'ER=90.0 BP=85.0 MR=140.0 BC=12.5 speed=-12.34 mph flow=12.3 cfm PENALTY' "$tmp/gauges.out"; then
  pass "gauges and status decoded"
else
  fail "gauges: $(cat "$tmp/gauges.out")"
fi
mean=$(sed -n 's/.*gauge frames received: 40 (mean period \([0-9.]*\) ms).*/\1/p' "$tmp/gauges.out")
# cangen sleeps 50 ms between frames (relative sleeps): the mean is 50 ms plus its
# per-frame overhead and wake-up lateness (under 1 ms measured under UML), so 50..55 ms.
if [ -n "$mean" ] && awk -v m="$mean" 'BEGIN { exit !(m >= 50 && m < 55) }'; then
  pass "40 gauge frames counted, mean period $mean ms"
else
  fail "gauge count/period: $(tail -n 1 "$tmp/gauges.out")"
fi

# 6. Missing interface -> 3 naming it; bad flag -> 2.
"$stand" --can vcan9 --once release >"$tmp/e3" 2>&1; rc=$?
[ $rc = 3 ] && grep -q vcan9 "$tmp/e3" && pass "missing interface -> 3" ||
  fail "missing interface: rc $rc: $(cat "$tmp/e3")"
"$stand" --can vcan0 --corrupt bits --once release >"$tmp/e2" 2>&1; rc=$?
[ $rc = 2 ] && grep -q -- --corrupt "$tmp/e2" && pass "bad --corrupt -> 2" ||
  fail "bad flag: rc $rc: $(cat "$tmp/e2")"

# 7. SIGINT -> exit 0 with the summary.
"$stand" --can vcan0 --once release --duration 60 >"$tmp/int" 2>&1 &
pid=$!
sleep 1
kill -INT $pid
wait $pid; rc=$?
[ $rc = 0 ] && grep -q 'frames sent:' "$tmp/int" && pass "SIGINT -> 0 with summary" ||
  fail "SIGINT: rc $rc: $(cat "$tmp/int")"

if [ $failures -gt 0 ]; then
  echo "$failures check(s) failed"
  exit 1
fi
echo "all checks passed"
