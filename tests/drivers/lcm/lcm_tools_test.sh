#!/bin/bash
# End-to-end check of the LCM tools in separate processes, without multicast:
#  1. lcm-test-publisher writes a log through liblcm's file:// provider; lcmlog-dump must find
#     exactly the messages the publisher's schedule implies, all decodable, steps contiguous.
#  2. The same publisher over tcpq:// (LCM's Java hub on 127.0.0.1, lossless TCP) to
#     lcm-probe in another process: exact counts, and every command's frame-to-receive
#     latency at least the 250 us the publisher puts between frame_utime and utime.
#  3. lcmlog-dump on damaged files: truncated tail (warning, exit 0; --strict exit 1) and a
#     file that is not a log (exit 1, names the sync word).
# Usage: lcm_tools_test.sh PUBLISHER PROBE DUMP
set -euo pipefail
publisher="$1"
probe="$2"
dump="$3"
tmp="$(mktemp -d)"
hub_pid=""
cleanup() {
  if [[ -n "${hub_pid}" ]]; then kill "${hub_pid}" 2>/dev/null || true; fi
  rm -rf "${tmp}"
}
trap cleanup EXIT
fail() {
  echo "FAIL: $*" >&2
  exit 1
}
# count CSV_FILE COLUMN VALUE: rows whose column COLUMN equals VALUE
count() { awk -F, -v c="$2" -v v="$3" 'NR > 1 && $c == v { n++ } END { print n + 0 }' "$1"; }

# --- 1. file:// log -> lcmlog-dump -------------------------------------------------------
# 0.5 s at 1000 Hz = steps 0..499: 500 valve, train every 10 -> 50 pipe + 50 cars + 50
# motion, command every 50 -> 10, stats once a second -> 1 (step 0).
"${publisher}" --lcm-url "file://${tmp}/run.lcmlog?mode=w" --rate 1000 --duration 0.5 \
  --cars 100 --train-every 10 --command-every 50 >/dev/null
"${dump}" "${tmp}/run.lcmlog" >"${tmp}/dump.csv"
[[ "$(head -1 "${tmp}/dump.csv" | cut -d, -f3)" == channel ]] || fail "dump header"
for expect in BRAKE_HIL_VALVE:500 BRAKE_HIL_PIPE:50 BRAKE_HIL_CARS:50 BRAKE_HIL_MOTION:50 \
  BRAKE_HIL_COMMAND:10 BRAKE_HIL_STATS:1; do
  channel="${expect%%:*}"
  n="$(count "${tmp}/dump.csv" 3 "${channel}")"
  [[ "${n}" == "${expect##*:}" ]] || fail "log: ${channel}: ${n} events, expected ${expect##*:}"
done
[[ "$(count "${tmp}/dump.csv" 5 0)" == 0 ]] || fail "log: undecodable events"
# Valve steps 0..499 in order (column 8 = step).
awk -F, '$3 == "BRAKE_HIL_VALVE" { if ($8 != n + 0) { print "step " $8 " expected " n + 0; exit 1 } n++ }' \
  "${tmp}/dump.csv" || fail "log: valve steps not contiguous"
# Cars: 100 per message (column 14 = count).
[[ "$(awk -F, '$3 == "BRAKE_HIL_CARS" && $14 != 100' "${tmp}/dump.csv" | wc -l)" == 0 ]] ||
  fail "log: cars_t without 100 cars"
# Motion: 101 vehicles (the locomotive + 100 cars), type train_motion_t, decoded.
[[ "$(awk -F, '$3 == "BRAKE_HIL_MOTION" && ($6 != "train_motion_t" || $5 != 1 || $14 != 101)' \
  "${tmp}/dump.csv" | wc -l)" == 0 ]] || fail "log: train_motion_t without 101 vehicles"
echo "file:// log: 661 events, counts and steps as scheduled"

