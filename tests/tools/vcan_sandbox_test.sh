#!/usr/bin/env bash
# Checks tools/vcan-sandbox: vcan0 exists and carries frames, exit statuses pass through
# (and 124 on timeout), environment, directory and awkward arguments arrive intact, output is
# streamed while the command runs, two sandboxes run at once, and absolute CLOCK_MONOTONIC
# sleeps keep a 1 ms period inside it.
#
#   tests/tools/vcan_sandbox_test.sh [PATH_TO_sleep_lateness_probe]
#
# Without the probe path the probe is compiled with ${CXX:-c++}. Needs can-utils.
set -uo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
src=$(cd "$here/../.." && pwd)
sandbox=$src/tools/vcan-sandbox
tmp=$(mktemp -d "${TMPDIR:-/tmp}/vcan_sandbox_test.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
failures=0
pass() { echo "PASS: $*"; }
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }

probe=${1:-}
if [ -z "$probe" ]; then
  probe=$tmp/sleep_lateness_probe
  "${CXX:-c++}" -O2 -std=c++20 -o "$probe" "$here/sleep_lateness_probe.cc" ||
    { echo "FAIL: cannot compile the sleep probe"; exit 1; }
fi

echo "--- $("$sandbox" --check)"

# 1. vcan0 exists, is up and carries a frame from cansend to candump.
out=$("$sandbox" -- sh -c 'ip -d link show vcan0; candump -n1 vcan0 & sleep 0.3;
  cansend vcan0 123#DEADBEEF; wait' 2>&1)
rc=$?
if [ $rc = 0 ] && grep -q 'vcan0: <NOARP,UP' <<<"$out" && grep -q 'vcan' <<<"$out" &&
   grep -Eq 'vcan0 +123 +\[4\] +DE AD BE EF' <<<"$out"; then
  pass "vcan0 is up and candump received 123#DEADBEEF"
else
  fail "vcan0 frame round trip (rc=$rc): $out"
fi

# 2. Exit statuses pass through.
"$sandbox" false; rc=$?
[ $rc = 1 ] && pass "false -> 1" || fail "false returned $rc, expected 1"
"$sandbox" -- sh -c 'exit 7'; rc=$?
[ $rc = 7 ] && pass "exit 7 -> 7" || fail "exit 7 returned $rc"
"$sandbox" true; rc=$?
[ $rc = 0 ] && pass "true -> 0" || fail "true returned $rc"

# 3. Environment and working directory.
mkdir -p "$tmp/work dir"
out=$(cd "$tmp/work dir" && BRAKE_HIL_SANDBOX_PROBE='a b "c" $d' LCM_DEFAULT_URL='udpm://239.255.76.67:7667?ttl=0' \
  GTEST_FILTER='X.*' "$sandbox" -- sh -c 'printf "%s|%s|%s|%s|%s|%s\n" "$BRAKE_HIL_SANDBOX_PROBE" \
  "$LCM_DEFAULT_URL" "$GTEST_FILTER" "$PWD" "$HOME" "$PATH"')
expect="a b \"c\" \$d|udpm://239.255.76.67:7667?ttl=0|X.*|$tmp/work dir|$HOME|$PATH"
[ "$out" = "$expect" ] && pass "environment and directory preserved" ||
  fail "environment: got '$out', expected '$expect'"

# 4. Arguments with spaces, quotes, globs and empty strings arrive intact.
args=('a b' "it's" '"double"' '' '$HOME' '*' 'tab	here' 'back\slash')
want=$(printf '<%s>\n' "${args[@]}")
got=$("$sandbox" -- printf '<%s>\n' "${args[@]}")
[ "$got" = "$want" ] && pass "arguments intact" || fail "arguments: got '$got', expected '$want'"

# 5. stdout and stderr stay separate.
got_out=$("$sandbox" -- sh -c 'echo to-out; echo to-err >&2' 2>"$tmp/err")
got_err=$(cat "$tmp/err")
[ "$got_out" = to-out ] && [ "$got_err" = to-err ] && pass "stdout/stderr separate" ||
  fail "stdout '$got_out' stderr '$got_err'"

# 6. Output is streamed while the command is still running.
"$sandbox" -- sh -c 'echo early; sleep 4; echo late' >"$tmp/live" &
live_pid=$!
seen_early_while_running=0
for _ in $(seq 1 200); do
  if grep -q early "$tmp/live" && ! grep -q late "$tmp/live"; then
    kill -0 $live_pid 2>/dev/null && seen_early_while_running=1
    break
  fi
  sleep 0.1
done
wait $live_pid
[ $seen_early_while_running = 1 ] && [ "$(cat "$tmp/live")" = "$(printf 'early\nlate')" ] &&
  pass "output streamed live" || fail "output not streamed live: '$(cat "$tmp/live")'"

# 7. Two sandboxes at once, each with its own vcan0.
for i in 1 2; do
  "$sandbox" -- sh -c "candump -n1 vcan0 & sleep 0.5; cansend vcan0 10$i#0$i; wait" \
    >"$tmp/par$i" 2>&1 &
  eval "par_pid$i=\$!"
done
wait "$par_pid1"; rc1=$?
wait "$par_pid2"; rc2=$?
if [ $rc1 = 0 ] && [ $rc2 = 0 ] && grep -Eq 'vcan0 +101 +\[1\] +01' "$tmp/par1" &&
   grep -Eq 'vcan0 +102 +\[1\] +02' "$tmp/par2"; then
  pass "two sandboxes in parallel"
else
  fail "parallel: rc $rc1 $rc2: $(cat "$tmp/par1" "$tmp/par2")"
fi

# 8. Timeout: 124, and within the timeout plus boot and kill time.
t0=$(date +%s%N)
"$sandbox" --timeout 3 -- sleep 60 2>"$tmp/err"; rc=$?
t1=$(date +%s%N)
dt_ms=$(((t1 - t0) / 1000000))
[ $rc = 124 ] && [ $dt_ms -lt 20000 ] && grep -q 'timed out' "$tmp/err" &&
  pass "timeout -> 124 after $dt_ms ms" || fail "timeout: rc $rc after $dt_ms ms: $(cat "$tmp/err")"

# 9. Bad option -> 2 naming it.
"$sandbox" --timeout abc true 2>"$tmp/err"; rc=$?
[ $rc = 2 ] && grep -q -- '--timeout' "$tmp/err" && pass "bad option -> 2" ||
  fail "bad option: rc $rc: $(cat "$tmp/err")"

# 10. Clocks. The guest's clock runs at the host's rate: a 2 s guest sleep starts and ends
# (guest CLOCK_REALTIME) inside the host's window around the run. Absolute 1 ms sleeps
# (what the real-time loop does) work: 1000 periods take at least 1.0 s and under 2 s, mean
# lateness under 5 ms (loose: CI machines are loaded; the figures are printed, and timing
# targets live in tools/timing-run) (measured on the project machine under
# UML: mean 0.22 ms, p99 1.5 ms; native host: mean 0.11 ms). The p99/max are printed, not
# asserted: they depend on the host's load.
h0=$(date +%s%N)
out=$("$sandbox" -- sh -c 'date +%s%N; sleep 2; date +%s%N')
h1=$(date +%s%N)
g0=$(sed -n 1p <<<"$out")
g1=$(sed -n 2p <<<"$out")
if [[ "$g0" =~ ^[0-9]+$ ]] && [[ "$g1" =~ ^[0-9]+$ ]]; then
  g_ms=$(((g1 - g0) / 1000000))
  if [ "$g0" -ge "$h0" ] && [ "$g1" -le "$h1" ] && [ $g_ms -ge 2000 ] && [ $g_ms -lt 2500 ]; then
    pass "guest clock at host rate: sleep 2 took $g_ms ms, inside the host window"
  else
    fail "guest clock: sleep 2 took $g_ms ms; guest [$g0, $g1] host [$h0, $h1]"
  fi
else
  fail "guest clock: no timestamps: $out"
fi
line=$("$sandbox" -- "$probe" 1000 1000)
echo "[measured] 1 ms absolute sleeps in the sandbox: $line"
elapsed=$(sed -n 's/.*elapsed_ns=\([0-9]*\).*/\1/p' <<<"$line")
mean=$(sed -n 's/.*mean_late_ns=\([0-9]*\).*/\1/p' <<<"$line")
if [ -n "$elapsed" ] && [ -n "$mean" ] && [ "$elapsed" -ge 1000000000 ] &&
   [ "$elapsed" -lt 2000000000 ] && [ "$mean" -lt 5000000 ]; then
  pass "1 ms absolute sleeps: 1000 periods in $((elapsed / 1000)) us, mean lateness $((mean / 1000)) us"
else
  fail "1 ms absolute sleeps: $line"
fi

# 11. Nothing left behind: the sandbox works in a private directory under TMPDIR and removes it.
mkdir "$tmp/private"
TMPDIR=$tmp/private "$sandbox" true
left=$(ls -A "$tmp/private" | wc -l)
[ "$left" = 0 ] && pass "temp directory removed" || fail "left in TMPDIR: $(ls -A "$tmp/private")"

if [ $failures -gt 0 ]; then
  echo "$failures check(s) failed"
  exit 1
fi
echo "all checks passed"
