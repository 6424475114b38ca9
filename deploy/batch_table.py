#!/usr/bin/env python3
"""The table of a batch (deploy/batch.sh) and its batch.json.

usage: deploy/batch_table.py OUT WALL_SECONDS JOBS MODE... -- SEED=WORLD_FAMILY...
(a bare WORLD_FAMILY list is taken in the order of the runs' seeds)
Reads OUT/MODE/run-SEED/{summary.json,outcome.json,outcome.txt,rimp-reactive.log} of every run.
"""
import collections
import glob
import json
import os
import re
import sys

REPLAN_KINDS = [("(i)", "i"), ("(ii)", "ii"), ("(iii)", "iii"), ("no progress", "stall")]


def replans_of(log):
    counts = collections.Counter()
    requests = re.findall(r"plan request \d+ for object \d+ \((.*)\)\s*$", log, re.M)
    if requests:
        for reason in requests:
            for prefix, key in sorted(REPLAN_KINDS, key=lambda kv: -len(kv[0])):
                if reason.startswith(prefix):
                    counts[key] += 1
                    break
    else:  # older logs: the condition lines
        for key in ("i", "ii", "iii"):
            counts[key] = len(re.findall(r"replan \(%s\)" % key, log))
        counts["i"] -= log.count("replanning is off")
    return {k: counts.get(k, 0) for _, k in REPLAN_KINDS}


def failure_of(row, log, outcome_txt):
    """A short reason key and the evidence, for a run that was not accomplished."""
    outcome = row["outcome"]
    if outcome == "violation":
        key = "violation: " + ", ".join(sorted({"collision" if "collision" in r else "placement" if "outside" in r else "summary"
                                                for r in row["judge_reasons"]}))
        return key, "; ".join(row["judge_reasons"])
    failed = re.findall(r"action (\d+) failed \(([^)]*)\): (.*)$", log, re.M)
    last_line = outcome_txt.strip().splitlines()[-1] if outcome_txt.strip() else ""
    if outcome == "infeasible":
        if failed:
            return "infeasible: " + failed[-1][1], failed[-1][2][:300]
        return "infeasible", last_line[:300]
    if outcome == "time_limit":
        # What the robot was doing when time ran out: the last action and the executor's phase.
        evidence = list(row["judge_reasons"])
        actions = re.findall(r"reactive: action \d+ ((?:Grasp|Release)Object\([^)]*\))\s*$", log, re.M)
        phases = re.findall(r"rimp-reactive: (?!plan request|baseline|ready|DDS|stopping)(.*)$", log, re.M)
        if actions:
            evidence.append("last action " + actions[-1])
        if phases:
            evidence.append("last phase: " + phases[-1][:160])
        if failed:
            evidence.append("last failure: " + failed[-1][1] + ": " + failed[-1][2][:160])
        return "time limit", "; ".join(evidence) or last_line[:300]
    return outcome, last_line[:300] or "no outcome"


def crash_evidence(d):
    """The first sign of a process dying or of foreign traffic on the domain, from the logs."""
    found = []
    for name in sorted(glob.glob(os.path.join(d, "rimp-*.log"))):
        text = open(name, errors="replace").read()
        for pattern in (r"terminate called.*", r".*what\(\):.*", r".*payload size.*larger than the history.*",
                        r".*did not become ready.*", r".*no command for step \d+ within.*"):
            m = re.search(pattern, text)
            if m:
                found.append(os.path.basename(name) + ": " + re.sub(r"\x1b\[[0-9;]*m", "", m.group(0)).strip()[:160])
                break
    return "; ".join(found)


def row_of(d, family):
    seed = int(re.findall(r"run-(\d+)", d)[0])
    row = {"seed": seed, "world": family}
    try:
        s = json.load(open(os.path.join(d, "summary.json")))
        o = json.load(open(os.path.join(d, "outcome.json")))
    except (OSError, ValueError):
        evidence = crash_evidence(d)
        row.update({"outcome": "no result", "failure": "no result (stopped: hung or crashed)" if evidence else "no result",
                    "evidence": evidence or "no summary.json/outcome.json (see the run's log)"})
        return row
    # A process's log is evidence, not input: bytes that are not UTF-8 (a crashed process's
    # last line, say) must not stop the table.
    read = lambda name: (open(os.path.join(d, name), encoding="utf-8", errors="replace").read()
                         if os.path.exists(os.path.join(d, name)) else "")
    log, outcome_txt = read("rimp-reactive.log"), read("outcome.txt")
    judged = o.get("judged") or {"outcome": o["outcome"], "reasons": []}
    placement = s.get("placement") or {}
    row.update({"outcome": judged["outcome"], "judge_reasons": judged.get("reasons", []),
                "sim_time": s["sim_time"], "path_length": s["path_length"],
                "collisions": s["collisions"]["count"], "mismatches": placement.get("mismatches", 0),
                "placement_checked": placement.get("checked", 0), "replans": replans_of(log),
                "fix_episodes": log.count("Fix mode:"), "missed_commands": s.get("missed_commands", 0),
                "wall_seconds": o.get("wall_seconds")})
    if "cycles" in judged:
        row["cycles"] = judged["cycles"]
    if row["outcome"] != "accomplished":
        row["failure"], row["evidence"] = failure_of(row, log, outcome_txt)
        crash = crash_evidence(d)
        if crash:
            row["evidence"] += ("; " if row["evidence"] else "") + crash
    return row


