#!/usr/bin/env bash
# Real-time factor of the whole system: runs a scenario (default: the rotation) in lockstep
# through deploy/run.sh and prints sim time over wall time and the CPU time of each process,
# once with the default loopback profile and once under the secure profile (DDS Security:
# authentication, encryption, access control) on the same seed, so the cost of security shows.
# Target: at least 20x faster than real time on a 2-core machine, in either profile. A
# benchmark, not a test.
#   deploy/bench_system.sh [SCENARIO.yaml] [RUNS]
set -euo pipefail
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
scenario=${1:-$top/deploy/scenarios/rotation.yaml}
runs=${2:-3}
"$top/deploy/setup.sh"
"$top/deploy/build.sh" >/dev/null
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
      f"real-time factor {sim / wall:5.1f}x (target >= 20x)  CPU: {cpu}")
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
print(f"mean real-time factor: loopback {l:.1f}x, secure {s:.1f}x (target >= 20x); "
      f"secure runs at {100 * s / l:.0f} % of loopback's speed, with {mean('secure', 2) / mean('loopback', 2):.2f}x its CPU")
PY
rm -f "$results"
