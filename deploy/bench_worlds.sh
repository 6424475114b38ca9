#!/usr/bin/env bash
# The bar (issue 10): generated worlds over every family, at least a third of them hard, through
# the whole system, under four conditions on the same worlds: the full system, the --no-replan
# and --no-informative baselines, and rimp-reactive's --guide none (the paper's law alone).
#   deploy/bench_worlds.sh [--runs N] [--seed S] [--jobs J] [--out DIR] [--resume] [--wall-limit S]
#                          [--no-compare] [--no-guide-none]
# Defaults: 200 worlds (the families in turn; every other round of 8 is hard: 96 of 200), seed 1,
# 2 jobs (at most 2: the machine has 2 cores). Runs go world by world, every condition of a world
# before the next world, so a part of the bar compares the conditions on the same worlds:
# --wall-limit S starts no run after S wall seconds, and --resume --out DIR goes on from where an
# earlier call stopped (finished runs are kept). Prints, per family and condition: accomplished,
# collisions, placement mismatches, mean sim time, replans by condition, Fix episodes, failures by
# reason; then the targets: 0 collisions, 0 placement mismatches, >= 97 % accomplished, every
# failure with a reason, and the full system at least as good as each baseline on every family.
# Figures, not assertions: tests/bar runs a 30-world subset and asserts only safety.
set -uo pipefail
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${RIMP_BUILD_DIR:-$top/build}
runs=200; seed=1; jobs=2; out=""; compare=1; guide_none=1; resume=(); wall=()
usage() { sed -n '6,7p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}/usage: /' >&2; exit 2; }
while [[ $# -gt 0 ]]; do
  case "$1" in
    --runs) [[ "${2:-}" =~ ^[1-9][0-9]*$ ]] || { echo "bench_worlds: --runs needs a positive integer" >&2; exit 2; }; runs=$2; shift 2 ;;
    --seed) [[ "${2:-}" =~ ^[0-9]+$ ]] || { echo "bench_worlds: --seed needs a non-negative integer" >&2; exit 2; }; seed=$2; shift 2 ;;
    --jobs) [[ "${2:-}" =~ ^[12]$ ]] || { echo "bench_worlds: --jobs needs 1 or 2 (a 2-core machine; more runs at once miss lockstep deadlines)" >&2; exit 2; }; jobs=$2; shift 2 ;;
    --out) [[ $# -ge 2 ]] || { echo "bench_worlds: --out needs a directory" >&2; exit 2; }; out=$2; shift 2 ;;
    --resume) resume=(--resume); shift ;;
    --wall-limit) [[ "${2:-}" =~ ^[1-9][0-9]*$ ]] || { echo "bench_worlds: --wall-limit needs positive whole seconds" >&2; exit 2; }; wall=(--wall-limit "$2"); shift 2 ;;
    --no-compare) compare=0; shift ;;
    --no-guide-none) guide_none=0; shift ;;
    -h|--help) usage ;;
    *) echo "bench_worlds: unknown argument '$1'" >&2; usage ;;
  esac
done
[[ ${#resume[@]} -gt 0 && -z "$out" ]] && { echo "bench_worlds: --resume needs the --out of the batch to go on with" >&2; exit 2; }
out=${out:-$top/runs/$(date +%Y%m%d-%H%M%S)-bench-worlds}
modes=full
[[ $compare -eq 1 ]] && modes+=",no-replan,no-informative"
if [[ $guide_none -eq 1 ]]; then
  if "$build/services/reactive/app/rimp-reactive" -h 2>&1 | grep -q -- "--guide"; then
    modes+=",guide-none"
  else
    echo "bench_worlds: rimp-reactive has no --guide option in this build: --guide none is not measured"
  fi
fi
"$top/deploy/batch.sh" --generated all --runs "$runs" --seed "$seed" --jobs "$jobs" --modes "$modes" \
  "${resume[@]}" "${wall[@]}" --out "$out" || exit $?
python3 "$top/deploy/bench_worlds_table.py" "$out/batch.json"
