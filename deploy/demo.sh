#!/usr/bin/env bash
# The README's demo command: installs what is missing, builds, and runs the default scenario.
#
# Until the controllers are wired in (see the open issues), the demo drives the simulated robot
# with a scripted command sequence through rimp's own DDS tools and prints the run summary:
# rimp-sim owns the world; `rimp pub cmd_vel` answers each simulator step with a command.
set -euo pipefail
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
scenario=${1:-$top/deploy/scenarios/single_object.yaml}

"$top/deploy/setup.sh"
"$top/deploy/build.sh" >/dev/null
build=${RIMP_BUILD_DIR:-$top/build}
sim="$build/sim/rimp-sim"
rimp="$build/services/cli/rimp"

# Loopback-only DDS on a domain of our own, so the demo never multicasts or meets other runs.
export RIMP_DDS_PROFILE=loopback
export RIMP_DDS_DIR="$top/deploy/dds"
export RIMP_CLOCK_MODE=lockstep
export RIMP_DOMAIN_ID=${RIMP_DOMAIN_ID:-$(( 100 + $$ % 100 ))}

"$rimp" scenario check "$scenario"
out="$top/runs/$(date +%Y%m%d-%H%M%S)-demo"
mkdir -p "$out"
echo "demo: scenario $scenario on DDS domain $RIMP_DOMAIN_ID; run folder $out"

"$sim" "$scenario" --summary "$out/summary.json" >"$out/sim.log" 2>&1 &
sim_pid=$!
cleanup() { kill -INT "$sim_pid" 2>/dev/null || true; wait "$sim_pid" 2>/dev/null || true; }
trap cleanup EXIT INT TERM

# Readiness: the simulator's NodeStatus (transient-local, so it is there once published).
"$rimp" echo node/status --count 1 --timeout 15 >/dev/null || { echo "demo: rimp-sim did not report ready" >&2; cat "$out/sim.log" >&2; exit 1; }

# The scripted tour of single_object.yaml: north along the west wall towards object 1's prior,
# then east until the camera has it in view. (v [m/s], omega [rad/s], sim seconds)
drive() { echo "demo: v=$1 omega=$2 for $3 s"; "$rimp" pub cmd_vel "$1" "$2" --duration "$3" >/dev/null; }
drive 0.0 1.0 1.5708
drive 0.4 0.0 13.75
drive 0.0 -1.0 1.5708
drive 0.4 0.0 2.5

kill -INT "$sim_pid"; wait "$sim_pid" || true
trap - EXIT INT TERM
echo "demo: run summary ($out/summary.json):"
python3 - "$out/summary.json" <<'PY' 2>/dev/null || cat "$out/summary.json"
import json, sys
s = json.load(open(sys.argv[1]))
print(f"  sim time      {s['sim_time']:.2f} s over {s['steps']} steps")
print(f"  path length   {s['path_length']:.2f} m")
print(f"  collisions    {s['collisions']['count']}")
c = s['min_clearance']
print(f"  min clearance {c['value']:.3f} m (to {c['with']} at t = {c['time']:.2f} s)")
print(f"  commands      {s['commands']['received']} received, {s['commands']['clamped']} clamped, {s['commands']['refused']} refused")
print(f"  recognized    {', '.join(s['recognized_polygons']) or 'none'}")
PY
