#!/usr/bin/env bash
# Real-time factor of the whole system: runs a scenario (default: the rotation) in lockstep
# through deploy/run.sh and prints sim time over wall time and the CPU time of each process.
# Target: at least 20x faster than real time on a 2-core machine. A benchmark, not a test.
#   deploy/bench_system.sh [SCENARIO.yaml] [RUNS]
set -euo pipefail
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
scenario=${1:-$top/deploy/scenarios/rotation.yaml}
runs=${2:-3}
"$top/deploy/setup.sh"
"$top/deploy/build.sh" >/dev/null
for i in $(seq 1 "$runs"); do
  out=$(mktemp -d /tmp/rimp-bench-XXXXXX)
  "$top/deploy/run.sh" "$scenario" --seed "$i" --out "$out" >/dev/null 2>&1 || true
  python3 - "$out" "$i" <<'PY'
import json, sys
out, run = sys.argv[1], sys.argv[2]
s = json.load(open(f"{out}/summary.json")); o = json.load(open(f"{out}/outcome.json"))
wall = o["wall_seconds"]; sim = s["sim_time"]
cpu = ", ".join(f"{k} {v:.1f} s" for k, v in o["cpu_seconds"].items())
print(f"run {run}: {o['outcome']:<12} sim {sim:7.1f} s  wall {wall:6.1f} s  real-time factor {sim / wall:5.1f}x (target >= 20x)  CPU: {cpu}")
PY
done
