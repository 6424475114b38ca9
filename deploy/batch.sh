#!/usr/bin/env bash
# N runs of a scenario with randomized truth (object positions drawn from the priors, unknown
# obstacles jittered), each through deploy/run.sh with its own seed; prints a table and writes
# batch.json: success rate, sim time to completion, path length, replans, Fix episodes,
# collisions.
#   deploy/batch.sh SCENARIO.yaml [--runs N] [--seed S] [--out DIR]   (also: rimp batch ...)
set -uo pipefail
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
[[ $# -ge 1 && -f "$1" ]] || { echo "usage: deploy/batch.sh SCENARIO.yaml [--runs N] [--seed S] [--out DIR]" >&2; exit 2; }
scenario=$1; shift
runs=10; seed=1; out=""
while [[ $# -gt 0 ]]; do
  case "$1" in
    --runs) [[ "${2:-}" =~ ^[1-9][0-9]*$ ]] || { echo "batch: --runs needs a positive integer" >&2; exit 2; }; runs=$2; shift 2 ;;
    --seed) [[ "${2:-}" =~ ^[0-9]+$ ]] || { echo "batch: --seed needs a non-negative integer" >&2; exit 2; }; seed=$2; shift 2 ;;
    --out) out=${2:?}; shift 2 ;;
    *) echo "batch: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
out=${out:-$top/runs/$(date +%Y%m%d-%H%M%S)-batch-$(basename "$scenario" .yaml)}
mkdir -p "$out"
for (( i=0; i<runs; i++ )); do
  s=$(( seed + i ))
  done_bar=$(printf '%*s' $(( (i * 30) / runs )) '' | tr ' ' '#')
  printf '\rbatch: [%-30s] %d/%d' "$done_bar" "$i" "$runs" >&2
  "$top/deploy/run.sh" "$scenario" --seed "$s" --randomize-truth "$s" --out "$out/run-$s" >"$out/run-$s.log" 2>&1
done
printf '\rbatch: [%-30s] %d/%d\n' "$(printf '%*s' 30 '' | tr ' ' '#')" "$runs" "$runs" >&2
python3 - "$out" <<'PY'
import glob, json, os, re, sys
out = sys.argv[1]
rows = []
for d in sorted(glob.glob(f"{out}/run-*/"), key=lambda p: int(re.findall(r"run-(\d+)", p)[0])):
    try:
        s = json.load(open(os.path.join(d, "summary.json"))); o = json.load(open(os.path.join(d, "outcome.json")))
    except (OSError, ValueError):
        rows.append({"run": d, "outcome": "no result"}); continue
    log = open(os.path.join(d, "rimp-reactive.log")).read() if os.path.exists(os.path.join(d, "rimp-reactive.log")) else ""
    rows.append({"seed": int(re.findall(r"run-(\d+)", d)[0]), "outcome": o["outcome"], "sim_time": s["sim_time"],
                 "path_length": s["path_length"], "collisions": s["collisions"]["count"],
                 "replans": len(re.findall(r"replan \((?:i|ii|iii)\)", log)), "fix_episodes": log.count("Fix mode:")})
ok = [r for r in rows if r.get("outcome") == "accomplished"]
print(f"{'seed':>5} {'outcome':<13} {'sim time':>9} {'path':>7} {'replans':>7} {'fix':>4} {'collisions':>10}")
for r in rows:
    if "seed" in r:
        print(f"{r['seed']:>5} {r['outcome']:<13} {r['sim_time']:>8.1f}s {r['path_length']:>6.1f}m {r['replans']:>7} {r['fix_episodes']:>4} {r['collisions']:>10}")
mean = lambda xs: sum(xs) / len(xs) if xs else float("nan")
summary = {"runs": len(rows), "accomplished": len(ok), "success_rate": len(ok) / max(1, len(rows)),
           "mean_sim_time_accomplished": mean([r["sim_time"] for r in ok]),
           "mean_path_length_accomplished": mean([r["path_length"] for r in ok]),
           "collisions": sum(r.get("collisions", 0) for r in rows), "rows": rows}
print(f"success {len(ok)}/{len(rows)}; mean sim time {summary['mean_sim_time_accomplished']:.1f} s; "
      f"collisions {summary['collisions']}")
json.dump(summary, open(f"{out}/batch.json", "w"), indent=2)
print(f"batch: {out}/batch.json")
PY
