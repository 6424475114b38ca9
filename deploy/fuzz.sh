#!/usr/bin/env bash
# Builds the libFuzzer targets with clang (RIMP_FUZZ=ON) and runs each for a bounded time:
# fuzz_ltl (the LTL parser and translator), fuzz_scenario (the scenario loader) and one
# fuzz_msg_<Type> per message of the contract (CDR bytes -> the generated deserialize ->
# rimp::dds::validate -> JSON), seeded with real serialized messages written by fuzz_seeds.
# Two targets run at a time (the machine has two cores), so the wall time is about
# SECONDS_PER_TARGET x 10 for the 19 targets. A crash, a sanitizer report or a hang fails the
# run; every target prints the number of inputs it ran. CI runs it after the tests.
#   deploy/fuzz.sh [SECONDS_PER_TARGET]   (default 60)
set -euo pipefail
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
seconds=${1:-60}
[[ "$seconds" =~ ^[0-9]+$ ]] || { echo "fuzz: seconds must be a whole number" >&2; exit 2; }
"$top/deploy/setup.sh"
RIMP_EXTRA_PACKAGES="clang libclang-rt-14-dev" "$top/deploy/setup.sh"
build=${RIMP_FUZZ_BUILD_DIR:-$top/build-fuzz}
parallel=${RIMP_FUZZ_PARALLEL:-2}
messages="RobotState VelocityCommand GripperCommand GripperResult LaserScan ObjectMeasurements
          ObstacleDetections SimClock SensorBundle SymbolicAction ActionResult TaskStatus PlanRequest
          WaypointBundle ObjectBelief MapUpdate NodeStatus"
targets="fuzz_ltl fuzz_scenario"
for m in $messages; do targets="$targets fuzz_msg_$m"; done
CC=clang CXX=clang++ cmake -S "$top" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DRIMP_FUZZ=ON >/dev/null
# shellcheck disable=SC2086
cmake --build "$build" -j "${RIMP_JOBS:-2}" --target $targets fuzz_seeds
mkdir -p "$build/corpus"
"$(find "$build/tests" -type f -name fuzz_seeds -perm -u+x | head -n 1)" "$build/corpus"

# One target: its log, and a .ok or .failed marker for the summary below.
run_one() {
  local target=$1 exe corpus
  exe=$(find "$build/tests" -type f -name "$target" -perm -u+x | head -n 1)
  corpus="$build/corpus/$target"
  mkdir -p "$corpus"
  rm -f "$build/$target.ok" "$build/$target.failed"
  if "$exe" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
       -artifact_prefix="$build/corpus/$target-" "$corpus" >"$build/$target.log" 2>&1; then
    touch "$build/$target.ok"
  else
    touch "$build/$target.failed"
  fi
}

echo "fuzz: $(wc -w <<<"$targets") targets, $seconds s each, $parallel at a time"
running=0
for target in $targets; do
  if (( running >= parallel )); then
    wait -n || true
    running=$((running - 1))
  fi
  run_one "$target" &
  running=$((running + 1))
done
wait || true

status=0
for target in $targets; do
  units=$(grep -Eo "stat::number_of_executed_units: *[0-9]+" "$build/$target.log" | grep -Eo "[0-9]+$" | tail -n 1)
  if [[ -f "$build/$target.ok" ]]; then
    printf 'fuzz: %-30s ok, %s inputs in %s s\n' "$target" "${units:-?}" "$seconds"
  else
    printf 'fuzz: %-30s FAILED after %s inputs (log: %s)\n' "$target" "${units:-?}" "$build/$target.log" >&2
    tail -n 30 "$build/$target.log" >&2
    status=1
  fi
done
exit $status
