#!/usr/bin/env python3
"""The outcome of one run, from what rimp monitor said and what rimp-sim measured.

usage: deploy/judge.py RUN_DIR MONITOR_EXIT_CODE
Prints one JSON line: {"outcome": ..., "reasons": [...], "cycles": ...}.

- The monitor's code: 0 the symbolic controller reported the task accomplished (7: so, but the
  robot collided), 1 infeasible, 3 time limit, anything else stopped.
- A run is "accomplished" only with no collision and every object where the task last released
  it (summary.json "placement"); otherwise a run the controller called accomplished is a
  "violation", with the collisions and mismatched objects as reasons.
- A recurrent task (a generated world's header line "# judge: patrol object=I regions=A,B
  cycles=N") never ends by itself: at the time limit it is accomplished when object I was
  released (as a task action) in each of the regions at least N times, i.e. N cycles; an object
  the task has grasped again since its last release is in transit, not misplaced.
"""
import json
import os
import re
import sys


def judge(run_dir, code):
    # 7: the monitor saw the task reported done with collisions; the summary below says why.
    outcome = {0: "accomplished", 1: "infeasible", 3: "time_limit", 7: "accomplished"}.get(code, "stopped")
    reasons = []
    result = {}
    try:
        with open(os.path.join(run_dir, "summary.json")) as f:
            summary = json.load(f)
    except (OSError, ValueError):
        summary = None
    header = ""
    try:
        with open(os.path.join(run_dir, "scenario.yaml")) as f:
            header = "".join(line for line in f if line.startswith("#"))
    except OSError:
        pass
    patrol = re.search(r"^# judge: patrol object=(\d+) regions=([a-z0-9_,]+) cycles=(\d+)", header, re.M)
    if patrol and summary is not None:
        obj, regions, needed = int(patrol.group(1)), patrol.group(2).split(","), int(patrol.group(3))
        counts = {r: 0 for r in regions}
        for rel in summary.get("task_releases", []):
            if rel.get("object") == obj and rel.get("region") in counts:
                counts[rel["region"]] += 1
        cycles = min(counts.values()) if counts else 0
        result["cycles"] = cycles
        result["cycles_needed"] = needed
        if outcome == "time_limit":
            if cycles >= needed:
                outcome = "accomplished"
            else:
                reasons.append(f"{cycles} of {needed} patrol cycles by the time limit")
    if outcome == "accomplished":
        if summary is None:
            outcome, reasons = "violation", ["no summary.json: collisions and placement unchecked"]
        else:
            collisions = summary.get("collisions", {}).get("count", 0)
            if collisions:
                first = (summary["collisions"].get("events") or [{}])[0]
                reasons.append(f"{collisions} collision steps (first at t = {first.get('time', '?')} s: "
                               f"{first.get('body', '?')} with {first.get('with', '?')})")
            placement = summary.get("placement")
            if placement is None:
                reasons.append("no placement check in summary.json")
            else:
                for o in placement.get("objects", []):
                    if not o.get("held") and not o.get("inside"):
                        x, y = o["position"]
                        reasons.append(f"object {o['object']} ends at ({x:.2f}, {y:.2f}), "
                                       f"{o['distance_outside']:.2f} m outside {o['region']} where the task last released it")
            if reasons:
                outcome = "violation"
    result.update({"outcome": outcome, "reasons": reasons})
    return result


if __name__ == "__main__":
    if len(sys.argv) != 3 or not re.fullmatch(r"-?\d+", sys.argv[2]):
        sys.exit(__doc__.split("\n\n")[1])
    print(json.dumps(judge(sys.argv[1], int(sys.argv[2]))))
