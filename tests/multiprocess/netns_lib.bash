# "Hosts" in network namespaces for the multi-process tests and benchmarks (sourced after
# cluster_lib.bash, not a test itself). Every host is a namespace with one veth link (eth0,
# 192.0.2.INDEX/24, the documentation range) to a bridge that lives in a namespace of its own,
# never in the root namespace: the hosts reach each other and nothing else, so no test traffic
# can leave the machine. Each link is shaped with tbf in both directions (the kernel here has tbf
# and htb, no netem). Everything is deleted when the script ends, also on failure.
#   netns_require                   skip (ctest code 77) unless namespaces can be made here
#   netns_bridge                    the bridge namespace (call once, first)
#   netns_host NAME INDEX           a host at 192.0.2.INDEX, reachable as $(netns_ip NAME)
#   in_host NAME CMD ARGS...        runs CMD inside host NAME (foreground)
#   $(on_host NAME) CMD ARGS...     the same as a command prefix, for `start` and `&`: ip netns
#                                   exec becomes CMD, so $! / LAST_PID is CMD's own pid
#   netns_link NAME up|down         the host's cable: its port on the bridge
#   netns_bytes NAME                bytes the host's link has carried (sent + received)
NETNS_PREFIX=k10-$$-
NETNS_BRIDGE=${NETNS_PREFIX}br
NETNS_RATE=${K10_NETNS_RATE:-1gbit}
# tbf needs a bucket of at least rate/HZ (0.5 MB at 1 Gbit/s and HZ 250) plus a GSO packet.
NETNS_BURST=${K10_NETNS_BURST:-1mb}
NETNS_MADE=()
declare -A NETNS_INDEX

netns_teardown() {
    local ns p i
    for ((i = ${#NETNS_MADE[@]} - 1; i >= 0; i--)); do
        ns=${NETNS_MADE[$i]}
        # Whatever still runs inside (sshd's sessions, remote clients) goes with its namespace.
        for p in $(ip netns pids "$ns" 2>/dev/null); do kill -KILL "$p" 2>/dev/null; done
        ip netns del "$ns" 2>/dev/null
    done
    NETNS_MADE=()
}

netns_require() {
    [ "$(id -u)" = 0 ] || skip "network namespaces need root (run the suite as root)"
    command -v ip > /dev/null && command -v tc > /dev/null || skip "iproute2 (ip, tc) is missing"
    ip netns add "${NETNS_PREFIX}probe" 2> /dev/null || skip "cannot create network namespaces here"
    ip netns del "${NETNS_PREFIX}probe"
    CLEANUP_HOOKS+=(netns_teardown)
}

# shape NS DEV: tbf on the device's egress.
netns_shape() {
    tc -n "$1" qdisc add dev "$2" root tbf rate "$NETNS_RATE" burst "$NETNS_BURST" latency 20ms \
        || fail "tc tbf on $2 in $1 failed (does the kernel have sch_tbf?)"
}

netns_bridge() {
    ip netns add "$NETNS_BRIDGE" || fail "ip netns add $NETNS_BRIDGE failed"
    NETNS_MADE+=("$NETNS_BRIDGE")
    ip -n "$NETNS_BRIDGE" link set lo up
    ip -n "$NETNS_BRIDGE" link add br0 type bridge || fail "cannot create a bridge"
    ip -n "$NETNS_BRIDGE" link set br0 up
}

netns_host() {
    local name=$1 idx=$2 ns=${NETNS_PREFIX}$1
    ip netns add "$ns" || fail "ip netns add $ns failed"
    NETNS_MADE+=("$ns")
    NETNS_INDEX[$name]=$idx
    ip -n "$ns" link set lo up
    # Both ends are created inside their namespaces: nothing appears in the root namespace.
    ip link add eth0 netns "$ns" type veth peer name "p$idx" netns "$NETNS_BRIDGE" \
        || fail "cannot create the veth link of $name"
    ip -n "$NETNS_BRIDGE" link set "p$idx" master br0 up
    ip -n "$ns" addr add "192.0.2.$idx/24" dev eth0
    ip -n "$ns" link set eth0 up
    netns_shape "$ns" eth0
    netns_shape "$NETNS_BRIDGE" "p$idx"
}

netns_ip() { echo "192.0.2.${NETNS_INDEX[$1]}"; }
netns_name() { echo "${NETNS_PREFIX}$1"; }
in_host() {
    local ns=${NETNS_PREFIX}$1
    shift
    ip netns exec "$ns" "$@"
}
on_host() { echo "ip netns exec ${NETNS_PREFIX}$1"; }
netns_link() { ip -n "$NETNS_BRIDGE" link set "p${NETNS_INDEX[$1]}" "$2"; }
netns_bytes() {
    local ns=${NETNS_PREFIX}$1
    echo $(($(ip netns exec "$ns" cat /sys/class/net/eth0/statistics/rx_bytes) + \
        $(ip netns exec "$ns" cat /sys/class/net/eth0/statistics/tx_bytes)))
}
