# Network namespaces for running the valet system as if on a LAN: one
# namespace per process (PREFIX-NAME), each with an eth0 whose peer (vK, K
# from 1 in the order given) sits on a bridge in PREFIX-hub. Sourced by the
# system test and the end-to-end benchmark; needs root.
#
#   avp_netns_up PREFIX NET NAME...   make them; NET is the /24's first three
#                                     octets (e.g. 10.77.181); returns 1 with
#                                     the kernel's words on stderr if refused
#   avp_netns_down PREFIX NAME...     remove them (quietly, whatever exists)
#   avp_netns_bytes PREFIX K          "RX TX" of vK: bytes from and to the
#                                     K-th process's namespace

avp_netns_down() {
  local prefix=$1 n
  shift
  for n in "$@"; do ip netns del "$prefix-$n" 2>/dev/null || true; done
  ip netns del "$prefix-hub" 2>/dev/null || true
}

avp_netns_up() {
  local prefix=$1 net=$2 k=1 n ns
  shift 2
  # Each step checked: called as a condition, set -e does not stop it.
  ip netns add "$prefix-hub" || return 1
  ip -n "$prefix-hub" link add br0 type bridge || return 1
  ip -n "$prefix-hub" link set br0 up || return 1
  for n in "$@"; do
    ns="$prefix-$n"
    ip netns add "$ns" || return 1
    ip -n "$ns" link set lo up || return 1
    ip -n "$prefix-hub" link add "v$k" type veth peer name eth0 netns "$ns" || return 1
    ip -n "$prefix-hub" link set "v$k" master br0 up || return 1
    ip -n "$ns" addr add "$net.$((k + 1))/24" dev eth0 || return 1
    ip -n "$ns" link set eth0 up || return 1
    # Multicast (SPDP discovery) leaves through eth0.
    ip -n "$ns" route add 224.0.0.0/4 dev eth0 || return 1
    k=$((k + 1))
  done
}

avp_netns_bytes() {
  local prefix=$1 k=$2 stats
  stats=/sys/class/net/v$k/statistics
  echo "$(ip netns exec "$prefix-hub" cat "$stats/rx_bytes") $(ip netns exec "$prefix-hub" cat "$stats/tx_bytes")"
}
