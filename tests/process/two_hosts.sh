#!/usr/bin/env bash
# Two "hosts" on one machine: network namespaces A and B joined by a veth pair (10.231.0.1/24
# in A, 10.231.0.2/24 in B), nothing else in either but its loopback. A runs rimp-sim (and, in
# the clear, the Fast DDS discovery server: RIMP_DDS_PROFILE=discovery_server); B runs
# rimp-informative, rimp-reactive, rimp-symbolic and `rimp monitor`. Used by test_security (root).
#
# usage: two_hosts.sh BUILD_DIR SOURCE_DIR OUT_DIR TAG SCENARIO [--secure]
#   TAG: up to 6 characters, unique among concurrent runs (names the namespaces and links).
# Exit: the monitor's code (0 accomplished), 77 when namespaces cannot be made (the reason on
# stderr), 1 on a set-up failure. Leaves OUT_DIR/{*.log,summary.json,veth_a.json,veth_b.json,
# sockets_a.txt,sockets_b.txt}. The namespaces are removed on every exit.
set -uo pipefail
[[ $# -ge 5 ]] || { sed -n '2,13p' "$0" >&2; exit 2; }
build=$1 src=$2 out=$3 tag=$4 scenario=$5 secure=${6:-}
a=rimp-$tag-a; b=rimp-$tag-b; va=rimp${tag}a; vb=rimp${tag}b
mkdir -p "$out"
pids=()
cleanup() {
  for (( i=${#pids[@]}-1; i>=0; i-- )); do kill -INT "${pids[$i]}" 2>/dev/null; wait "${pids[$i]}" 2>/dev/null; done
  ip netns del "$a" 2>/dev/null; ip netns del "$b" 2>/dev/null
  ip link del "$va" 2>/dev/null
  return 0
}
trap cleanup EXIT
trap 'exit 4' INT TERM

if ! err=$(ip netns add "$a" 2>&1); then echo "cannot create a network namespace: $err" >&2; exit 77; fi
ip netns add "$b" || exit 77
if ! err=$(ip link add "$va" type veth peer name "$vb" 2>&1); then echo "cannot create a veth pair: $err" >&2; exit 77; fi
ip link set "$va" netns "$a" && ip link set "$vb" netns "$b" || exit 1
ip -n "$a" addr add 10.231.0.1/24 dev "$va" && ip -n "$b" addr add 10.231.0.2/24 dev "$vb" || exit 1
for ns in "$a" "$b"; do ip -n "$ns" link set lo up || exit 1; done
ip -n "$a" link set "$va" up && ip -n "$b" link set "$vb" up || exit 1

# In the clear: a discovery server in A (fast-discovery-server itself: the `fastdds discovery`
# wrapper does not pass SIGINT on). Under --secure: the lan transport (multicast discovery over
# the veth) with DDS Security, because Fast DDS 2.9.1's discovery server does not serve secure
# clients: a secure server takes a GUID prefix derived from its certificate instead of server
# id 0's, and once clients are given that prefix their secure discovery endpoints fail to
# register ("Security manager returns an error for reader ...|ff.2.0.c7"), so nothing matches.
export RIMP_DOMAIN_ID=0 RIMP_DDS_DIR="$src/deploy/dds" RIMP_CLOCK_MODE=lockstep RIMP_STOP_WITH_PARENT=1
if [[ "$secure" == --secure ]]; then
  "$src/deploy/security/make_pki.sh" "$out/pki" >/dev/null || exit 1
  export RIMP_DDS_PROFILE=lan RIMP_DDS_SECURITY=1 RIMP_SECURITY_DIR="$out/pki"
else
  export RIMP_DDS_PROFILE=discovery_server RIMP_DISCOVERY_SERVER=10.231.0.1:11811
fi
rimp="$build/services/cli/rimp"
in_ns() { local ns=$1 name=$2; shift 2; ip netns exec "$ns" "$@" >"$out/$name.log" 2>&1 & pids+=($!); }
ready() { ip netns exec "$1" "$rimp" wait "$2" --timeout 60 2>>"$out/$2.log" || { echo "$2 did not become ready" >&2; tail -5 "$out/$2.log" >&2; exit 1; }; }

[[ "$RIMP_DDS_PROFILE" == discovery_server ]] && in_ns "$a" discovery fast-discovery-server -i 0 -l 10.231.0.1 -p 11811
in_ns "$a" rimp-sim "$build/sim/rimp-sim" "$scenario" --summary "$out/summary.json"
ready "$a" rimp-sim
in_ns "$b" rimp-informative "$build/services/informative/app/rimp-informative" "$scenario"
ready "$b" rimp-informative
in_ns "$b" rimp-reactive "$build/services/reactive/app/rimp-reactive" "$scenario"
ready "$b" rimp-reactive
in_ns "$b" rimp-symbolic "$build/services/symbolic/app/rimp-symbolic" "$scenario" --state "$out/symbolic_state.json"
ready "$b" rimp-symbolic
ip netns exec "$b" "$rimp" monitor --time-limit 600 >"$out/monitor.log" 2>&1 &
monitor=$!
# What is bound while the run goes on: every UDP socket of each namespace.
sleep 3
ip netns exec "$a" ss -uanpH >"$out/sockets_a.txt"
ip netns exec "$b" ss -uanpH >"$out/sockets_b.txt"
code=0; wait "$monitor" || code=$?
ip -n "$a" -s -j link show "$va" >"$out/veth_a.json"
ip -n "$b" -s -j link show "$vb" >"$out/veth_b.json"
ip -n "$a" -s -j link show lo >"$out/lo_a.json"
exit "$code"
