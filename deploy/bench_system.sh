#!/usr/bin/env bash
# Real-time factor of the whole system: runs a scenario (default: the rotation) in lockstep
# through deploy/run.sh (recording on) and prints sim time over wall time, then the time per
# step split into simulator (sensors + physics, timed inside rimp-sim), its hand-off to DDS,
# and its wait for the controller's command (rimp-reactive's work plus both DDS hops), and the
# CPU time per step of every process (from /proc: DDS threads included), and the in-loop factor
# (sim time over the wall time from the first step to the last) beside the run's, with the wall
# time before the first step and after the last (the whole-run factor is the bar's figure).
# Each run is made once with the default loopback profile and once under the secure profile
# (DDS Security: authentication, encryption, access control) on the same seed, so the cost of
# security shows (RIMP_BENCH_PROFILES="loopback" runs only the first).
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
  for profile in ${RIMP_BENCH_PROFILES:-loopback secure}; do
    out=$(mktemp -d /tmp/rimp-bench-XXXXXX)
    flag=(); [[ "$profile" == secure ]] && flag=(--secure)
    RIMP_SECURITY_DIR="" "$top/deploy/run.sh" "$scenario" --seed "$i" "${flag[@]}" --out "$out" >/dev/null 2>&1 || true
    python3 - "$out" "$i" "$profile" "$results" <<'PY'
import json, sys
out, run, profile, results = sys.argv[1:5]
s = json.load(open(f"{out}/summary.json")); o = json.load(open(f"{out}/outcome.json"))
wall = o["wall_seconds"]; sim = s["sim_time"]
t, ph = s.get("timing"), o.get("phases")
# Steps made before run.sh saw every process ready (the first action can come before
# rimp-symbolic's readiness report is read) are the run's too: the wall counts from the first of
# the two, so no sim time goes uncharged.
if t and ph and t.get("first_step_unix") and t["first_step_unix"] < ph["started_unix"]:
    wall += ph["started_unix"] - t["first_step_unix"]
cpu = ", ".join(f"{k} {v:.1f} s" for k, v in o["cpu_seconds"].items())
print(f"run {run} {profile:<8}: {o['outcome']:<12} sim {sim:7.1f} s  wall {wall:6.1f} s  "
      f"real-time factor {sim / wall:5.1f}x (target >= 150x)  CPU: {cpu}")
if t and t["steps"] > 0:
    n = t["steps"]
    us = lambda seconds: 1e6 * seconds / n
    print(f"       per step ({n} steps): wall {us(wall):6.0f} us = simulator {us(t['compute_seconds']):5.0f} us"
          f" + DDS hand-off {us(t['publish_seconds']):5.0f} us + waiting for the command {us(t['wait_seconds']):5.0f} us"
          f" (controller + middleware) + other {us(wall - t['compute_seconds'] - t['publish_seconds'] - t['wait_seconds']):5.0f} us")
    print("       CPU per step: " + ", ".join(f"{k} {us(v):.0f} us" for k, v in o["cpu_seconds"].items())
          + f"; total {us(sum(o['cpu_seconds'].values())):.0f} us")
    if ph and t.get("first_step_unix"):
        loop = t["last_step_unix"] - t["first_step_unix"]
        print(f"       in the loop (first step to last) {loop:5.2f} s: in-loop factor {sim / max(loop, 1e-9):5.1f}x; "
              f"the run's wall = lead-in {max(0.0, t['first_step_unix'] - ph['started_unix']):4.2f} s (all ready to the first step)"
              f" + loop + tail {ph['ended_unix'] - t['last_step_unix']:4.2f} s (last step to the monitor's end); "
              f"outside it: start-up {ph['start_up_seconds']:4.2f} s, shutdown {ph['shut_down_seconds']:4.2f} s")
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
if any(r[0] == "secure" for r in rows):
    print(f"mean real-time factor: loopback {l:.1f}x, secure {s:.1f}x (target >= 150x); "
          f"secure runs at {100 * s / l:.0f} % of loopback's speed, with {mean('secure', 2) / mean('loopback', 2):.2f}x its CPU")
else:
    print(f"mean real-time factor: loopback {l:.1f}x (target >= 150x)")
PY
rm -f "$results"
