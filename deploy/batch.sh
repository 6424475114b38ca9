#!/usr/bin/env bash
# N runs of a scenario with randomized truth (object positions drawn from the priors, unknown
# obstacles jittered), each through deploy/run.sh with its own seed; prints a table and writes
# batch.json: success rate, sim time to completion, path length, replans, Fix episodes,
# collisions.
#   deploy/batch.sh SCENARIO.yaml [--runs N] [--seed S] [--out DIR]   (also: rimp batch ...)
#                   [--no-replan] [--no-informative] [--compare]
# --no-replan / --no-informative run the baselines (see rimp-reactive -h); --compare runs the
# full system and both baselines on the same seeds and prints them side by side.
set -uo pipefail
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
usage() { sed -n '6,7p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}/usage: /' >&2; exit 2; }
[[ $# -ge 1 && -f "$1" ]] || { [[ $# -ge 1 ]] && echo "batch: no scenario file '$1'" >&2; usage; }
scenario=$1; shift
runs=10; seed=1; out=""; flags=(); compare=0
while [[ $# -gt 0 ]]; do
  case "$1" in
    --runs) [[ "${2:-}" =~ ^[1-9][0-9]*$ ]] || { echo "batch: --runs needs a positive integer" >&2; exit 2; }; runs=$2; shift 2 ;;
    --seed) [[ "${2:-}" =~ ^[0-9]+$ ]] || { echo "batch: --seed needs a non-negative integer" >&2; exit 2; }; seed=$2; shift 2 ;;
    --out) [[ $# -ge 2 ]] || { echo "batch: --out needs a directory" >&2; exit 2; }; out=$2; shift 2 ;;
    --no-replan|--no-informative) flags+=("$1"); shift ;;
    --compare) compare=1; shift ;;
    *) echo "batch: unknown argument '$1'" >&2; usage ;;
  esac
done
if [[ $compare -eq 1 && ${#flags[@]} -gt 0 ]]; then
  echo "batch: --compare runs every mode itself; do not combine it with ${flags[*]}" >&2; exit 2
fi
out=${out:-$top/runs/$(date +%Y%m%d-%H%M%S)-batch-$(basename "$scenario" .yaml)}
if [[ -d "$out" && -n "$(ls -A "$out" 2>/dev/null)" ]]; then
  echo "batch: output folder '$out' is not empty (an earlier batch is there); give another --out or remove it" >&2
  exit 2
fi
mkdir -p "$out"
if [[ $compare -eq 1 ]]; then modes=(full no-replan no-informative); else
  mode=full; [[ ${#flags[@]} -gt 0 ]] && mode=$(IFS=+; echo "${flags[*]#--}")
  modes=("$mode")
fi
total=$(( runs * ${#modes[@]} )); n=0
for mode in "${modes[@]}"; do
  args=()
  if [[ $mode != full ]]; then IFS=+ read -r -a parts <<<"$mode"; for p in "${parts[@]}"; do args+=("--$p"); done; fi
  mkdir -p "$out/$mode"
  for (( i=0; i<runs; i++ )); do
    s=$(( seed + i ))
    done_bar=$(printf '%*s' $(( (n * 30) / total )) '' | tr ' ' '#')
    printf '\rbatch: [%-30s] %d/%d %s' "$done_bar" "$n" "$total" "$mode" >&2
    "$top/deploy/run.sh" "$scenario" --seed "$s" --randomize-truth "$s" "${args[@]}" --out "$out/$mode/run-$s" \
      >"$out/$mode/run-$s.log" 2>&1
    n=$(( n + 1 ))
  done
done
printf '\rbatch: [%-30s] %d/%d %*s\n' "$(printf '%*s' 30 '' | tr ' ' '#')" "$total" "$total" 16 '' >&2
python3 - "$out" "${modes[@]}" <<'PY'
import glob, json, os, re, sys
out, modes = sys.argv[1], sys.argv[2:]

def row_of(d):
    seed = int(re.findall(r"run-(\d+)", d)[0])
    try:
        s = json.load(open(os.path.join(d, "summary.json"))); o = json.load(open(os.path.join(d, "outcome.json")))
    except (OSError, ValueError):
        return {"seed": seed, "outcome": "no result"}
    path = os.path.join(d, "rimp-reactive.log")
    log = open(path).read() if os.path.exists(path) else ""
    # A condition that fired while replanning is off is logged, then "replanning is off".
    replans = len(re.findall(r"replan \((?:i|ii|iii)\)", log)) - log.count("replanning is off")
    return {"seed": seed, "outcome": o["outcome"], "sim_time": s["sim_time"], "path_length": s["path_length"],
            "collisions": s["collisions"]["count"], "replans": replans, "fix_episodes": log.count("Fix mode:")}

mean = lambda xs: sum(xs) / len(xs) if xs else None  # JSON null when nothing to average
fmt = lambda x, unit: f"{x:.1f}{unit}" if x is not None else "-" 
result = {"modes": {}}
for mode in modes:
    rows = [row_of(d) for d in sorted(glob.glob(f"{out}/{mode}/run-*/"), key=lambda p: int(re.findall(r"run-(\d+)", p)[0]))]
    ok = [r for r in rows if r.get("outcome") == "accomplished"]
    print(f"mode {mode}")
    print(f"{'seed':>5} {'outcome':<13} {'sim time':>9} {'path':>7} {'replans':>7} {'fix':>4} {'collisions':>10}")
    for r in rows:
        if "sim_time" in r:
            print(f"{r['seed']:>5} {r['outcome']:<13} {r['sim_time']:>8.1f}s {r['path_length']:>6.1f}m {r['replans']:>7} {r['fix_episodes']:>4} {r['collisions']:>10}")
        else:
            print(f"{r['seed']:>5} {r['outcome']:<13}")
    result["modes"][mode] = {
        "runs": len(rows), "accomplished": len(ok), "success_rate": len(ok) / max(1, len(rows)),
        "mean_sim_time_accomplished": mean([r["sim_time"] for r in ok]),
        "mean_path_length_accomplished": mean([r["path_length"] for r in ok]),
        "mean_replans": mean([r["replans"] for r in rows if "replans" in r]),
        "fix_episodes": sum(r.get("fix_episodes", 0) for r in rows),
        "collisions": sum(r.get("collisions", 0) for r in rows), "rows": rows}
print(f"{'mode':<16} {'success':>9} {'sim time':>9} {'path':>7} {'replans':>8} {'fix':>4} {'collisions':>10}")
for mode, m in result["modes"].items():
    print(f"{mode:<16} {m['accomplished']:>4}/{m['runs']:<4} {fmt(m['mean_sim_time_accomplished'], 's'):>9} "
          f"{fmt(m['mean_path_length_accomplished'], 'm'):>7} {fmt(m['mean_replans'], ''):>8} {m['fix_episodes']:>4} {m['collisions']:>10}")
print("(sim time and path: means over accomplished runs)")
json.dump(result, open(f"{out}/batch.json", "w"), indent=2)
print(f"batch: {out}/batch.json")
PY
