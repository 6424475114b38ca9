#!/usr/bin/env python3
"""deploy/batch_table.py: a run whose process logs hold bytes that are not UTF-8 (a crashed
process's last line, say) still gets its row, and the table and batch.json are written."""
import json
import os
import subprocess
import sys
import tempfile

batch_table = sys.argv[1]
failures = []

# Not UTF-8: a lone continuation byte, a truncated multi-byte sequence, a Latin-1 byte.
BAD = b"\x80\xe2\x82 caf\xe9"


def write_run(root, seed, outcome, log):
    d = os.path.join(root, "lockstep", f"run-{seed}")
    os.makedirs(d)
    json.dump({"sim_time": 42.5, "path_length": 12.0, "collisions": {"count": 0, "events": []},
               "placement": {"checked": 1, "mismatches": 0}}, open(os.path.join(d, "summary.json"), "w"))
    json.dump({"outcome": outcome, "judged": {"outcome": outcome, "reasons": []}, "wall_seconds": 3.0},
              open(os.path.join(d, "outcome.json"), "w"))
    open(os.path.join(d, "outcome.txt"), "wb").write(b"rimp: " + BAD + b"\n")
    open(os.path.join(d, "rimp-reactive.log"), "wb").write(log)
    return d


with tempfile.TemporaryDirectory() as out:
    # The log's lines around the bad bytes must still count.
    write_run(out, 1, "accomplished",
              b"rimp-reactive: plan request 1 for object 1 ((i) belief left the region)\n" + BAD + b"\n"
              b"rimp-reactive: plan request 2 for object 1 ((ii) waypoint unreachable)\n"
              b"rimp-reactive: Fix mode: object 2 blocks the path\n")
    crashed = write_run(out, 2, "time_limit",
                        b"reactive: action 3 GraspObject(2)\n" + BAD + b"\n"
                        b"rimp-reactive: approaching object 2\n")
    open(os.path.join(crashed, "rimp-sim.log"), "wb").write(BAD + b"\nterminate called after " + BAD + b"\n")
    # Whatever the locale: the processes' machines read text as UTF-8.
    env = dict(os.environ, PYTHONUTF8="1")
    done = subprocess.run([sys.executable, batch_table, out, "5.0", "2", "lockstep", "--", "1=rooms", "2=shelves"],
                          stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env)
    if done.returncode != 0:
        failures.append(f"batch_table.py exited {done.returncode}: {done.stderr.decode(errors='replace')[-600:]}")
    elif not os.path.exists(os.path.join(out, "batch.json")):
        failures.append("no batch.json")
    else:
        mode = json.load(open(os.path.join(out, "batch.json")))["modes"]["lockstep"]
        rows = {r["seed"]: r for r in mode["rows"]}
        if mode["runs"] != 2 or mode["accomplished"] != 1:
            failures.append(f"runs/accomplished: {mode['runs']}/{mode['accomplished']} (expected 2/1)")
        if rows.get(1, {}).get("replans", {}).get("i") != 1 or rows.get(1, {}).get("replans", {}).get("ii") != 1:
            failures.append(f"replans of run 1: {rows.get(1, {}).get('replans')} (expected one (i), one (ii))")
        if rows.get(1, {}).get("fix_episodes") != 1:
            failures.append(f"Fix episodes of run 1: {rows.get(1, {}).get('fix_episodes')} (expected 1)")
        evidence = rows.get(2, {}).get("evidence", "")
        if "last action GraspObject(2)" not in evidence or "rimp-sim.log: terminate called" not in evidence:
            failures.append(f"evidence of run 2: {evidence!r}")
        if "lockstep" not in done.stdout.decode(errors="replace"):
            failures.append("no table on stdout")
if failures:
    sys.exit("FAIL:\n  " + "\n  ".join(failures))
print("ok")
