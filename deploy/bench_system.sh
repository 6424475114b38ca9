#!/usr/bin/env bash
# Real-time factor of the whole system: runs a scenario (default: the rotation) in lockstep
# through deploy/run.sh (recording on) and prints sim time over wall time, then the time per
# step split into simulator (sensors + physics, timed inside rimp-sim), its hand-off to DDS,
# and its wait for the controller's command (rimp-reactive's work plus both DDS hops), and the
# CPU time per step of every process (from /proc: DDS threads included). Each run is made once
# with the default loopback profile and once under the secure profile (DDS Security:
# authentication, encryption, access control) on the same seed, so the cost of security shows.
# The machine's load is printed too: on a shared machine the CPU figures are the ones to compare.
# Target: at least 150x faster than real time on a 2-core machine (issue 14). A benchmark, not a test.
#   deploy/bench_system.sh [SCENARIO.yaml] [RUNS]     RIMP_BENCH_SKIP_BUILD=1: use ./build as it is
set -euo pipefail
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
scenario=${1:-$top/deploy/scenarios/rotation.yaml}
runs=${2:-3}
if [[ "${RIMP_BENCH_SKIP_BUILD:-}" != 1 ]]; then
  "$top/deploy/setup.sh"
  "$top/deploy/build.sh" >/dev/null
fi
echo "bench_system: load average $(cut -d' ' -f1-3 /proc/loadavg), $(nproc) cores"
results=$(mktemp /tmp/rimp-bench-XXXXXX.txt)
for i in $(seq 1 "$runs"); do
  for profile in loopback secure; do
    out=$(mktemp -d /tmp/rimp-bench-XXXXXX)
    flag=(); [[ "$profile" == secure ]] && flag=(--secure)
    RIMP_SECURITY_DIR="" "$top/deploy/run.sh" "$scenario" --seed "$i" "${flag[@]}" --out "$out" >/dev/null 2>&1 || true
    python3 - "$out" "$i" "$profile" "$results" <<'PY'
import json, sys
out, run, profile, results = sys.argv[1:5]
s = json.load(open(f"{out}/summary.json")); o = json.load(open(f"{out}/outcome.json"))
wall = o["wall_seconds"]; sim = s["sim_time"]
cpu = ", ".join(f"{k} {v:.1f} s" for k, v in o["cpu_seconds"].items())
print(f"run {run} {profile:<8}: {o['outcome']:<12} sim {sim:7.1f} s  wall {wall:6.1f} s  "
      f"real-time factor {sim / wall:5.1f}x (target >= 150x)  CPU: {cpu}")
t = s.get("timing")
if t and t["steps"] > 0:
    n = t["steps"]
    us = lambda seconds: 1e6 * seconds / n
    print(f"       per step ({n} steps): wall {us(wall):6.0f} us = simulator {us(t['compute_seconds']):5.0f} us"
          f" + DDS hand-off {us(t['publish_seconds']):5.0f} us + waiting for the command {us(t['wait_seconds']):5.0f} us"
          f" (controller + middleware) + other {us(wall - t['compute_seconds'] - t['publish_seconds'] - t['wait_seconds']):5.0f} us")
    print("       CPU per step: " + ", ".join(f"{k} {us(v):.0f} us" for k, v in o["cpu_seconds"].items())
          + f"; total {us(sum(o['cpu_seconds'].values())):.0f} us")
with open(results, "a") as f:
    f.write(f"{profile} {sim / wall} {sum(o['cpu_seconds'].values())}\n")
PY
  done
done
python3 - "$results" <<'PY'
import sys
rows = [l.split() for l in open(sys.argv[1])]
mean = lambda p, i: sum(float(r[i]) for r in rows if r[0] == p) / max(1, sum(r[0] == p for r in rows))
l, s = mean("loopback", 1), mean("secure", 1)
print(f"mean real-time factor: loopback {l:.1f}x, secure {s:.1f}x (target >= 150x); "
      f"secure runs at {100 * s / l:.0f} % of loopback's speed, with {mean('secure', 2) / mean('loopback', 2):.2f}x its CPU")
PY
rm -f "$results"
