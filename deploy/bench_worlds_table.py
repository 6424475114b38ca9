#!/usr/bin/env python3
"""The bar's table (deploy/bench_worlds.sh) from a batch.json of deploy/batch.sh.

usage: deploy/bench_worlds_table.py OUT/batch.json
Per family (hard worlds apart) and condition: accomplished, collisions, placement mismatches,
mean sim time of the accomplished runs, replans by condition (i/ii/iii/stall), Fix episodes and
failures by reason; then the targets, and whether the full system is at least as good as each
baseline on every family (on the worlds every condition finished).
"""
import collections
import json
import sys


def main():
    b = json.load(open(sys.argv[1]))
    modes = b["modes"]
    rows = {mode: {r["seed"]: r for r in m["rows"]} for mode, m in modes.items()}
    families = sorted({r["world"] for m in modes.values() for r in m["rows"]},
                      key=lambda w: (w.replace("-hard", ""), w.endswith("-hard")))
    print("\n== per family and condition (accomplished runs/finished runs; sim time: mean over accomplished)")
    print(f"{'family':<15} {'condition':<16} {'accomplished':>12} {'coll':>5} {'misp':>5} {'sim time':>9} "
          f"{'replans i/ii/iii/stall':>22} {'fix':>4}  failures")
    for fam in families:
        for mode in modes:
            rs = [r for r in rows[mode].values() if r["world"] == fam]
            if not rs:
                continue
            ok = [r for r in rs if r["outcome"] == "accomplished"]
            rp = collections.Counter()
            for r in rs:
                rp.update(r.get("replans", {}))
            t = [r["sim_time"] for r in ok]
            fails = collections.Counter(r.get("failure", r["outcome"]) for r in rs if r["outcome"] != "accomplished")
            print(f"{fam:<15} {mode:<16} {len(ok):>5}/{len(rs):<6} {sum(r.get('collisions', 0) for r in rs):>5} "
                  f"{sum(r.get('mismatches', 0) for r in rs):>5} {(f'{sum(t) / len(t):.1f}s') if t else '-':>9} "
                  f"{rp['i']:>9}/{rp['ii']}/{rp['iii']}/{rp['stall']:<6} {sum(r.get('fix_episodes', 0) for r in rs):>4}  "
                  + "; ".join(f"{n} x {k}" for k, n in fails.most_common()))
    print("\n== the bar: targets 0 collisions, 0 placement mismatches, >= 97 % accomplished, every failure with a reason")
    for mode, m in modes.items():
        rate = 100.0 * m["success_rate"]
        unexplained = [r for r in m["rows"] if r["outcome"] != "accomplished" and not r.get("failure")]
        print(f"{mode:<16} accomplished {m['accomplished']}/{m['runs']} ({rate:.1f} %: {'met' if rate >= 97 else 'NOT met'}); "
              f"collisions {m['collisions']} steps in {m['runs_with_collisions']} runs ({'met' if m['collisions'] == 0 else 'NOT met'}); "
              f"placement mismatches {m['placement_mismatches']} ({'met' if m['placement_mismatches'] == 0 else 'NOT met'}); "
              f"failures without a reason {len(unexplained)}")
    if "full" in modes:
        print("\n== full system at least as good as each baseline, per family (worlds every condition finished)")
        for base in [x for x in ("no-replan", "no-informative") if x in modes]:
            worse = []
            for fam in families:
                seeds = [s for s, r in rows["full"].items() if r["world"] == fam and s in rows[base]]
                full_ok = sum(rows["full"][s]["outcome"] == "accomplished" for s in seeds)
                base_ok = sum(rows[base][s]["outcome"] == "accomplished" for s in seeds)
                if full_ok < base_ok:
                    worse.append(f"{fam} {full_ok} < {base_ok} of {len(seeds)}")
            print(f"vs {base:<15} " + ("met on every family" if not worse else "NOT met: " + ", ".join(worse)))
        for s, r in sorted(rows["full"].items()):
            if r["outcome"] != "accomplished":
                print(f"FAILED full seed {s} {r['world']}: {r.get('failure', '?')}: {r.get('evidence', '')[:300]}")
    print(f"wall time {b['wall_seconds']:.0f} s with --jobs {b['jobs']}")


if __name__ == "__main__":
    main()
