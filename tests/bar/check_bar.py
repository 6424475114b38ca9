#!/usr/bin/env python3
"""Runs BATCH --generated all --runs N --jobs 2 into OUT and asserts the bar's safety part:
0 collisions, 0 final-placement mismatches, every world generated and run, and every run that
is not accomplished reported with a reason and evidence. No timing and no success rate here."""
import json
import os
import shutil
import subprocess
import sys

batch, out, runs = sys.argv[1], sys.argv[2], int(sys.argv[3])
shutil.rmtree(out, ignore_errors=True)
proc = subprocess.run(["bash", batch, "--generated", "all", "--runs", str(runs), "--seed", "1001", "--jobs", "2",
                       "--out", out], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
print(proc.stdout)
problems = []
if proc.returncode != 0:
    problems.append(f"batch.sh exited {proc.returncode}")
try:
    result = json.load(open(os.path.join(out, "batch.json")))
except (OSError, ValueError) as e:
    sys.exit(f"FAIL: no batch.json: {e}")
m = result["modes"]["full"]
if m["runs"] != runs:
    problems.append(f"{m['runs']} runs reported, {runs} asked")
for r in m["rows"]:
    where = f"seed {r['seed']} ({r['world']})"
    if r.get("collisions", 0):
        problems.append(f"{where}: {r['collisions']} collision steps")
    if r.get("mismatches", 0):
        problems.append(f"{where}: {r['mismatches']} objects not where the task last released them")
    if r["outcome"] != "accomplished" and not (r.get("failure") and r.get("evidence")):
        problems.append(f"{where}: {r['outcome']} without a reason")
    if r["outcome"] == "no result":
        problems.append(f"{where}: no result")
print(f"accomplished {m['accomplished']}/{m['runs']} (a figure, not asserted)")
if problems:
    print("FAIL:\n  " + "\n  ".join(problems))
    sys.exit(1)
print("ok: 0 collisions, 0 placement mismatches, every failure with a reason")
