#!/usr/bin/env bash
# cli_test: the command-line surface a newcomer meets first.
#  - `--help` works (exit 0, a usage text naming the command) for brake-hil, each of its
#    subcommands, every built tool given on the command line and every script in tools/.
#  - `brake-hil check-config`: every shipped config file is valid (exit 0, one "ok" line each);
#    bad files exit 2 with a line naming the file and the key; a missing file names the file;
#    nothing is simulated (no CSV appears).
#  - `brake-hil simulate` draws a progress bar on a terminal (a pty from script(1)) for a run of
#    several seconds and erases it before the summary; piped, no bar (no carriage return).
#
#   cli_test.sh BRAKE_HIL [TOOL_BINARY...]
set -uo pipefail
hil=${1:?usage: cli_test.sh BRAKE_HIL [TOOL_BINARY...]}
shift
src=${BRAKE_HIL_SOURCE_DIR:-$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)}
tmp=$(mktemp -d "${TMPDIR:-/tmp}/cli_test.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
failures=0
pass() { echo "PASS: $*"; }
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }

# --- --help everywhere ---------------------------------------------------------------------
check_help() {  # NAME CMD...
  local name=$1; shift
  local out rc
  out=$("$@" --help 2>&1); rc=$?
  if [ $rc -eq 0 ] && [ "$(printf '%s\n' "$out" | wc -l)" -ge 3 ] &&
     printf '%s' "$out" | grep -qiE 'usage|options|--'; then
    pass "$name --help"
  else
    fail "$name --help: exit $rc, output: $(printf '%s' "$out" | head -n 3)"
  fi
}
check_help "brake-hil" "$hil"
for sub in simulate run check-config; do check_help "brake-hil $sub" "$hil" "$sub"; done
for bin in "$@"; do check_help "$(basename "$bin")" "$bin"; done
for script in "$src"/tools/* "$src"/tools/plot/plot; do
  [ -f "$script" ] && [ -x "$script" ] || continue
  head -c 2 "$script" | grep -q '#!' || continue
  check_help "tools/$(basename "$script")" "$script"
done
out=$("$hil" simulate --no-such-flag 2>&1); rc=$?
if [ $rc -eq 2 ] && printf '%s' "$out" | grep -q -- --no-such-flag; then
  pass "an unknown flag exits 2 naming it"
else
  fail "unknown flag: exit $rc: $out"
fi

# --- check-config ---------------------------------------------------------------------------
shipped=("$src"/config/trains/*.yaml "$src"/config/scenarios/*.yaml "$src"/config/tracks/*.yaml
         "$src"/config/can/*.yaml "$src"/config/can/*.dbc)
(cd "$tmp" && "$hil" check-config "${shipped[@]}") >"$tmp/ok.out" 2>&1; rc=$?
oks=$(grep -c '^ok ' "$tmp/ok.out")
if [ $rc -eq 0 ] && [ "$oks" -eq ${#shipped[@]} ]; then
  pass "check-config: all ${#shipped[@]} shipped files are valid"
else
  fail "check-config of the shipped files: exit $rc, $oks of ${#shipped[@]} ok: $(cat "$tmp/ok.out")"
fi
for kind in train scenario track can-map dbc; do
  grep -q "^ok  *$kind " "$tmp/ok.out" || fail "check-config took no shipped file for a $kind"
done
ls "$tmp"/*.csv >/dev/null 2>&1 && fail "check-config wrote a CSV"

bad="$src/tests/config/bad"
(cd "$tmp" && "$hil" check-config "$src/config/trains/single-car.yaml" "$bad/can-map-unknown-key.yaml" \
   "$bad/malformed.yaml" "$tmp/missing.yaml") >"$tmp/bad.out" 2>&1; rc=$?
echo "[measured] check-config on bad files: exit $rc"; sed 's/^/  /' "$tmp/bad.out"
if [ $rc -eq 2 ] &&
   grep -q '^ok .*single-car.yaml' "$tmp/bad.out" &&
   grep -q '^error .*can-map-unknown-key.yaml: command.timout: unknown key' "$tmp/bad.out" &&
   grep -q '^error .*malformed.yaml: (yaml): malformed YAML at line' "$tmp/bad.out" &&
   grep -q '^error .*missing.yaml: (file): cannot read' "$tmp/bad.out"; then
  pass "check-config: bad files exit 2, each named with its key; the good one still checked"
else
  fail "check-config on bad files (exit $rc)"
fi
printf 'name: x\nfoo: 1\n' >"$tmp/what.yaml"
"$hil" check-config "$tmp/what.yaml" >"$tmp/what.out" 2>&1; rc=$?
if [ $rc -eq 2 ] && grep -q 'cannot tell what this file is' "$tmp/what.out"; then
  pass "check-config: a file of no known kind is refused"
else
  fail "check-config unknown kind: exit $rc: $(cat "$tmp/what.out")"
fi
"$hil" check-config --kind track "$src/config/trains/single-car.yaml" >"$tmp/kind.out" 2>&1; rc=$?
if [ $rc -eq 2 ] && grep -q '^error .*single-car.yaml' "$tmp/kind.out"; then
  pass "check-config --kind track on a train file is an error"
else
  fail "check-config --kind track: exit $rc: $(cat "$tmp/kind.out")"
fi
"$hil" check-config --kind bogus "$src/config/trains/single-car.yaml" >"$tmp/kb.out" 2>&1; rc=$?
[ $rc -eq 2 ] && grep -q -- "--kind 'bogus'" "$tmp/kb.out" && pass "check-config --kind bogus exits 2" ||
  fail "check-config --kind bogus: exit $rc: $(cat "$tmp/kb.out")"

# --- progress bar -----------------------------------------------------------------------------
# release-after-full-service with the train: 700 s of model time, about 9 s here (well over the
# bar's 3 s threshold even on a machine three times faster).
scen="$src/config/scenarios/release-after-full-service.yaml"
if command -v script >/dev/null; then
  script -qec "'$hil' simulate --scenario '$scen' --out '$tmp/tty.csv'" "$tmp/tty.log" >/dev/null 2>&1
  rc=$?
  wall=$(grep -o 'in [0-9.]* s wall' "$tmp/tty.log" | head -n 1)
  if [ $rc -eq 0 ] && grep -q $'\r\[#' "$tmp/tty.log" && grep -q '% *t = ' "$tmp/tty.log" &&
     grep -q $'\r\e\[Ksimulated ' "$tmp/tty.log"; then
    pass "simulate on a terminal draws a progress bar and erases it before the summary ($wall)"
  else
    fail "simulate on a terminal: exit $rc, no bar or not erased ($wall): $(tr '\r' '\n' <"$tmp/tty.log" | head -n 5)"
  fi
  script -qec "'$hil' simulate --no-progress --no-train --scenario '$scen' --out '$tmp/np.csv'" "$tmp/np.log" >/dev/null 2>&1
  grep -q '\[#' "$tmp/np.log" && fail "--no-progress still drew a bar" || pass "--no-progress draws no bar"
else
  fail "script(1) (util-linux) is missing: cannot give simulate a terminal"
fi
"$hil" simulate --no-train --scenario "$scen" --out "$tmp/pipe.csv" >"$tmp/pipe.out" 2>"$tmp/pipe.err"; rc=$?
if [ $rc -eq 0 ] && ! grep -q $'\r' "$tmp/pipe.out" "$tmp/pipe.err" && grep -q '^simulated ' "$tmp/pipe.out"; then
  pass "piped simulate prints its summary and no progress bar"
else
  fail "piped simulate: exit $rc, or carriage returns in its output"
fi
# The bar goes to stderr only: the terminal run's CSV is the same as a piped run's.
cmp -s "$tmp/pipe.csv" "$tmp/np.csv" && pass "the CSV does not depend on the terminal" ||
  fail "the --no-train CSV differs between the terminal and the piped run"

[ $failures -eq 0 ] || { echo "$failures check(s) failed"; exit 1; }
echo "all checks passed"
