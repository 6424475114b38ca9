#!/usr/bin/env bash
# Many runs, each through deploy/run.sh with its own seed; prints a table and writes batch.json:
# accomplished, collisions, final-placement mismatches, sim time, replans by condition, Fix
# episodes, failures by reason.
#   deploy/batch.sh SCENARIO.yaml [--runs N] [--seed S] [--out DIR] [--jobs J] [--time-limit S]
#   deploy/batch.sh --generated FAMILY|all [--hard] [--objects K] [--runs N] [--seed S] [...]
#                   [--no-replan] [--no-informative] [--compare] [--guide MODE] [--randomize-truth]
#   (also: rimp batch ...)
# A scenario file runs with randomized truth (objects drawn from the priors, unknown obstacles
# jittered; run i with seed S + i). --generated draws world i with `rimp generate FAMILY --seed
# S+i` (all: the families in turn, every other round hard) and runs it as drawn (add
# --randomize-truth to redraw its truth too). --jobs J runs J worlds at once, each on its own
# DDS domain; lockstep runs are deterministic per seed, so the table is the same for any J.
# --time-limit S overrides every scenario's sim.time_limit (the default). --no-replan /
# --no-informative run the baselines (see rimp-reactive -h), --compare the full system and both
# baselines on the same seeds, --guide MODE passes rimp-reactive's --guide (e.g. none).
set -uo pipefail
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${RIMP_BUILD_DIR:-$top/build}
rimp="$build/services/cli/rimp"
usage() { sed -n '5,8p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}/usage: /' >&2; exit 2; }
die() { echo "batch: $*" >&2; exit 2; }

scenario=""; family=""; hard=0; objects=""
runs=10; seed=1; out=""; flags=(); compare=0; jobs=1; time_limit=""; guide=""; randomize=""
if [[ $# -ge 1 && "$1" != --* ]]; then
  [[ -f "$1" ]] || { echo "batch: no scenario file '$1'" >&2; usage; }
  scenario=$1; shift; randomize=1
fi
while [[ $# -gt 0 ]]; do
  case "$1" in
    --generated) [[ -n "${2:-}" ]] || die "--generated needs a family (or all)"; family=$2; shift 2 ;;
    --hard) hard=1; shift ;;
    --objects) [[ "${2:-}" =~ ^[1-9][0-9]*$ ]] || die "--objects needs a positive integer"; objects=$2; shift 2 ;;
    --runs) [[ "${2:-}" =~ ^[1-9][0-9]*$ ]] || die "--runs needs a positive integer"; runs=$2; shift 2 ;;
    --seed) [[ "${2:-}" =~ ^[0-9]+$ ]] || die "--seed needs a non-negative integer"; seed=$2; shift 2 ;;
    --jobs) [[ "${2:-}" =~ ^[1-9][0-9]*$ && $2 -le 16 ]] || die "--jobs needs an integer from 1 to 16"; jobs=$2; shift 2 ;;
    --time-limit) [[ "${2:-}" =~ ^[0-9]+([.][0-9]+)?$ && ! "$2" =~ ^0+([.]0*)?$ ]] || die "--time-limit needs positive seconds"; time_limit=$2; shift 2 ;;
    --out) [[ $# -ge 2 ]] || die "--out needs a directory"; out=$2; shift 2 ;;
    --no-replan|--no-informative) flags+=("$1"); shift ;;
    --guide) [[ "${2:-}" =~ ^[a-z_]+$ ]] || die "--guide needs a mode (e.g. none)"; guide=$2; shift 2 ;;
    --randomize-truth) randomize=1; shift ;;
    --compare) compare=1; shift ;;
    -h|--help) usage ;;
    *) echo "batch: unknown argument '$1'" >&2; usage ;;
  esac
done
[[ -n "$scenario" || -n "$family" ]] || { echo "batch: give a scenario file or --generated FAMILY" >&2; usage; }
[[ -n "$scenario" && -n "$family" ]] && die "give a scenario file or --generated, not both"
[[ -z "$family" && ( $hard -eq 1 || -n "$objects" ) ]] && die "--hard and --objects go with --generated"
families=(pick sequence rotation rooms hidden prior patrol clutter)
if [[ -n "$family" && "$family" != all ]]; then
  ok=0; for f in "${families[@]}" swap; do [[ $f == "$family" ]] && ok=1; done
  [[ $ok -eq 1 ]] || die "unknown family '$family' (one of: ${families[*]} swap all)"
