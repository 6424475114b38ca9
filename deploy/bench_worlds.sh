#!/usr/bin/env bash
# The bar (issue 10): generated worlds over every family, at least a third of them hard, through
# the whole system. Prints the batch table, then the figures against the targets: 0 collisions,
# 0 final-placement mismatches, at least 97 % accomplished, every failure with a reason and its
# evidence; and the same worlds with rimp-reactive's --guide none beside it (when it has that flag).
#   deploy/bench_worlds.sh [--runs N] [--seed S] [--jobs J] [--out DIR] [--compare] [--no-guide-none]
# Defaults: 200 worlds (the families in turn; every other round of 8 is hard: 96 of 200), seed 1,
# 2 jobs. --compare adds the --no-replan and --no-informative baselines on the same worlds.
# Figures, not assertions: tests/bar runs a 30-world subset and asserts only safety.
set -uo pipefail
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${RIMP_BUILD_DIR:-$top/build}
runs=200; seed=1; jobs=2; out=""; compare=(); guide_none=1
while [[ $# -gt 0 ]]; do
  case "$1" in
    --runs) [[ "${2:-}" =~ ^[1-9][0-9]*$ ]] || { echo "bench_worlds: --runs needs a positive integer" >&2; exit 2; }; runs=$2; shift 2 ;;
    --seed) [[ "${2:-}" =~ ^[0-9]+$ ]] || { echo "bench_worlds: --seed needs a non-negative integer" >&2; exit 2; }; seed=$2; shift 2 ;;
    --jobs) [[ "${2:-}" =~ ^[1-9][0-9]*$ ]] || { echo "bench_worlds: --jobs needs a positive integer" >&2; exit 2; }; jobs=$2; shift 2 ;;
    --out) [[ $# -ge 2 ]] || { echo "bench_worlds: --out needs a directory" >&2; exit 2; }; out=$2; shift 2 ;;
    --compare) compare=(--compare); shift ;;
    --no-guide-none) guide_none=0; shift ;;
    *) sed -n '6,6p' "${BASH_SOURCE[0]}" | sed 's/^# /usage: /' >&2; exit 2 ;;
  esac
done
out=${out:-$top/runs/$(date +%Y%m%d-%H%M%S)-bench-worlds}
"$top/deploy/batch.sh" --generated all --runs "$runs" --seed "$seed" --jobs "$jobs" "${compare[@]}" --out "$out/full" || exit $?
sets=("$out/full")
if [[ $guide_none -eq 1 ]]; then
  if "$build/services/reactive/app/rimp-reactive" -h 2>&1 | grep -q -- "--guide"; then
    "$top/deploy/batch.sh" --generated all --runs "$runs" --seed "$seed" --jobs "$jobs" --guide none --out "$out/guide-none" || exit $?
    sets+=("$out/guide-none")
  else
    echo "bench_worlds: rimp-reactive has no --guide option in this build: --guide none is not measured"
  fi
fi
python3 - "${sets[@]}" <<'PY'
import json, sys
print("\n== the bar: targets 0 collisions, 0 placement mismatches, >= 97 % accomplished, every failure with a reason")
for path in sys.argv[1:]:
    b = json.load(open(path + "/batch.json"))
    for mode, m in b["modes"].items():
        rate = 100.0 * m["success_rate"]
        print(f"{path.rsplit('/', 1)[-1]:<11} {mode:<26} accomplished {m['accomplished']}/{m['runs']} ({rate:.1f} %, target >= 97 %: "
              f"{'met' if rate >= 97 else 'NOT met'}); collisions {m['collisions']} in {m['runs_with_collisions']} runs "
              f"(target 0: {'met' if m['collisions'] == 0 else 'NOT met'}); placement mismatches {m['placement_mismatches']} "
              f"(target 0: {'met' if m['placement_mismatches'] == 0 else 'NOT met'}); wall {b['wall_seconds']:.0f} s, --jobs {b['jobs']}")
        hard = [r for r in m["rows"] if r["world"].endswith("-hard")]
        print(f"{'':<11} hard worlds {len(hard)}/{m['runs']}, accomplished {sum(r['outcome'] == 'accomplished' for r in hard)}")
        unexplained = [r for r in m["rows"] if r["outcome"] != "accomplished" and not r.get("failure")]
        for r in m["rows"]:
            if r["outcome"] != "accomplished":
                print(f"{'':<11} FAILED seed {r['seed']} {r['world']}: {r.get('failure', '?')}: {r.get('evidence', '')}")
        if unexplained:
            print(f"{'':<11} {len(unexplained)} failures without a reason")
PY
