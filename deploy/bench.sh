#!/usr/bin/env bash
# Builds the benchmarks (RIMP_BUILD_BENCHMARKS=ON, Release) and runs them, printing their
# figures against the targets each one states. Timing targets live here, never in tests.
#   deploy/bench.sh [NAME...]   e.g. deploy/bench.sh bench_ltl2ba bench_reactive
set -euo pipefail
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
"$top/deploy/setup.sh"
build=${RIMP_BENCH_BUILD_DIR:-$top/build-bench}
cmake -S "$top" -B "$build" -DCMAKE_BUILD_TYPE=Release -DRIMP_BUILD_BENCHMARKS=ON >/dev/null
targets=("$@")
if [[ ${#targets[@]} -eq 0 ]]; then
  mapfile -t targets < <(cmake --build "$build" --target help | sed -n 's/^\.\.\. \(bench_[A-Za-z0-9_]*\)\( .*\)\{0,1\}$/\1/p' | sort -u)
fi
[[ ${#targets[@]} -gt 0 ]] || { echo "bench: no benchmark targets in this build" >&2; exit 1; }
cmake --build "$build" -j "${RIMP_JOBS:-2}" --target "${targets[@]}"
mkdir -p "$top/runs"
report="$top/runs/bench-$(date +%Y%m%d-%H%M%S).txt"
for t in "${targets[@]}"; do
  exe=$(find "$build" -type f -name "$t" -perm -u+x | head -n 1)
  echo "=== $t" | tee -a "$report"
  (cd "$top" && "$exe") 2>&1 | tee -a "$report"
done
echo "bench: figures saved in $report"
