# shellcheck shell=bash
# Sourced by the LCM tests that use udpm:// multicast for real (tests/tools/lcm_spy_test.sh,
# tests/drivers/lcm/java/decode_all_test.sh). Multicast must never leave the machine, so they
# run in a private network namespace whose only interface is lo, with 224.0.0.0/4 routed to
# lo (LCM URLs with ttl=0 as well).
#
#   source lcm_netns.sh
#   lcm_netns_enter "$@"   # re-executes the calling script in the namespace (once)
#
# As root: `unshare --net`; otherwise `unshare --user --map-root-user --net` (needs
# unprivileged user namespaces). Fails (exit 1) with the reason if neither works.

lcm_netns_fail() {
  echo "FAIL: $*" >&2
  exit 1
}

lcm_netns_enter() {
  if [[ "${BRAKE_HIL_IN_LCM_NETNS:-}" != 1 ]]; then
    command -v unshare >/dev/null 2>&1 || lcm_netns_fail "unshare not found (apt-get install util-linux)"
    command -v ip >/dev/null 2>&1 || lcm_netns_fail "ip not found (apt-get install iproute2)"
    local flags=(--net)
    [[ "$(id -u)" == 0 ]] || flags=(--user --map-root-user --net)
    unshare "${flags[@]}" true 2>/dev/null ||
      lcm_netns_fail "cannot make a private network namespace (unshare ${flags[*]}): run as root"
    export BRAKE_HIL_IN_LCM_NETNS=1
    exec unshare "${flags[@]}" bash "$0" "$@"
  fi
  # Inside: lo only, up, multicast on, the multicast range routed to it.
  ip link set lo up || lcm_netns_fail "ip link set lo up failed in the namespace"
  ip link set lo multicast on || lcm_netns_fail "ip link set lo multicast on failed"
  ip route add 224.0.0.0/4 dev lo || lcm_netns_fail "ip route add 224.0.0.0/4 dev lo failed"
  local others
  others="$(ip -o link show | awk -F': ' '$2 != "lo"' || true)"
  [[ -z "${others}" ]] || lcm_netns_fail "the namespace has interfaces besides lo: ${others}"
  ip route get 239.255.76.67 | grep -q ' dev lo ' ||
    lcm_netns_fail "239.255.76.67 does not route via lo: $(ip route get 239.255.76.67)"
}
