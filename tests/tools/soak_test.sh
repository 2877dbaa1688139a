#!/usr/bin/env bash
# Checks tools/soak (brake-hil-soak), label soak. Modes:
#   short   10 simulated minutes of freight-100 with the train dynamics, a fixed seed: exit 0,
#           PASS, a summary with the mass budget, the memory and at least one application
#   faults  the checks fail when they should: an unbooked leak of 1 mg/s is caught as a mass
#           residual, a NaN written into the pipe as a non-finite state (exit 1 both), a bad
#           train file is exit 2
#   seed    the same seed gives the same command sequence and the same final air mass; another
#           seed gives another sequence (single-car train, air brake only: quick)
#
#   tests/tools/soak_test.sh PATH_TO_brake-hil-soak MODE
set -uo pipefail

soak=${1:?usage: soak_test.sh PATH_TO_brake-hil-soak short|faults|seed}
mode=${2:?usage: soak_test.sh PATH_TO_brake-hil-soak short|faults|seed}
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
src=$(cd "$here/../.." && pwd)
tmp=$(mktemp -d "${TMPDIR:-/tmp}/soak_test.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
failures=0
pass() { echo "PASS: $*"; }
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }

# run NAME ARGS...: runs the soak, keeps its output in $tmp/NAME.out and its status in $rc.
run() {
  local name=$1
  shift
  "$soak" "$@" >"$tmp/$name.out" 2>&1
  rc=$?
  sed "s/^/  [$name] /" "$tmp/$name.out" | tail -n 12
}

case $mode in
  short)
    run short --train "$src/config/trains/freight-100.yaml" --minutes 10 --seed 11 \
      --report-every 60 --rss-baseline-after 120
    [ "$rc" = 0 ] && pass "10 min with the train: exit 0" || fail "10 min with the train: exit $rc"
    grep -q '^brake-hil-soak: PASS$' "$tmp/short.out" && pass "PASS line" || fail "no PASS line"
    grep -q '^summary: 0.167 h simulated' "$tmp/short.out" && pass "ran the full 10 min" ||
      fail "did not run 10 min"
    [ "$(grep -c '^t ' "$tmp/short.out")" -ge 10 ] && pass "a status line a minute" ||
      fail "fewer than 10 status lines"
    grep -Eq 'mass residual: max .* of the round-off bound' "$tmp/short.out" &&
      pass "mass residual reported" || fail "no mass residual line"
    grep -Eq 'RSS: start [0-9]+ KiB, baseline [0-9]+ KiB' "$tmp/short.out" &&
      pass "RSS baseline taken" || fail "no RSS baseline"
    apps=$(sed -n 's/^  driver: \([0-9]*\) applications.*/\1/p' "$tmp/short.out")
    [ "${apps:-0}" -ge 1 ] && pass "$apps application(s) in 10 min" ||
      fail "no application in 10 min (the sequence did not exercise the brake)"
    grep -Eq '^  train: .* km travelled' "$tmp/short.out" && pass "train dynamics on" ||
      fail "no train line"
    ;;
  faults)
    run leak --train "$src/config/trains/freight-100.yaml" --minutes 3 --no-train \
      --inject-unbooked-leak 1e-6
    [ "$rc" = 1 ] && pass "unbooked leak: exit 1" || fail "unbooked leak: exit $rc (want 1)"
    grep -Eq 'FAIL at t = 0:01:00 .*mass residual .* exceeds the round-off bound' \
      "$tmp/leak.out" && pass "unbooked leak caught at the first check" ||
      fail "unbooked leak not reported as a mass residual at 60 s"
    run nan --train "$src/config/trains/freight-100.yaml" --minutes 2 --no-train \
      --inject-nan-at 30
    [ "$rc" = 1 ] && pass "NaN: exit 1" || fail "NaN: exit $rc (want 1)"
    grep -Eq 'FAIL at t = 0:00:30 .*non-finite' "$tmp/nan.out" &&
      pass "NaN caught in the step it was written" || fail "NaN not reported at 30 s"
    printf 'not: [a train\n' >"$tmp/bad.yaml"
    run bad --train "$tmp/bad.yaml" --minutes 1
    [ "$rc" = 2 ] && pass "bad train file: exit 2" || fail "bad train file: exit $rc (want 2)"
    ;;
  seed)
    common=(--train "$src/config/trains/single-car.yaml" --minutes 30 --no-train
      --report-every 600)
    run a "${common[@]}" --seed 5
    rc_a=$rc
    run b "${common[@]}" --seed 5
    rc_b=$rc
    run c "${common[@]}" --seed 6
    [ "$rc_a$rc_b$rc" = 000 ] && pass "three runs pass" || fail "exit $rc_a $rc_b $rc"
    seq_of() { sed -n 's/.*command sequence \([0-9a-f]*\)$/\1/p' "$tmp/$1.out"; }
    mass_of() { grep '^  air mass:' "$tmp/$1.out"; }
    [ -n "$(seq_of a)" ] && [ "$(seq_of a)" = "$(seq_of b)" ] &&
      pass "same seed, same sequence $(seq_of a)" || fail "same seed, sequences $(seq_of a) $(seq_of b)"
    [ "$(mass_of a)" = "$(mass_of b)" ] && pass "same seed, same air mass and budget" ||
      fail "same seed, different budgets"
    [ "$(seq_of a)" != "$(seq_of c)" ] && pass "another seed, another sequence $(seq_of c)" ||
      fail "seeds 5 and 6 gave the same sequence"
    ;;
  *)
    echo "unknown mode $mode"
    exit 2
    ;;
esac
echo "$failures failure(s)"
[ "$failures" = 0 ]
