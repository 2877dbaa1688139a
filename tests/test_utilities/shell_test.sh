# shellcheck shell=bash
# Sourced by the shell tests that keep their evidence on failure (tests/tools/lcm2csv_test.sh,
# tests/tools/plot_test.sh):
#
#   source shell_test.sh
#   shell_test_begin NAME   # $tmp: a fresh directory, removed at exit only if the test set
#                           # ok=1 (and KEEP=1 is not set); $py: Debian's python3
#   fail "why"              # prints FAIL: why, exits 1 (the evidence is kept)
#   pass "what"             # prints PASS: what

shell_test_begin() {
  tmp=$(mktemp -d "${TMPDIR:-/tmp}/$1.XXXXXX")
  ok=0
  trap shell_test_cleanup EXIT
  py=/usr/bin/python3
  [ -x "$py" ] || py=python3
}

shell_test_cleanup() {
  if [ "$ok" = 1 ] && [ "${KEEP:-0}" != 1 ]; then rm -rf "$tmp"; else echo "evidence kept in $tmp"; fi
}

fail() {
  echo "FAIL: $*"
  exit 1
}

pass() { echo "PASS: $*"; }
