#!/usr/bin/env bash
# Runs one scenario with the four processes: rimp-sim, rimp-informative, rimp-reactive,
# rimp-symbolic, started in that order (each waits for the previous to report ready), stopped in
# reverse order when the task is accomplished, reported impossible, or the time limit passes.
# Exit code: 0 accomplished, 1 infeasible, 3 time limit, 2 bad usage or input, 4 stopped,
# 5 a process died (named; with --respawn: died more often than allowed), 6 world reset (rimp-sim
# restarted without resuming its checkpoint).
#
# usage: deploy/run.sh SCENARIO.yaml [--seed N] [--realtime] [--time-limit S] [--out DIR]
#                                    [--lan | --discovery-server IP:PORT] [--randomize-truth SEED]
#                                    [--no-replan] [--no-informative]   (baselines, see rimp-reactive -h)
#                                    [--respawn [N]]  restart a process that dies, at most N times (1)
set -uo pipefail
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${RIMP_BUILD_DIR:-$top/build}
rimp="$build/services/cli/rimp"

usage() { sed -n '2,11p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//' >&2; exit 2; }
[[ $# -ge 1 ]] || usage
scenario=$1; shift
[[ -f "$scenario" ]] || { echo "run: no scenario file '$scenario'" >&2; exit 2; }
seed=""; randomize=""; realtime=""; time_limit=600; out=""; profile=loopback; server=""; baseline=(); respawn=0
while [[ $# -gt 0 ]]; do
  case "$1" in
    --seed) [[ $# -ge 2 && "$2" =~ ^[0-9]+$ ]] || { echo "run: --seed needs a non-negative integer" >&2; exit 2; }; seed=$2; shift 2 ;;
    --realtime) realtime=--realtime; shift ;;
    --randomize-truth) [[ $# -ge 2 && "$2" =~ ^[0-9]+$ ]] || { echo "run: --randomize-truth needs a non-negative integer" >&2; exit 2; }; randomize=$2; shift 2 ;;
    --time-limit) [[ $# -ge 2 && "$2" =~ ^[0-9]+([.][0-9]+)?$ ]] || { echo "run: --time-limit needs seconds" >&2; exit 2; }; time_limit=$2; shift 2 ;;
    --out) [[ $# -ge 2 ]] || usage; out=$2; shift 2 ;;
    --no-replan|--no-informative) baseline+=("$1"); shift ;;
    --respawn) if [[ $# -ge 2 && "$2" =~ ^[0-9]+$ ]]; then respawn=$2; shift 2; else respawn=1; shift; fi ;;
    --lan) profile=lan; shift ;;
    --discovery-server) [[ $# -ge 2 ]] || usage; profile=discovery_server; server=$2; shift 2 ;;
    -h|--help) usage ;;
    *) echo "run: unknown argument '$1'" >&2; usage ;;
  esac
done
for exe in "$build/sim/rimp-sim" "$build/services/informative/app/rimp-informative" \
           "$build/services/reactive/app/rimp-reactive" "$build/services/symbolic/app/rimp-symbolic" "$rimp"; do
  [[ -x "$exe" ]] || { echo "run: $exe is missing: build first (deploy/build.sh)" >&2; exit 2; }
done
"$rimp" scenario check "$scenario" >/dev/null || exit 2

export RIMP_DDS_PROFILE=$profile RIMP_DDS_DIR="$top/deploy/dds"
[[ -n "$server" ]] && export RIMP_DISCOVERY_SERVER=$server
if [[ -n "$realtime" ]]; then export RIMP_CLOCK_MODE=realtime; else export RIMP_CLOCK_MODE=lockstep; fi

# A free domain: one where nothing answers discovery.
if [[ -z "${RIMP_DOMAIN_ID:-}" ]]; then
  for try in $(seq 0 20); do
    candidate=$(( 100 + ( $$ + try * 7 ) % 130 ))
    if RIMP_DOMAIN_ID=$candidate "$rimp" topics --timeout 0.6 | grep -q "^no topics"; then
      export RIMP_DOMAIN_ID=$candidate; break
    fi
  done
  [[ -n "${RIMP_DOMAIN_ID:-}" ]] || { echo "run: no free DDS domain found" >&2; exit 1; }
fi

name=$(basename "$scenario" .yaml)
out=${out:-$top/runs/$(date +%Y%m%d-%H%M%S)-$name}
# An old run's folder is never reused: its recording would be overwritten, and its task state
# (symbolic_state.json) would make rimp-symbolic resume that run instead of starting this one.
if [[ -d "$out" && -n "$(ls -A "$out" 2>/dev/null)" ]]; then
  echo "run: output folder '$out' is not empty (an earlier run is there); give another --out or remove it" >&2
  exit 2
fi
mkdir -p "$out"
cp "$scenario" "$out/scenario.yaml"  # rimp render reads the scenario from the run folder
command -v fastdds >/dev/null && fastdds shm clean >/dev/null 2>&1 || true

pids=(); names=(); cmds=()
exit_codes=""; cpu_seconds=""
ticks=$(getconf CLK_TCK)
cpu_of() {  # user + system CPU seconds of a live process, from /proc
  local stat
  stat=$(cat "/proc/$1/stat" 2>/dev/null) || { echo 0; return; }
  stat=${stat##*) }
  awk -v t="$ticks" '{ printf "%.2f", ($12 + $13) / t }' <<<"$stat"
}
stop_all() {
  # Reverse order; each process's exit code and CPU time are kept for outcome.json.
  for (( i=${#pids[@]}-1; i>=0; i-- )); do
    [[ -n "${pids[$i]}" ]] || continue  # died and already accounted for
    cpu_seconds+="${cpu_seconds:+, }\"${names[$i]}\": $(cpu_of "${pids[$i]}")"
    kill -INT "${pids[$i]}" 2>/dev/null || true
    local rc=0
    wait "${pids[$i]}" 2>/dev/null || rc=$?
    exit_codes+="${exit_codes:+, }\"${names[$i]}\": $rc"
  done
  pids=()
  command -v fastdds >/dev/null && fastdds shm clean >/dev/null 2>&1 || true
}
interrupted() {
  echo; echo "run: interrupted"
  [[ -n "${monitor:-}" ]] && kill -INT "$monitor" 2>/dev/null && wait "$monitor" 2>/dev/null
  stop_all
  [[ -n "${watchdog:-}" ]] && kill "$watchdog" 2>/dev/null
  exit 4
}
trap interrupted INT TERM
# Every process stops when this script dies (RIMP_STOP_WITH_PARENT, see README); and with it set
# by our caller too, this script stops when the caller dies.
if [[ "${RIMP_STOP_WITH_PARENT:-}" == 1 ]]; then
  # The parent is gone once this script is reparented (a dead parent can linger as a zombie).
  parent=$PPID
  ppid_now() { local s; s=$(cat "/proc/$1/stat" 2>/dev/null) || return 1; s=${s##*) }; set -- $s; echo "$2"; }
  ( while [[ "$(ppid_now $$)" == "$parent" ]]; do sleep 1; done; kill -TERM $$ 2>/dev/null ) &
  watchdog=$!
fi
export RIMP_STOP_WITH_PARENT=1

mkdir -p "$out/pids"  # one file per process with its pid (deploy/chaos.sh kills by it)
start() {  # start NAME EXE ARGS...: start it, wait until it reports ready
  local name=$1; shift
  "$@" >"$out/$name.log" 2>&1 &
  pids+=($!); names+=("$name"); cmds+=("$(printf '%q ' "$@")")
  echo $! >"$out/pids/$name"
  if ! "$rimp" wait "$name" --timeout 30 2>>"$out/$name.log"; then
    echo "run: $name did not become ready (see $out/$name.log)" >&2; tail -5 "$out/$name.log" >&2; stop_all; exit 1
  fi
}
echo "run: $name on DDS domain $RIMP_DOMAIN_ID ($profile, $RIMP_CLOCK_MODE); output in $out"
start rimp-sim "$build/sim/rimp-sim" "$scenario" --summary "$out/summary.json" --time-limit "$time_limit" ${seed:+--seed "$seed"} ${randomize:+--randomize-truth "$randomize"} $realtime --checkpoint "$out/sim_checkpoint.json"
start rimp-record "$rimp" record --out "$out/recording.mcap"
pids=("${pids[1]}" "${pids[0]}"); names=("${names[1]}" "${names[0]}"); cmds=("${cmds[1]}" "${cmds[0]}")  # the recorder stops last, after rimp-sim
start rimp-informative "$build/services/informative/app/rimp-informative" "$scenario"
start rimp-reactive "$build/services/reactive/app/rimp-reactive" "$scenario" "${baseline[@]}" --state "$out/reactive_state.json"
start rimp-symbolic "$build/services/symbolic/app/rimp-symbolic" "$scenario" --state "$out/symbolic_state.json"

started_ms=$(( $(date +%s%N) / 1000000 ))  # wall time of the run itself, after start-up
# In the background, then `wait`: bash runs a trap (SIGTERM, the watchdog) only once the
# foreground command ends, and `wait` returns at once for a trapped signal.
"$rimp" monitor --time-limit "$time_limit" > >(tee "$out/outcome.txt") &
monitor=$!
# Supervise: a process that dies ends the run (code 5, named) or, with --respawn, is started
# again with its arguments (rimp-sim with --resume of its checkpoint), as ROS 2 launch's
# respawn does, at most N times per process.
dead() {  # dead PID: true once the process has ended (a zombie until waited for counts)
  local s; s=$(cat "/proc/$1/stat" 2>/dev/null) || return 0; s=${s##*) }; [[ ${s:0:1} == Z || ${s:0:1} == X ]]
}
declare -A respawned=()
died=""
code=""
while [[ -z "$code" ]]; do
  if dead "$monitor"; then code=0; wait "$monitor" || code=$?; break; fi
  for i in "${!pids[@]}"; do
    dead "${pids[$i]}" || continue
    rc=0; wait "${pids[$i]}" 2>/dev/null || rc=$?
    n=${names[$i]}; how="exit code $rc"; (( rc > 128 )) && how="signal $(( rc - 128 ))"
    if (( ${respawned[$n]:-0} < respawn )); then
      respawned[$n]=$(( ${respawned[$n]:-0} + 1 ))
      extra=""
      [[ "$n" == rimp-sim ]] && extra="--resume $(printf '%q' "$out/sim_checkpoint.json")"
      echo "run: $n died ($how); respawning it (${respawned[$n]} of $respawn)" | tee -a "$out/respawns.txt" >&2
      eval "exec ${cmds[$i]} $extra" >>"$out/$n.log" 2>&1 &  # exec: the pid is the process's
      pids[$i]=$!; echo $! >"$out/pids/$n"
    else
      if (( respawn > 0 )); then echo "run: $n died ($how) after $respawn respawns; the run failed" >&2
      else echo "run: $n died ($how); the run failed (--respawn N restarts it)" >&2; fi
      exit_codes+="${exit_codes:+, }\"$n\": $rc"
      died=$n; pids[$i]=""; code=5
      kill -INT "$monitor" 2>/dev/null; wait "$monitor" 2>/dev/null
      break
    fi
  done
  [[ -n "$code" ]] || sleep 0.2
done
ended_ms=$(( $(date +%s%N) / 1000000 ))
stop_all
trap - INT TERM
[[ -n "${watchdog:-}" ]] && kill "$watchdog" 2>/dev/null
case $code in
  0) outcome=accomplished ;; 1) outcome=infeasible ;; 3) outcome=time_limit ;; 5) outcome="process_died:$died" ;;
  6) outcome=world_reset ;; *) outcome=stopped ;;
esac
wall=$(( ended_ms - started_ms ))
mode=full; [[ ${#baseline[@]} -gt 0 ]] && mode=$(IFS=' '; echo "${baseline[*]}")
printf '{"scenario": "%s", "mode": "%s", "outcome": "%s", "exit_code": %d, "domain": %d, "wall_seconds": %d.%03d, "processes": {%s}, "cpu_seconds": {%s}}\n' \
  "$name" "$mode" "$outcome" "$code" "$RIMP_DOMAIN_ID" $(( wall / 1000 )) $(( wall % 1000 )) "$exit_codes" "$cpu_seconds" >"$out/outcome.json"
"$rimp" render "$out" >"$out/render.log" 2>&1 || echo "run: rendering failed (see $out/render.log)" >&2
echo "run: $outcome; summary in $out/summary.json"
exit "$code"
