#!/usr/bin/env bash
# Runs one scenario with the four processes: rimp-sim, rimp-informative, rimp-reactive,
# rimp-symbolic, started in that order (each waits for the previous to report ready), stopped in
# reverse order when the task is accomplished, reported impossible, or the time limit passes.
#
# usage: deploy/run.sh SCENARIO.yaml [--seed N] [--realtime] [--time-limit S] [--out DIR]
#                                    [--lan | --discovery-server IP:PORT] [--secure] [--randomize-truth SEED]
#                                    [--no-replan] [--no-informative] [--guide MODE]   (see rimp-reactive -h)
#   --time-limit S   sim seconds (default: the scenario's sim.time_limit)
#   --secure         DDS Security (authentication, encryption, per-process permissions) with the PKI
#                    in RIMP_SECURITY_DIR, or one made by deploy/security/make_pki.sh in OUT/security
#   RIMP_DOMAIN_ID   a DDS domain 0..232 (default: a free one); RIMP_BUILD_DIR the build (default build/)
#   RIMP_LOCK_DIR    where runs hold a lock on their domain (default: $TMPDIR or /tmp, /rimp-domains)
#
# Exit code (outcome.json says the same):
#   0 accomplished   1 infeasible   2 bad usage or input (one line says what)   3 time limit
#   4 stopped (SIGINT/SIGTERM)      5 a process failed: it did not become ready, died during the
#   run, or exited non-zero when stopped (a run with a failed process is never "accomplished")
#   6 no free DDS domain found, or RIMP_DOMAIN_ID names a domain another rimp run holds
#   7 violation: the task was reported done with a collision or an object not where the task last
#     released it (deploy/judge.py): never "accomplished"
#   8 world reset: rimp-sim restarted without resuming its checkpoint (rimp monitor's 8)
#   --respawn [N]    restart a process that dies, at most N times (default 1), with its arguments
#                    (rimp-sim with --resume of its checkpoint); past N, exit 5
set -uo pipefail
begun_ms=$(( $(date +%s%N) / 1000000 ))  # start-up counts from here (outcome.json "phases")
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${RIMP_BUILD_DIR:-$top/build}
rimp="$build/services/cli/rimp"
readonly EXIT_ACCOMPLISHED=0 EXIT_INFEASIBLE=1 EXIT_USAGE=2 EXIT_TIME_LIMIT=3 EXIT_STOPPED=4 EXIT_PROCESS_FAILED=5 EXIT_NO_DOMAIN=6 EXIT_VIOLATION=7 EXIT_WORLD_RESET=8

