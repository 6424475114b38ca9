#!/usr/bin/env bash
# Chaos test (issue 11): any process can die and come back mid-task. For each clock mode,
# scenario and process, deploy/run.sh --respawn runs the scenario while this script kills that
# process with SIGKILL at a random (seeded) sim time; run.sh starts it again (rimp-sim with
# --resume of its checkpoint).
#
# A run passes when: the task is accomplished; the simulator applied exactly the grasps and
# releases of the undisturbed run of the same scenario (none lost, none doubled, none refused);
# in real time, where timing changes which blockers Fix mode meets, every gripper event succeeded
# and they pair up (grasp i, release i, ...: none doubled, none refused) and the placement check
# holds (none lost: run.sh exits 7 otherwise);
# no collision; and no hang (sim time never stood still for 240 s of wall time; a loaded machine is slow, not hung). In real time, it also
# measures how long the robot moved on after its controller (rimp-reactive) was killed
# (target: at most 1 s of wall time).
#
# usage: deploy/chaos.sh [--short] [--kills K] [--seed N] [--scenarios "single_object rotation"]
#                        [--processes "rimp-sim rimp-informative rimp-reactive rimp-symbolic"]
#                        [--modes "lockstep realtime"] [--jobs J] [--reuse] [--out DIR]
#   --short   one kill per process, single_object, lockstep (what ctest runs)
#   --reuse   take an undisturbed run already in OUT (of an earlier chaos.sh into the same folder)
#   --jobs J  J disturbed runs at a time (default 1; each on a DDS domain of its own); a real-time
#             rotation run takes about 6-7 minutes of wall time, so the full real-time half wants J > 1
# Prints, per mode and process: runs, accomplished, passed, the extra sim time against the
# undisturbed run, and (real time) how long the robot moved on after its controller was killed.
# Exit 0 when every run passed, 1 otherwise, 2 bad usage.
set -uo pipefail
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${RIMP_BUILD_DIR:-$top/build}

