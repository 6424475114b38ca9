#!/usr/bin/env python3
"""deploy/judge.py: a run is accomplished only without collisions and placement mismatches; a
patrol world at its time limit is judged by its cycles."""
import json
import os
import subprocess
import sys
import tempfile

judge = sys.argv[1]


def run(summary, code, header=""):
    with tempfile.TemporaryDirectory() as d:
        if summary is not None:
            json.dump(summary, open(os.path.join(d, "summary.json"), "w"))
        open(os.path.join(d, "scenario.yaml"), "w").write(header + "name: x\n")
        out = subprocess.run([sys.executable, judge, d, str(code)], stdout=subprocess.PIPE, text=True, check=True).stdout
        return json.loads(out)


clean = {"collisions": {"count": 0, "events": []}, "placement": {"checked": 1, "mismatches": 0, "objects": [
    {"object": 1, "region": "r1", "position": [0.5, 0.5], "inside": True, "distance_outside": 0.0}]}, "task_releases": []}
failures = []


def expect(what, got, outcome):
    if got["outcome"] != outcome:
        failures.append(f"{what}: {got} (expected {outcome})")


expect("clean", run(clean, 0), "accomplished")
collided = dict(clean, collisions={"count": 3, "events": [{"time": 1.0, "body": "robot", "with": "rock"}]})
expect("collision", run(collided, 0), "violation")
expect("collision seen by the monitor (exit 7)", run(collided, 7), "violation")
misplaced = dict(clean, placement={"checked": 1, "mismatches": 1, "objects": [
    {"object": 4, "region": "r2", "position": [3.0, 1.0], "inside": False, "distance_outside": 0.63}]})
got = run(misplaced, 0)
expect("mismatch", got, "violation")
if not any("object 4" in r and "0.63 m outside r2" in r for r in got["reasons"]):
    failures.append(f"mismatch reason: {got['reasons']}")
expect("no summary", run(None, 0), "violation")
expect("infeasible", run(clean, 1), "infeasible")
expect("time limit", run(clean, 3), "time_limit")
patrol = "# judge: patrol object=1 regions=r1,r2 cycles=2\n"
rel = lambda region: {"time": 1.0, "object": 1, "region": region}
two = dict(clean, task_releases=[rel("r1"), rel("r2"), rel("r1"), rel("r2")])
expect("patrol with 2 cycles", run(two, 3, patrol), "accomplished")
one = dict(clean, task_releases=[rel("r1"), rel("r2"), rel("r1")])
got = run(one, 3, patrol)
expect("patrol with 1 cycle", got, "time_limit")
if got.get("cycles") != 1:
    failures.append(f"patrol cycles: {got}")
held = dict(two, placement={"checked": 0, "mismatches": 0, "objects": [
    {"object": 1, "region": "r2", "position": [3.0, 1.0], "held": True}]})
expect("patrol stopped mid-carry", run(held, 3, patrol), "accomplished")
expect("patrol with 2 cycles and a collision", run(dict(two, collisions=collided["collisions"]), 3, patrol), "violation")
if failures:
    sys.exit("FAIL:\n  " + "\n  ".join(failures))
print("ok")