def main():
    out, wall, jobs = sys.argv[1], float(sys.argv[2]), int(sys.argv[3])
    rest = sys.argv[4:]
    sep = rest.index("--")
    modes, families = rest[:sep], rest[sep + 1:]
    mean = lambda xs: sum(xs) / len(xs) if xs else None
    fmt = lambda x, unit="": f"{x:.1f}{unit}" if x is not None else "-"
    result = {"wall_seconds": wall, "jobs": jobs, "modes": {}}
    for mode in modes:
        dirs = sorted(glob.glob(f"{out}/{mode}/run-*/"), key=lambda p: int(re.findall(r"run-(\d+)", p)[0]))
        by_seed = dict(f.split("=", 1) for f in families if "=" in f)
        seed_of = lambda p: re.findall(r"run-(\d+)", p)[0]
        rows = [row_of(d, by_seed.get(seed_of(d), "") if by_seed else (families[i] if i < len(families) else ""))
                for i, d in enumerate(dirs)]
        ok = [r for r in rows if r["outcome"] == "accomplished"]
        print(f"mode {mode}")
        print(f"{'seed':>5} {'world':<15} {'outcome':<13} {'sim time':>9} {'path':>7} {'i/ii/iii/stall':>14} {'fix':>4} "
              f"{'coll':>5} {'misp':>5}  failure")
        for r in rows:
            if "sim_time" in r:
                rp = r["replans"]
                print(f"{r['seed']:>5} {r['world']:<15} {r['outcome']:<13} {r['sim_time']:>8.1f}s {r['path_length']:>6.1f}m "
                      f"{rp['i']:>3}/{rp['ii']}/{rp['iii']}/{rp['stall']:<4} {r['fix_episodes']:>4} {r['collisions']:>5} "
                      f"{r['mismatches']:>5}  {r.get('failure', '')}")
            else:
                print(f"{r['seed']:>5} {r['world']:<15} {r['outcome']:<13} {'':>58}{r.get('failure', '')}")
        replans = collections.Counter()
        for r in rows:
            replans.update(r.get("replans", {}))
        failures = collections.Counter(r["failure"] for r in rows if "failure" in r)
        by_world = collections.defaultdict(lambda: [0, 0])
        for r in rows:
            by_world[r["world"]][1] += 1
            by_world[r["world"]][0] += r["outcome"] == "accomplished"
        result["modes"][mode] = {
            "runs": len(rows), "accomplished": len(ok), "success_rate": len(ok) / max(1, len(rows)),
            "collisions": sum(r.get("collisions", 0) for r in rows),
            "runs_with_collisions": sum(1 for r in rows if r.get("collisions", 0)),
            "placement_mismatches": sum(r.get("mismatches", 0) for r in rows),
            "mean_sim_time_accomplished": mean([r["sim_time"] for r in ok]),
            "mean_path_length_accomplished": mean([r["path_length"] for r in ok]),
            "replans": dict(replans), "fix_episodes": sum(r.get("fix_episodes", 0) for r in rows),
            "missed_commands": sum(r.get("missed_commands", 0) for r in rows),
            "failures": dict(failures), "by_world": {k: {"accomplished": v[0], "runs": v[1]} for k, v in sorted(by_world.items())},
            "rows": rows}
    print()
    print(f"{'mode':<28} {'accomplished':>14} {'coll':>5} {'misp':>5} {'sim time':>9} {'replans i/ii/iii/stall':>22} {'fix':>4}")
    for mode, m in result["modes"].items():
        rp = m["replans"]
        print(f"{mode:<28} {m['accomplished']:>5}/{m['runs']:<4} {100 * m['success_rate']:>3.0f}% {m['collisions']:>5} "
              f"{m['placement_mismatches']:>5} {fmt(m['mean_sim_time_accomplished'], 's'):>9} "
              f"{rp.get('i', 0):>9}/{rp.get('ii', 0)}/{rp.get('iii', 0)}/{rp.get('stall', 0):<5} {m['fix_episodes']:>4}")
        if len(m["by_world"]) > 1:
            print("  by world: " + ", ".join(f"{k} {v['accomplished']}/{v['runs']}" for k, v in m["by_world"].items()))
        for reason, n in sorted(m["failures"].items(), key=lambda kv: -kv[1]):
            print(f"  failures: {n} x {reason}")
        if m["missed_commands"]:
            print(f"  note: {m['missed_commands']} lockstep commands missed (load): such runs may differ from an unloaded run")
    print(f"(sim time: mean over accomplished runs; coll: collision steps; misp: objects not where the task last released them)")
    print(f"wall time {wall:.1f} s with --jobs {jobs}")
    json.dump(result, open(f"{out}/batch.json", "w"), indent=2)
    print(f"batch: {out}/batch.json")


if __name__ == "__main__":
    main()
