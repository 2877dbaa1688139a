#!/usr/bin/env bash
# e2e_exit_codes: `brake-hil run` start-up failures exit with the documented status and a
# message naming the culprit (no CAN needed: run on the host, without the sandbox).
#   3: the CAN interface is unusable (here: an interface that does not exist, nosuch0; on a
#      kernel without SocketCAN the socket itself fails, also 3, and the message still names it)
#   2: a bad flag (--period-ms 2 with a 1 ms model step)
# LCM is off (--lcm-url ''): on the host the default udpm URL is refused before CAN is opened
# (that refusal is exit 2 too, and would hide the CAN check).
#   exit_codes_test.sh BRAKE_HIL
set -uo pipefail
hil=${1:?usage: exit_codes_test.sh BRAKE_HIL}
tmp=$(mktemp -d "${TMPDIR:-/tmp}/e2e_exit_codes.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
failures=0

"$hil" run --can nosuch0 --lcm-url '' --duration 1 >"$tmp/can.out" 2>"$tmp/can.err"
rc=$?
echo "[measured] --can nosuch0: exit $rc: $(cat "$tmp/can.err")"
if [ $rc = 3 ] && grep -q nosuch0 "$tmp/can.err"; then
  echo "PASS: --can nosuch0 exits 3 naming nosuch0"
else
  echo "FAIL: --can nosuch0: exit $rc (expected 3), stderr: $(cat "$tmp/can.err")"
  failures=$((failures + 1))
fi

"$hil" run --can nosuch0 --lcm-url '' --period-ms 2 >"$tmp/flag.out" 2>"$tmp/flag.err"
rc=$?
echo "[measured] --period-ms 2: exit $rc: $(cat "$tmp/flag.err")"
if [ $rc = 2 ] && grep -q -- --period-ms "$tmp/flag.err"; then
  echo "PASS: --period-ms 2 exits 2 naming --period-ms"
else
  echo "FAIL: --period-ms 2: exit $rc (expected 2), stderr: $(cat "$tmp/flag.err")"
  failures=$((failures + 1))
fi

[ $failures = 0 ] || exit 1
echo "all checks passed"
