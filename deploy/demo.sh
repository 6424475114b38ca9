#!/usr/bin/env bash
# The README's demo command: installs what is missing, builds, and runs a paper scenario with
# the whole system — rimp-sim, rimp-informative, rimp-reactive and rimp-symbolic as separate
# processes over Fast DDS (loopback only) — then prints the run's summary and where its
# pictures are.
#   deploy/demo.sh [SCENARIO.yaml] [run.sh options]
set -euo pipefail
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
scenario=${1:-$top/deploy/scenarios/rotation.yaml}
[[ $# -gt 0 ]] && shift

"$top/deploy/setup.sh"
echo "demo: building (first time: several minutes on two cores)"
"$top/deploy/build.sh" >/dev/null

out="$top/runs/$(date +%Y%m%d-%H%M%S)-demo-$(basename "$scenario" .yaml)"
code=0
"$top/deploy/run.sh" "$scenario" --out "$out" "$@" || code=$?

echo
echo "demo: run summary ($out/summary.json):"
python3 - "$out/summary.json" "$out/outcome.json" <<'PY' || cat "$out/summary.json"
import json, sys
s = json.load(open(sys.argv[1]))
o = json.load(open(sys.argv[2]))
print(f"  outcome       {o['outcome']}")
print(f"  sim time      {s['sim_time']:.2f} s over {s['steps']} steps")
print(f"  path length   {s['path_length']:.2f} m")
print(f"  collisions    {s['collisions']['count']}")
c = s['min_clearance']
print(f"  min clearance {c['value']:.3f} m (to {c['with']} at t = {c['time']:.2f} s)")
g = s['gripper']
print(f"  gripper       {g['grasps']} grasps, {g['releases']} releases")
PY
if [[ -f "$out/map.png" ]]; then
  echo "demo: picture of the run: $out/map.png (also map.svg, det_sigma.png, mu_deviation.png)"
fi
exit $code