# --- 3. damaged logs ------------------------------------------------------------------------
size="$(stat -c %s "${tmp}/run.lcmlog")"
head -c $((size - 3)) "${tmp}/run.lcmlog" >"${tmp}/cut.lcmlog"
"${dump}" --summary "${tmp}/cut.lcmlog" >"${tmp}/cut.out" 2>"${tmp}/cut.err" ||
  fail "truncated log: exit $?"
grep -q "file ends inside the event" "${tmp}/cut.err" || fail "truncated log: no warning"
if "${dump}" --strict "${tmp}/cut.lcmlog" >/dev/null 2>&1; then fail "--strict accepted a truncated log"; fi
printf 'this is not an LCM log at all, no sync word' >"${tmp}/junk.lcmlog"
if "${dump}" "${tmp}/junk.lcmlog" >/dev/null 2>"${tmp}/junk.err"; then fail "junk accepted"; fi
grep -q "sync word" "${tmp}/junk.err" || fail "junk: message does not name the sync word"
echo "damaged logs: reported"

# --- 2. tcpq:// across processes -----------------------------------------------------------
lcm_jar=/usr/share/java/lcm.jar
if ! command -v java >/dev/null 2>&1 || [[ ! -f "${lcm_jar}" ]]; then
  echo "SKIP tcpq part: java or ${lcm_jar} missing (liblcm-java, a JRE)"
  exit 0
fi
port=$((20000 + $$ % 20000))
java -cp "${lcm_jar}" lcm.lcm.TCPService "${port}" >"${tmp}/hub.out" 2>&1 &
hub_pid=$!
for _ in $(seq 100); do
  (exec 3<>"/dev/tcp/127.0.0.1/${port}") 2>/dev/null && break
  kill -0 "${hub_pid}" 2>/dev/null || fail "LCM hub did not start: $(cat "${tmp}/hub.out")"
  sleep 0.1
done
url="tcpq://127.0.0.1:${port}"
"${probe}" --lcm-url "${url}" --duration 30 --csv "${tmp}/probe.csv" >"${tmp}/probe.out" \
  2>"${tmp}/probe.err" &
probe_pid=$!
for _ in $(seq 100); do
  grep -q "listening" "${tmp}/probe.err" && break
  sleep 0.1
done
sleep 0.5  # the subscription reaches the hub asynchronously
"${publisher}" --lcm-url "${url}" --rate 1000 --duration 0.5 --cars 100 --train-every 10 \
  --command-every 50 >/dev/null
sleep 1  # let the hub forward the tail (its p99 forwarding delay here is ~70 ms)
kill -INT "${probe_pid}"
wait "${probe_pid}" || fail "lcm-probe exit $?: $(cat "${tmp}/probe.err")"
for expect in BRAKE_HIL_VALVE:500 BRAKE_HIL_PIPE:50 BRAKE_HIL_CARS:50 BRAKE_HIL_MOTION:50 \
  BRAKE_HIL_COMMAND:10 BRAKE_HIL_STATS:1; do
  channel="${expect%%:*}"
  n="$(count "${tmp}/probe.csv" 2 "${channel}")"
  [[ "${n}" == "${expect##*:}" ]] || fail "tcpq: ${channel}: ${n} messages, expected ${expect##*:}"
done
# Column 29 = latency_us (commands; the last column): causality plus the publisher's 250 us
# frame offset.
[[ "$(head -1 "${tmp}/probe.csv" | cut -d, -f29)" == latency_us ]] || fail "probe CSV header"
awk -F, '$2 == "BRAKE_HIL_COMMAND" && ($29 == "" || $29 < 250) { bad++ } END { exit bad > 0 }' \
  "${tmp}/probe.csv" || fail "tcpq: a command latency below 250 us"
grep -q "BRAKE_HIL_VALVE *valve_state_t *500 " "${tmp}/probe.out" ||
  fail "tcpq: summary table: $(cat "${tmp}/probe.out")"
echo "tcpq: 661 messages received in another process, latencies >= 250 us"
cat "${tmp}/probe.out"
