#!/usr/bin/env python3
"""Replicate-vs-replicate null pairs from a replicated suite: every distinct side of its pairs (the answer key's
`sim_runs` / `real_runs`, three beds of one condition) gives the single-run pairs bed i (SIM) against bed j (REAL),
i < j, with the same metadata on both curves. Written as OUT/pairs/null_NNN/{sim,real}.csv, the foot file and an
answer key of `none` pairs (with the run names), so `terrafit diagnose-bench OUT` measures the false-alarm rate of
single-run diagnoses on many more nulls than a suite's own (issue 16: "0 false alarms on nulls"). The beds of one
side are independent preparations of one condition; pairs that share a bed are not independent of each other.

  python3 tools/suites/replicate_nulls.py SUITE OUT
"""
import argparse
import itertools
import json
import os
import shutil
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from single_runs import one_replicate  # noqa: E402  (one CSV format, one reader of it)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("suite", help="folder with pairs/<id>/{sim,real}.csv and answer_key.json (with *_runs lists)")
    ap.add_argument("out", help="output folder (pairs/ and answer_key.json)")
    a = ap.parse_args()
    key_path = os.path.join(a.suite, "answer_key.json")
    if not os.path.exists(key_path):
        raise SystemExit("%s: no answer_key.json" % a.suite)
    key = json.load(open(key_path))
    cases = key["cases"] if isinstance(key, dict) else key
    seen, out_cases = set(), []
    for c in cases:
        for side in ("sim", "real"):
            runs = c.get(side + "_runs")
            if not runs:
                raise SystemExit("%s: case %s has no %s_runs list" % (key_path, c.get("case"), side))
            if tuple(runs) in seen:
                continue
            seen.add(tuple(runs))
            src = os.path.join(a.suite, "pairs", c["case"])
            for i, j in itertools.combinations(range(1, len(runs) + 1), 2):
                pid = "null_%03d" % (len(out_cases) + 1)
                t = os.path.join(a.out, "pairs", pid)
                os.makedirs(t, exist_ok=True)
                one_replicate(os.path.join(src, side + ".csv"), os.path.join(t, "sim.csv"), i)
                one_replicate(os.path.join(src, side + ".csv"), os.path.join(t, "real.csv"), j)
                if os.path.exists(os.path.join(src, "foot")):
                    shutil.copyfile(os.path.join(src, "foot"), os.path.join(t, "foot"))
                out_cases.append({"case": pid, "effect": "none", "foot": c.get("foot"),
                                  "foot_scale": c.get("foot_scale"), "from_case": c["case"], "side": side,
                                  "sim_runs": [runs[i - 1]], "real_runs": [runs[j - 1]]})
    os.makedirs(a.out, exist_ok=True)
    tmp = os.path.join(a.out, "answer_key.json.tmp")
    json.dump({"cases": out_cases, "source": os.path.abspath(a.suite)}, open(tmp, "w"), indent=1)
    os.replace(tmp, os.path.join(a.out, "answer_key.json"))
    print("wrote %d null pairs from %d sides to %s" % (len(out_cases), len(seen), a.out))


if __name__ == "__main__":
    main()