help() { sed -n '2,24p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; }
usage() { help >&2; exit $EXIT_USAGE; }
refuse() { echo "run: $*" >&2; exit $EXIT_USAGE; }  # bad input: one line, exit 2
[[ $# -ge 1 ]] || usage
[[ "$1" == -h || "$1" == --help ]] && { help; exit 0; }
scenario=$1; shift
[[ -f "$scenario" ]] || refuse "no scenario file '$scenario'"
secure=""; seed=""; randomize=""; realtime=""; time_limit=""; out=""; profile=loopback; server=""; baseline=(); respawn=0
valid_server() {  # IPv4:PORT with octets 0..255 and a port 1..65535
  [[ "$1" =~ ^([0-9]{1,3})[.]([0-9]{1,3})[.]([0-9]{1,3})[.]([0-9]{1,3}):([0-9]{1,5})$ ]] || return 1
  local i; for i in 1 2 3 4; do (( 10#${BASH_REMATCH[$i]} <= 255 )) || return 1; done
  (( 10#${BASH_REMATCH[5]} >= 1 && 10#${BASH_REMATCH[5]} <= 65535 ))
}
# An unsigned 64-bit integer in decimal (rimp-sim's seeds).
is_u64() { [[ "$1" =~ ^[0-9]+$ ]] && { (( ${#1} < 20 )) || [[ ${#1} -eq 20 && "$1" < "18446744073709551616" ]]; }; }
while [[ $# -gt 0 ]]; do
  case "$1" in
    --seed) [[ $# -ge 2 ]] && is_u64 "$2" || refuse "--seed needs an integer 0..18446744073709551615, got '${2:-}'"; seed=$2; shift 2 ;;
    --realtime) realtime=--realtime; shift ;;
    --randomize-truth) [[ $# -ge 2 ]] && is_u64 "$2" || refuse "--randomize-truth needs an integer 0..18446744073709551615, got '${2:-}'"; randomize=$2; shift 2 ;;
    --time-limit)
      [[ $# -ge 2 && "$2" =~ ^[0-9]+([.][0-9]+)?$ && ! "$2" =~ ^0*([.]0*)?$ ]] || refuse "--time-limit needs a positive number of sim seconds, got '${2:-}'"
      time_limit=$2; shift 2 ;;
    --out) [[ $# -ge 2 ]] || refuse "--out needs a folder"; out=$2; shift 2 ;;
    --no-replan|--no-informative) baseline+=("$1"); shift ;;
    --respawn) if [[ $# -ge 2 && "$2" =~ ^[0-9]+$ ]]; then respawn=$2; shift 2; else respawn=1; shift; fi ;;
    --guide) [[ $# -ge 2 && "$2" =~ ^[a-z_]+$ ]] || refuse "--guide needs a mode (e.g. none)"; baseline+=(--guide "$2"); shift 2 ;;
    --lan) profile=lan; shift ;;
    --secure) secure=1; shift ;;
    --discovery-server)
      [[ $# -ge 2 ]] || refuse "--discovery-server needs IP:PORT"
      valid_server "$2" || refuse "--discovery-server expects IPv4:PORT (e.g. 127.0.0.1:11811), got '$2'"
      profile=discovery_server; server=$2; shift 2 ;;
    -h|--help) help; exit 0 ;;
    *) refuse "unknown argument '$1' (see deploy/run.sh --help)" ;;
  esac
done
if [[ -n "${RIMP_DOMAIN_ID:-}" ]]; then
  [[ "$RIMP_DOMAIN_ID" =~ ^[0-9]{1,3}$ ]] && (( 10#$RIMP_DOMAIN_ID <= 232 )) ||
    refuse "RIMP_DOMAIN_ID='$RIMP_DOMAIN_ID' is not a DDS domain id (an integer 0..232)"
fi
for exe in "$build/sim/rimp-sim" "$build/services/informative/app/rimp-informative" \
           "$build/services/reactive/app/rimp-reactive" "$build/services/symbolic/app/rimp-symbolic" "$rimp"; do
  [[ -x "$exe" ]] || refuse "$exe is missing: build first (deploy/build.sh)"
done
"$rimp" scenario check "$scenario" >/dev/null || exit $EXIT_USAGE

probe_profile=$profile  # the free-domain probe below runs without credentials
if [[ -n "$secure" ]]; then
  # secure is loopback with DDS Security; the other transports get it through RIMP_DDS_SECURITY.
  if [[ "$profile" == loopback ]]; then profile=secure; else export RIMP_DDS_SECURITY=1; fi
fi
export RIMP_DDS_PROFILE=$profile RIMP_DDS_DIR="$top/deploy/dds"
[[ -n "$server" ]] && export RIMP_DISCOVERY_SERVER=$server
if [[ -n "$realtime" ]]; then export RIMP_CLOCK_MODE=realtime; else export RIMP_CLOCK_MODE=lockstep; fi

# The run's domain. Two runs on one domain see each other's processes (a simulator taking the
# other's world for a reset), and a discovery probe alone cannot exclude that: two runs can probe
# the same domain at once, and on a loaded machine a starting run may not answer within the
# probe's time. So every run holds an exclusive lock on its domain's file for its whole life
# (fd 9, released by the kernel when run.sh and its processes are gone), and the probe then
# only guards against DDS users that are not rimp runs.
lock_dir=${RIMP_LOCK_DIR:-${TMPDIR:-/tmp}/rimp-domains}
mkdir -p "$lock_dir" 2>/dev/null && chmod 1777 "$lock_dir" 2>/dev/null
[[ -d "$lock_dir" && -w "$lock_dir" ]] || refuse "RIMP_LOCK_DIR '$lock_dir' is not a writable directory"
hold_domain() {  # hold_domain ID: takes the lock of domain ID on fd 9; false when another run has it
  exec 9>"$lock_dir/domain-$1.lock" && flock -n 9 && return 0
  exec 9>&-; return 1
}
if [[ -n "${RIMP_DOMAIN_ID:-}" ]]; then
  RIMP_DOMAIN_ID=$(( 10#$RIMP_DOMAIN_ID ))
  hold_domain "$RIMP_DOMAIN_ID" || {
    echo "run: DDS domain $RIMP_DOMAIN_ID is in use by another rimp run (lock $lock_dir/domain-$RIMP_DOMAIN_ID.lock); unset RIMP_DOMAIN_ID to get a free one" >&2
    exit $EXIT_NO_DOMAIN; }
else
  # A free domain: one no other run holds and where nothing answers discovery. A refusal of the
  # settings themselves (exit 2 from rimp topics: profile, server) is reported once, not retried.
  # Domains 100-149: the tests pin theirs outside this range (0-99, 150-232), so a test's
  # own participants never share a domain with a run that a test (or anyone) started.
  for try in $(seq 0 49); do
    candidate=$(( 100 + ( $$ + try * 7 ) % 50 ))
    hold_domain "$candidate" || continue
    answer=$(RIMP_DOMAIN_ID=$candidate RIMP_DDS_PROFILE=$probe_profile RIMP_DDS_SECURITY=0 "$rimp" topics --timeout 0.6 2>&1); rc=$?
    [[ $rc -eq 2 ]] && refuse "${answer#rimp topics: }"
    if [[ $rc -eq 0 && "$answer" == "no topics"* ]]; then
      export RIMP_DOMAIN_ID=$candidate; break
    fi
    exec 9>&-
  done
  [[ -n "${RIMP_DOMAIN_ID:-}" ]] || { echo "run: no free DDS domain found (domains 100-149 tried)" >&2; exit $EXIT_NO_DOMAIN; }
fi

name=$(basename "$scenario" .yaml)
out=${out:-$top/runs/$(date +%Y%m%d-%H%M%S)-$name}
# An old run's folder is never reused: its recording would be overwritten, and its task state
# (symbolic_state.json) would make rimp-symbolic resume that run instead of starting this one.
if [[ -d "$out" && -n "$(ls -A "$out" 2>/dev/null)" ]]; then
  refuse "output folder '$out' is not empty (an earlier run is there); give another --out or remove it"
fi
mkdir -p "$out"
if [[ -n "$secure" && -z "${RIMP_SECURITY_DIR:-}" ]]; then
  "$top/deploy/security/make_pki.sh" "$out/security" >/dev/null || refuse "cannot make a PKI in $out/security (deploy/security/make_pki.sh failed)"
  export RIMP_SECURITY_DIR="$out/security"
fi
cp "$scenario" "$out/scenario.yaml"  # rimp render reads the scenario from the run folder
command -v fastdds >/dev/null && fastdds shm clean >/dev/null 2>&1 || true

pids=(); names=(); cmds=()
exit_codes=""; cpu_seconds=""; failed=""
ticks=$(getconf CLK_TCK)
cpu_of() {  # user + system CPU seconds of a live process, from /proc
  local stat
  stat=$(cat "/proc/$1/stat" 2>/dev/null) || { echo 0; return; }
  stat=${stat##*) }
  awk -v t="$ticks" '{ printf "%.2f", ($12 + $13) / t }' <<<"$stat"
}
# until_exit SECONDS PID...: returns once any of the PIDs (children of this script) has exited,
# or after SECONDS: woken by the exit itself (wait -n), not by a polling sleep, so a stop or the
# run's end costs no polling interval. A trapped INT/TERM ends the wait at once, as a sleep's end
# did. The exit status stays for a later `wait PID`.
until_exit() {
  local seconds=$1 timer; shift
  sleep "$seconds" & timer=$!
  wait -n "$@" "$timer" 2>/dev/null
  kill "$timer" 2>/dev/null; wait "$timer" 2>/dev/null
  return 0
}
stop_all() {
  # Reverse order; each process's exit code and CPU time are kept for outcome.json.
  for (( i=${#pids[@]}-1; i>=0; i-- )); do
    [[ -n "${pids[$i]}" ]] || continue  # died and already accounted for
    cpu_seconds+="${cpu_seconds:+, }\"${names[$i]}\": $(cpu_of "${pids[$i]}")"
    kill -INT "${pids[$i]}" 2>/dev/null || true
    # Bounded: a process that ignores SIGINT for 10 s is killed, and counts as failed.
    kill -0 "${pids[$i]}" 2>/dev/null && until_exit 10 "${pids[$i]}"
    kill -0 "${pids[$i]}" 2>/dev/null && { echo "run: ${names[$i]} ignored SIGINT for 10 s; killed" >&2; kill -KILL "${pids[$i]}" 2>/dev/null; }
    local rc=0
    wait "${pids[$i]}" 2>/dev/null || rc=$?
    exit_codes+="${exit_codes:+, }\"${names[$i]}\": $rc"
    [[ $rc -ne 0 ]] && failed+="${failed:+, }${names[$i]} (exit $rc)"
  done
  pids=()
  command -v fastdds >/dev/null && fastdds shm clean >/dev/null 2>&1 || true
}
interrupted() {
  echo; echo "run: interrupted"
  [[ -n "${monitor:-}" ]] && kill -INT "$monitor" 2>/dev/null && wait "$monitor" 2>/dev/null
  stop_all
  [[ -n "${watchdog:-}" ]] && kill "$watchdog" 2>/dev/null
  exit $EXIT_STOPPED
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
    echo "run: $name did not become ready (see $out/$name.log)" >&2; tail -5 "$out/$name.log" >&2; stop_all; exit $EXIT_PROCESS_FAILED
  fi
}
echo "run: $name on DDS domain $RIMP_DOMAIN_ID ($profile, $RIMP_CLOCK_MODE); output in $out"
start rimp-sim "$build/sim/rimp-sim" "$scenario" --summary "$out/summary.json" ${time_limit:+--time-limit "$time_limit"} ${seed:+--seed "$seed"} ${randomize:+--randomize-truth "$randomize"} $realtime --checkpoint "$out/sim_checkpoint.json"
start rimp-record "$rimp" record --out "$out/recording.mcap"
pids=("${pids[1]}" "${pids[0]}"); names=("${names[1]}" "${names[0]}"); cmds=("${cmds[1]}" "${cmds[0]}")  # the recorder stops last, after rimp-sim
start rimp-informative "$build/services/informative/app/rimp-informative" "$scenario"
start rimp-reactive "$build/services/reactive/app/rimp-reactive" "$scenario" "${baseline[@]}" --state "$out/reactive_state.json" --timing "$out/reactive_timing.json"
start rimp-symbolic "$build/services/symbolic/app/rimp-symbolic" "$scenario" --state "$out/symbolic_state.json"

started_ms=$(( $(date +%s%N) / 1000000 ))  # wall time of the run itself, after start-up
# The monitor runs in the background: bash runs a trap (SIGTERM, the watchdog) only once the
# foreground command ends, so the foreground is only ever a `wait` (until_exit).
# The monitor takes the time limit from the scenario unless --time-limit overrides it.
"$rimp" monitor --scenario "$scenario" ${time_limit:+--time-limit "$time_limit"} > >(tee "$out/outcome.txt") &
monitor=$!
# Until the monitor ends or any process dies: a crashed simulator would otherwise leave the
# monitor waiting for a clock that never comes. Each round checks every process (kill -0: one
# reaped by bash fails it), then waits until the monitor or any process exits (until_exit, at
# most 0.2 s): the run's end is seen when it happens, not at the next poll. With --respawn, a
# dead process is started again with its arguments (rimp-sim with --resume of its checkpoint), at
# most N times per process, as ROS 2 launch's respawn does.
declare -A respawned=()
code=0; died=""
while kill -0 "$monitor" 2>/dev/null && [[ -z "$died" ]]; do
  for (( i=0; i<${#pids[@]}; i++ )); do
    kill -0 "${pids[$i]}" 2>/dev/null && continue
    rc=0; wait "${pids[$i]}" 2>/dev/null || rc=$?
    n=${names[$i]}
    if (( ${respawned[$n]:-0} < respawn )); then
      respawned[$n]=$(( ${respawned[$n]:-0} + 1 ))
      extra=""
      [[ "$n" == rimp-sim ]] && extra="--resume $(printf '%q' "$out/sim_checkpoint.json")"
      echo "run: $n died during the run with exit $rc; respawning it (${respawned[$n]} of $respawn)" | tee -a "$out/respawns.txt" >&2
      eval "exec ${cmds[$i]} $extra" >>"$out/$n.log" 2>&1 &  # exec: the pid is the process's
      pids[$i]=$!; echo $! >"$out/pids/$n"
      continue
    fi
    died="$n (exit $rc)"
    exit_codes+="${exit_codes:+, }\"$n\": $rc"
    echo "run: $n died during the run with exit $rc$( (( respawn > 0 )) && echo " after $respawn respawns") (see $out/$n.log)" >&2
    unset 'pids[i]' 'names[i]' 'cmds[i]'; pids=("${pids[@]}"); names=("${names[@]}"); cmds=("${cmds[@]}")
    kill -INT "$monitor" 2>/dev/null
    break
  done
  [[ -z "$died" ]] && until_exit 0.2 "$monitor" "${pids[@]}"
done
wait "$monitor" || code=$?
ended_ms=$(( $(date +%s%N) / 1000000 ))
stop_all
stopped_ms=$(( $(date +%s%N) / 1000000 ))
trap - INT TERM
[[ -n "${watchdog:-}" ]] && kill "$watchdog" 2>/dev/null
[[ -n "$died" ]] && failed="$died${failed:+, $failed}"
# The outcome: the monitor's word judged against the summary (deploy/judge.py): a collision or an
# object away from where the task last released it makes it "violation"; a patrol world at its
# time limit with its cycles done is accomplished.
judged=$(python3 "$top/deploy/judge.py" "$out" "$code") || judged='{"outcome": "stopped", "reasons": ["deploy/judge.py failed"]}'
outcome=$(python3 -c 'import json, sys; j = json.loads(sys.argv[1]); print(j["outcome"]); [print("run: " + r, file=sys.stderr) for r in j["reasons"]]' "$judged")
case $outcome in accomplished) code=$EXIT_ACCOMPLISHED ;; violation) code=$EXIT_VIOLATION ;; world_reset) code=$EXIT_WORLD_RESET ;; esac
# Any failed process decides the outcome: its run is never "accomplished".
if [[ -n "$failed" ]]; then
  echo "run: failed processes: $failed" >&2
  code=$EXIT_PROCESS_FAILED outcome=process_failed
fi
# Per-step timing (rimp-reactive --timing): the control step's p50/p99/max and the planner's
# setup and search time per request go into summary.json ("control_step", "planner") and one line.
# After a respawn the file holds every incarnation of rimp-reactive: the figures are over all of
# them, and summary.json's "control_step_by_incarnation" has each one's (up to its last write).
if [[ -f "$out/reactive_timing.json" && -f "$out/summary.json" ]]; then
  python3 - "$out/summary.json" "$out/reactive_timing.json" <<'PY' || echo "run: could not merge $out/reactive_timing.json" >&2
import json, sys
summary_path, timing_path = sys.argv[1], sys.argv[2]
s, t = json.load(open(summary_path)), json.load(open(timing_path))
s["control_step"], s["planner"] = t["control_step"], t["planner"]
incarnations = t.get("incarnations", [])
s["control_step_by_incarnation"] = [dict(e["control_step"], incarnation=e["incarnation"]) for e in incarnations]
json.dump(s, open(summary_path, "w"), indent=2)
c, p = t["control_step"], t["planner"]
line = (f"run: control step (last sensor message to cmd_vel, wall) p50 {c['p50_ms']:.2f} ms, p99 {c['p99_ms']:.2f} ms, "
        f"max {c['max_ms']:.2f} ms over {c['steps']} steps")
if len(incarnations) > 1:
    line += f" of {len(incarnations)} rimp-reactive incarnations (" + " + ".join(str(e["control_step"]["steps"]) for e in incarnations) + ")"
if p:
    setup = sorted(r["setup_seconds"] for r in p); search = sorted(r["search_seconds"] for r in p)
    line += (f"; planner {len(p)} requests, setup median {1000 * setup[len(setup) // 2]:.0f} ms (max {1000 * setup[-1]:.0f}), "
             f"search median {1000 * search[len(search) // 2]:.0f} ms (max {1000 * search[-1]:.0f})")
print(line, file=sys.stderr)
PY
fi
wall=$(( ended_ms - started_ms ))
ms() { printf '%d.%03d' $(( $1 / 1000 )) $(( $1 % 1000 )); }
# Where the script's wall time went: starting the processes (each up to its readiness report),
# the run (wall_seconds), stopping them; and the run's ends as Unix time, against which
# summary.json's timing (first and last step) tells the lead-in and the tail of the run.
phases="\"start_up_seconds\": $(ms $(( started_ms - begun_ms ))), \"shut_down_seconds\": $(ms $(( stopped_ms - ended_ms ))), \"started_unix\": $(ms "$started_ms"), \"ended_unix\": $(ms "$ended_ms")"
mode=full; [[ ${#baseline[@]} -gt 0 ]] && mode=$(IFS=' '; echo "${baseline[*]}")
printf '{"scenario": "%s", "mode": "%s", "outcome": "%s", "exit_code": %d, "domain": %d, "wall_seconds": %d.%03d, "phases": {%s}, "processes": {%s}, "cpu_seconds": {%s}, "judged": %s}\n' \
  "$name" "$mode" "$outcome" "$code" "$RIMP_DOMAIN_ID" $(( wall / 1000 )) $(( wall % 1000 )) "$phases" "$exit_codes" "$cpu_seconds" "$judged" >"$out/outcome.json"
"$rimp" render "$out" >"$out/render.log" 2>&1 || echo "run: rendering failed (see $out/render.log)" >&2
echo "run: $outcome; summary in $out/summary.json"
exit "$code"
