#!/usr/bin/env bash
# Builds the libFuzzer targets with clang (RIMP_FUZZ=ON) and runs each for a bounded time:
# fuzz_ltl (the LTL parser and translator) and fuzz_scenario (the scenario loader). A crash,
# a sanitizer report or a hang fails the run. CI runs it after the tests.
#   deploy/fuzz.sh [SECONDS_PER_TARGET]   (default 60)
set -euo pipefail
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
seconds=${1:-60}
[[ "$seconds" =~ ^[0-9]+$ ]] || { echo "fuzz: seconds must be a whole number" >&2; exit 2; }
"$top/deploy/setup.sh"
RIMP_EXTRA_PACKAGES="clang libclang-rt-14-dev" "$top/deploy/setup.sh"
build=${RIMP_FUZZ_BUILD_DIR:-$top/build-fuzz}
CC=clang CXX=clang++ cmake -S "$top" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DRIMP_FUZZ=ON >/dev/null
cmake --build "$build" -j "${RIMP_JOBS:-2}" --target fuzz_ltl fuzz_scenario
status=0
for target in fuzz_ltl fuzz_scenario; do
  exe=$(find "$build/tests" -type f -name "$target" -perm -u+x | head -n 1)
  corpus="$build/corpus/$target"
  mkdir -p "$corpus"
  echo "fuzz: $target for $seconds s"
  if ! "$exe" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
       -artifact_prefix="$build/corpus/$target-" "$corpus" >"$build/$target.log" 2>&1; then
    echo "fuzz: $target FAILED (log: $build/$target.log)" >&2
    tail -n 30 "$build/$target.log" >&2
    status=1
  else
    grep -E "stat::number_of_executed_units|Done [0-9]+ runs" "$build/$target.log" | tail -n 1 || true
  fi
done
exit $status