fi
if [[ $compare -eq 1 && ${#flags[@]} -gt 0 ]]; then
  die "--compare runs every mode itself; do not combine it with ${flags[*]}"
fi
for exe in "$rimp" "$build/sim/rimp-sim"; do [[ -x "$exe" ]] || die "$exe is missing: build first (deploy/build.sh)"; done
if [[ -n "$scenario" ]]; then label=$(basename "$scenario" .yaml); else label=generated-$family; [[ $hard -eq 1 ]] && label+=-hard; fi
out=${out:-$top/runs/$(date +%Y%m%d-%H%M%S)-batch-$label}
if [[ -d "$out" && -n "$(ls -A "$out" 2>/dev/null)" ]]; then
  die "output folder '$out' is not empty (an earlier batch is there); give another --out or remove it"
fi
mkdir -p "$out"
if [[ $compare -eq 1 ]]; then modes=(full no-replan no-informative); else
  mode=full; [[ ${#flags[@]} -gt 0 ]] && mode=$(IFS=+; echo "${flags[*]#--}")
  modes=("$mode")
fi
[[ -n "$guide" ]] && for i in "${!modes[@]}"; do modes[$i]="${modes[$i]}+guide-$guide"; done

# The worlds: one file per run index, shared by every mode.
worlds=(); world_family=()
if [[ -n "$family" ]]; then
  mkdir -p "$out/worlds"
  for (( i=0; i<runs; i++ )); do
    s=$(( seed + i )); f=$family; h=$hard
    if [[ $family == all ]]; then f=${families[$(( i % ${#families[@]} ))]}; (( (i / ${#families[@]}) % 2 == 1 )) && h=1; fi
    file="$out/worlds/$f$([[ $h -eq 1 ]] && echo -hard)-$s.yaml"
    gen=("$rimp" generate "$f" --seed "$s" --out "$file")
    [[ $h -eq 1 ]] && gen+=(--hard)
    [[ -n "$objects" && $f != pick && $f != patrol ]] && gen+=(--objects "$objects")
    "${gen[@]}" 2>>"$out/worlds/generate.log" || { echo "batch: ${gen[*]} failed (see $out/worlds/generate.log)" >&2; exit 1; }
    worlds+=("$file"); world_family+=("$f$([[ $h -eq 1 ]] && echo -hard)")
  done
else
  for (( i=0; i<runs; i++ )); do worlds+=("$scenario"); world_family+=("$label"); done
fi

# The scenario's own sim.time_limit unless --time-limit: run.sh is always told explicitly.
limit_of() {
  [[ -n "$time_limit" ]] && { echo "$time_limit"; return; }
  python3 - "$1" <<'PY'
import sys, yaml
d = yaml.safe_load(open(sys.argv[1]))
print(((d or {}).get("sim") or {}).get("time_limit", 600.0))
PY
}

# Domains: run.sh takes a free one and holds its lock for the run (see run.sh), so runs at once,
# of this batch or of any other, never share a domain. A domain set by the caller is not used:
# J runs on one domain would see each other.
unset RIMP_DOMAIN_ID

tasks=()  # "mode|index"
for mode in "${modes[@]}"; do
  mkdir -p "$out/$mode"
  for (( i=0; i<runs; i++ )); do tasks+=("$mode|$i"); done
done
total=${#tasks[@]}; finished=0
declare -a slot_pid=()
progress() {
  printf '\rbatch: [%-30s] %d/%d' "$(printf '%*s' $(( (finished * 30) / total )) '' | tr ' ' '#')" "$finished" "$total" >&2
}
started_ms=$(( $(date +%s%N) / 1000000 ))
# TERM, not INT: a background job of a non-interactive shell starts with SIGINT ignored.
trap 'for p in "${slot_pid[@]}"; do [[ -n "$p" ]] && kill -TERM "$p" 2>/dev/null; done; wait; echo; echo "batch: interrupted" >&2; exit 4' INT TERM
progress
for t in "${tasks[@]}"; do
  mode=${t%%|*}; i=${t##*|}; s=$(( seed + i )); world=${worlds[$i]}
  args=()
  IFS=+ read -r -a parts <<<"$mode"
  for p in "${parts[@]}"; do
    case $p in full) ;; guide-*) args+=(--guide "${p#guide-}") ;; *) args+=("--$p") ;; esac
  done
  [[ -n "$randomize" ]] && args+=(--randomize-truth "$s")
  # A free slot: wait for any run to end while all J are busy.
  slot=-1
  while [[ $slot -lt 0 ]]; do
    for (( j=0; j<jobs; j++ )); do
      if [[ -z "${slot_pid[$j]:-}" ]] || ! kill -0 "${slot_pid[$j]}" 2>/dev/null; then
        if [[ -n "${slot_pid[$j]:-}" ]]; then
          wait "${slot_pid[$j]}" 2>/dev/null; finished=$(( finished + 1 )); progress
        fi
        slot_pid[$j]=""; slot=$j; break
      fi
    done
    [[ $slot -lt 0 ]] && wait -n 2>/dev/null
  done
  limit=$(limit_of "$world")
  # A wall-clock guard: lockstep runs at tens of times real time, so a run still going after
  # 120 s + its sim limit in wall seconds is hung (a crashed process leaves the simulator
  # stepping at one step per lockstep_timeout); run.sh stops it cleanly on SIGTERM (outcome
  # "stopped", with the processes' logs as evidence).
  wall_limit=$(python3 -c "import sys; print(int(120 + float(sys.argv[1])))" "$limit")
  timeout --signal=TERM --kill-after=30 "$wall_limit" "$top/deploy/run.sh" "$world" --seed "$s" \
    --time-limit "$limit" "${args[@]}" --out "$out/$mode/run-$s" >"$out/$mode/run-$s.log" 2>&1 &
  slot_pid[$slot]=$!
done
for (( j=0; j<jobs; j++ )); do
  if [[ -n "${slot_pid[$j]:-}" ]]; then wait "${slot_pid[$j]}" 2>/dev/null; finished=$(( finished + 1 )); progress; fi
done
trap - INT TERM
wall_ms=$(( $(date +%s%N) / 1000000 - started_ms ))
echo >&2
python3 "$top/deploy/batch_table.py" "$out" "$(( wall_ms / 1000 )).$(( wall_ms % 1000 / 100 ))" "$jobs" "${modes[@]}" -- "${world_family[@]}"