usage() { sed -n '2,27p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//' >&2; exit 2; }
kills=5; seed=1; scenarios="single_object rotation"; modes="lockstep realtime"; out=""; jobs=1; reuse=""
processes="rimp-sim rimp-informative rimp-reactive rimp-symbolic"
while [[ $# -gt 0 ]]; do
  case "$1" in
    --short) kills=1; scenarios=single_object; modes=lockstep; shift ;;
    --kills) [[ $# -ge 2 && "$2" =~ ^[1-9][0-9]*$ ]] || { echo "chaos: --kills needs a positive integer" >&2; exit 2; }; kills=$2; shift 2 ;;
    --seed) [[ $# -ge 2 && "$2" =~ ^[0-9]+$ ]] || { echo "chaos: --seed needs a non-negative integer" >&2; exit 2; }; seed=$2; shift 2 ;;
    --scenarios) [[ $# -ge 2 ]] || usage; scenarios=$2; shift 2 ;;
    --processes) [[ $# -ge 2 ]] || usage; processes=$2; shift 2 ;;
    --modes) [[ $# -ge 2 ]] || usage; modes=$2; shift 2 ;;
    --out) [[ $# -ge 2 ]] || usage; out=$2; shift 2 ;;
    --reuse) reuse=1; shift ;;
    --jobs) [[ $# -ge 2 && "$2" =~ ^[1-9][0-9]*$ ]] || { echo "chaos: --jobs needs a positive integer" >&2; exit 2; }; jobs=$2; shift 2 ;;
    -h|--help) usage ;;
    *) echo "chaos: unknown argument '$1'" >&2; usage ;;
  esac
done
for s in $scenarios; do [[ -f "$top/deploy/scenarios/$s.yaml" ]] || { echo "chaos: no scenario deploy/scenarios/$s.yaml" >&2; exit 2; }; done
for p in $processes; do
  case "$p" in rimp-sim|rimp-informative|rimp-reactive|rimp-symbolic) ;; *) echo "chaos: unknown process '$p'" >&2; exit 2 ;; esac
done
for m in $modes; do [[ "$m" == lockstep || "$m" == realtime ]] || { echo "chaos: unknown mode '$m'" >&2; exit 2; }; done
out=${out:-$top/runs/chaos-$(date +%Y%m%d-%H%M%S)}
mkdir -p "$out"
export RIMP_BUILD_DIR=$build

# A JSON field of a small file, without jq or python (not installed by deploy/setup.sh).
json_number() {  # json_number FILE KEY: first "KEY": number
  grep -o "\"$2\": *-\?[0-9.e+-]*" "$1" 2>/dev/null | head -1 | sed 's/.*: *//'
}
# The successful gripper events of a summary.json, one "action object" per line, in order.
gripper_events() {
  tr -d ' \n' <"$1" | grep -o '"action":"[a-z]*","object":[0-9]*,"reason":"[^"]*","step":[0-9]*,"success":[a-z]*' |
    sed 's/"action":"\([a-z]*\)","object":\([0-9]*\),.*"success":\([a-z]*\)/\1 \2 \3/'
}
# The sim step of the latest checkpoint (keys are written sorted: "seed" then "step"), into
# $step; bash only (no process per poll: lockstep runs at many times real time).
checkpoint_step() {
  local line=""
  step=""
  { IFS= read -r line <"$1"; } 2>/dev/null || return 0
  [[ "$line" =~ \"seed\":[0-9]+,\"step\":([0-9]+) ]] && step=${BASH_REMATCH[1]}
}
# Wall time [s since the epoch] of a spdlog line "[YYYY-mm-dd HH:MM:SS.mmm] ...".
log_time() { date -d "$(sed 's/^\[\([^]]*\)\].*/\1/' <<<"$1")" +%s.%N 2>/dev/null; }

# One disturbed run: runs the scenario with --respawn, kills $proc at sim step $ks, judges the
# run; prints its line and writes its report row to $dir.row.
disturbed_run() {
  local mode=$1 scenario=$2 proc=$3 ks=$4 kt=$5 dt=$6 rt=$7
  local dir runpid start killed kill_ns hung step rc why collisions events paired sim_time extra moved line t accomplished passed at bound
  dir="$out/$mode-$scenario-$proc-t$kt"
  # A hang: sim time (the checkpoint's step) stands still for $stall s of wall time, or the run
  # takes more than $bound s. Progress, not total wall time, decides: on a loaded machine a
  # lockstep run is slow, not hung.
  bound=$(( 10 * ${base_wall[$mode-$scenario]} + 600 ))
  local stall=240 last_step="" last_move
  last_move=$(date +%s)
  "$top/deploy/run.sh" "$top/deploy/scenarios/$scenario.yaml" $rt --respawn 1 --out "$dir" >"$dir.log" 2>&1 &
  runpid=$!
  start=$(date +%s); killed=""; kill_ns=""; hung=""
  while kill -0 "$runpid" 2>/dev/null; do
    if [[ -z "$killed" ]]; then
      checkpoint_step "$dir/sim_checkpoint.json"
      # Only once run.sh started its monitor (every process reported ready): in real time the
      # simulator's clock runs during a slow start-up, and a kill then is not a kill mid-task.
      if [[ -n "$step" && "$step" -ge "$ks" && -f "$dir/pids/$proc" && -f "$dir/outcome.txt" ]]; then
        kill_ns=$(date +%s.%N); kill -KILL "$(<"$dir/pids/$proc")" 2>/dev/null && killed=$step
      fi
    fi
    checkpoint_step "$dir/sim_checkpoint.json"
    if [[ -n "$step" && "$step" != "$last_step" ]]; then last_step=$step; last_move=$(date +%s); fi
    if (( $(date +%s) - start > bound || $(date +%s) - last_move > stall )); then
      echo "chaos: $dir: no end within $bound s, or no sim step for $stall s, of wall time: a hang; stopping it" >&2
      hung=1; kill -TERM "$runpid" 2>/dev/null; break
    fi
    sleep 0.02
  done
  rc=0; wait "$runpid" || rc=$?
  why=""
  [[ -n "$killed" ]] || why="never killed (the run ended before sim step $ks)"
  [[ -z "$hung" ]] || why="${why:+$why; }hang"
  [[ $rc -eq 0 ]] || why="${why:+$why; }exit $rc ($(tail -1 "$dir.log"))"
  collisions=$(tr -d ' \n' <"$dir/summary.json" 2>/dev/null | grep -o '"collisions":{"count":[0-9]*' | sed 's/.*://')
  [[ "${collisions:-x}" == 0 ]] || why="${why:+$why; }collisions ${collisions:-unknown}"
  events=$(gripper_events "$dir/summary.json" 2>/dev/null)
  if [[ "$mode" == lockstep ]]; then
    [[ "$events" == "${base_events[$mode-$scenario]}" ]] ||
      why="${why:+$why; }gripper events [$(tr '\n' ',' <<<"$events")] differ from the undisturbed [$(tr '\n' ',' <<<"${base_events[$mode-$scenario]}")]"
  else
    paired=$(awk 'BEGIN { held = 0; bad = "" }
      NF < 3 { next }
      $3 != "true" { bad = bad " refused " $1 " " $2; next }
      $1 == "grasp" { if (held) bad = bad " grasp " $2 " while holding " held; held = $2; next }
      $1 == "release" { if (held != $2) bad = bad " release " $2 " while holding " (held ? held : "nothing"); held = 0 }
      END { print bad }' <<<"$events")
    [[ -z "$paired" ]] || why="${why:+$why; }gripper events do not pair up:$paired"
    [[ -n "$events" || -z "${base_events[$mode-$scenario]}" ]] || why="${why:+$why; }no gripper event applied"
  fi
  sim_time=$(json_number "$dir/summary.json" sim_time)
  extra=$(awk -v a="${sim_time:-0}" -v b="${base_time[$mode-$scenario]}" 'BEGIN { printf "%.1f", a - b }')
  moved=""
  if [[ "$mode" == realtime && "$proc" == rimp-reactive && -n "$kill_ns" ]]; then
    # The first "the robot stops" of rimp-sim after the kill.
    while IFS= read -r line; do
      t=$(log_time "$line") || continue
      if awk -v t="$t" -v k="$kill_ns" 'BEGIN { exit !(t >= k) }'; then
        moved=$(awk -v t="$t" -v k="$kill_ns" 'BEGIN { printf "%.2f", t - k }'); break
      fi
    done < <(grep 'the robot stops' "$dir/rimp-sim.log")
    [[ -n "$moved" ]] || why="${why:+$why; }no stop of the robot logged after the kill"
    [[ -z "$moved" ]] || awk -v m="$moved" 'BEGIN { exit !(m <= 1.0) }' || why="${why:+$why; }the robot moved on for $moved s"
  fi
  accomplished=0; [[ $rc -eq 0 ]] && accomplished=1
  passed=0; [[ -z "$why" ]] && passed=1
  at=$(awk -v k="${killed:-0}" -v dt="$dt" 'BEGIN { printf "%.1f", k * dt }')
  echo "chaos: $mode $scenario $proc killed at t=$at s (drawn $kt s): $([[ $passed -eq 1 ]] && echo pass || echo "FAIL: $why")," \
       "sim time ${sim_time:-?} s (+$extra)${moved:+, robot stopped $moved s after the kill}"
  echo "$mode $proc $accomplished $passed $extra ${moved:--}" >"$dir.row"
}

declare -A base_time base_wall base_events
failures=0
report=""
for mode in $modes; do
  rt=""; [[ "$mode" == realtime ]] && rt=--realtime
  for scenario in $scenarios; do
    dir="$out/$mode-$scenario-undisturbed"
    t0=$(date +%s)
    if [[ -n "$reuse" && -f "$dir/outcome.json" && -f "$dir/summary.json" ]]; then
      echo "chaos: $mode $scenario: reusing the undisturbed run in $dir"
      rc=$(json_number "$dir/outcome.json" exit_code)
      wall=$(json_number "$dir/outcome.json" wall_seconds)
      t0=$(( t0 - ${wall%.*} ))
    else
      echo "chaos: $mode $scenario: undisturbed run"
      "$top/deploy/run.sh" "$top/deploy/scenarios/$scenario.yaml" $rt --out "$dir" >"$dir.log" 2>&1
      rc=$?
    fi
    if [[ $rc -ne 0 ]]; then
      failures=$((failures + 1))
      # In real time the disturbed runs are judged on their own (events pair up, placement), so
      # a finished undisturbed run still gives the times; lockstep compares with its events.
      if [[ "$mode" == lockstep || ! -f "$dir/summary.json" ]]; then
        echo "chaos: the undisturbed $mode run of $scenario did not succeed (exit $rc, see $dir.log); skipping it" >&2
        continue
      fi
      echo "chaos: the undisturbed $mode run of $scenario did not succeed (exit $rc, see $dir.log); its times are the baseline" >&2
    fi
    base_time[$mode-$scenario]=$(json_number "$dir/summary.json" sim_time)
    base_wall[$mode-$scenario]=$(( $(date +%s) - t0 ))
    base_events[$mode-$scenario]=$(gripper_events "$dir/summary.json")
    steps=$(json_number "$dir/summary.json" steps)
    echo "chaos: $mode $scenario: undisturbed: ${base_time[$mode-$scenario]} s sim time, ${base_wall[$mode-$scenario]} s wall," \
         "$(wc -l <<<"${base_events[$mode-$scenario]}") gripper events"
    # Kill times: seeded, over 5%..90% of the undisturbed run (in sim steps), the i-th uniform in
    # the i-th of K equal parts of it, so K kills spread over the task's phases (independent draws
    # put seed 1's real-time rotation kills at 321 and 323 s, both in the last carry). One kill
    # (--short) is uniform over the whole span, as before.
    mapfile -t kill_steps < <(awk -v s="$seed" -v n="$kills" -v steps="$steps" -v salt="${#scenario}${#mode}" \
      'BEGIN { srand(s * 1000 + salt); for (i = 0; i < n; i++) printf "%d\n", steps * (0.05 + 0.85 * (i + rand()) / n) }')
    dt=$(awk -v t="${base_time[$mode-$scenario]}" -v k="$steps" 'BEGIN { printf "%.6f", t / k }')
    runs=()
    for proc in $processes; do
      for ks in "${kill_steps[@]}"; do
        kt=$(awk -v k="$ks" -v dt="$dt" 'BEGIN { printf "%.1f", k * dt }')
        runs+=("$proc $ks $kt")
      done
    done
    # J at a time; each run.sh finds a DDS domain of its own.
    running=0
    for r in "${runs[@]}"; do
      read -r proc ks kt <<<"$r"
      if (( running >= jobs )); then wait -n; running=$((running - 1)); fi
      disturbed_run "$mode" "$scenario" "$proc" "$ks" "$kt" "$dt" "$rt" &
      running=$((running + 1))
      (( jobs > 1 )) && sleep 3  # apart, so two runs do not probe for a free domain at once
    done
    wait
    for r in "${runs[@]}"; do
      read -r proc ks kt <<<"$r"
      row="$out/$mode-$scenario-$proc-t$kt.row"
      if [[ -f "$row" ]]; then report+="$(<"$row")"$'\n'; else report+="$mode $proc 0 0 0 -"$'\n'; fi
      read -r _ _ _ passed _ _ <"$row" 2>/dev/null || passed=0
      [[ "${passed:-0}" -eq 1 ]] || failures=$((failures + 1))
    done
  done
done

echo
printf '%-9s %-17s %5s %13s %7s %22s %18s\n' mode process runs accomplished passed "extra sim time [s]" "robot moved [s]"
printf '%-9s %-17s %5s %13s %7s %22s %18s\n' "" "" "" "" "" "mean / max" "max (target 1)"
for mode in $modes; do
  for proc in $processes; do
    awk -v m="$mode" -v p="$proc" '$1 == m && $2 == p {
        n++; a += $3; ok += $4; e += $5; if (n == 1 || $5 > emax) emax = $5
        if ($6 != "-" && (mv == "" || $6 > mv)) mv = $6 }
      END { if (n) printf "%-9s %-17s %5d %13d %7d %15.1f / %5.1f %18s\n", m, p, n, a, ok, e / n, emax, mv == "" ? "-" : mv }' <<<"$report"
  done
done
echo "chaos: runs in $out; $failures failed"
[[ $failures -eq 0 ]]
