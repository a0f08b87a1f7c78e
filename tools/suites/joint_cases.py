#!/usr/bin/env python3
"""Joint cases from a concealed suite made on several feet (terrafit conceal --dem --dem-feet ..., or
tools/bench/liggghts/holdout.py --feet ...): the pairs that ran the same SIM and REAL configurations (the same
run families, the same beds) on different feet are one test series, diagnosed together by
`terrafit diagnose --pairs`. The grouping reads only the answer key's run names (which configuration each curve
ran), never its effect; the effect is copied into OUT's key for scoring.

  python3 tools/suites/joint_cases.py SUITE OUT      # SUITE/answer_key.json + SUITE/pairs/<case>/{sim,real}.csv
  build/bin/terrafit diagnose-bench OUT [--ignore-metadata]   # scores jointly and one by one

Every entry shares one material (the suite's one sand), one rig (the simulator's) and, as the generators run them,
the same beds (one `bed` label per series).
"""
import json
import os
import re
import sys

FOOT_TOKENS = {"circular", "hemispherical", "semicylindrical", "rectangular", "circ", "hemi", "semi", "rect"}


def family(run):
    """A run's configuration without its foot: 'hemispherical_base_A_1' and 'base_A_1' -> 'base_A_1'."""
    return "_".join(t for t in run.split("_") if t not in FOOT_TOKENS)


def pair_files(suite, case):
    for sim, real in ((("pairs", case, "sim.csv"), ("pairs", case, "real.csv")),
                      (("pairs", case + "_sim.csv"), ("pairs", case + "_real.csv")),
                      ((case, "sim.csv"), (case, "real.csv"))):
        s, r = os.path.join(suite, *sim), os.path.join(suite, *real)
        if os.path.exists(s) and os.path.exists(r):
            return os.path.abspath(s), os.path.abspath(r)
    sys.exit("joint_cases.py: %s: no curves for case %s" % (suite, case))


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    suite, out = sys.argv[1], sys.argv[2]
    key = json.load(open(os.path.join(suite, "answer_key.json")))
    series = {}
    for c in key["cases"]:
        if "sim_runs" not in c or "real_runs" not in c:
            sys.exit("joint_cases.py: case %s: the key names no runs (sim_runs, real_runs)" % c["case"])
        sig = (tuple(family(r) for r in c["sim_runs"]), tuple(family(r) for r in c["real_runs"]))
        series.setdefault(sig, []).append(c)
    os.makedirs(out, exist_ok=True)
    cases = []
    for n, (sig, members) in enumerate(sorted(series.items(), key=lambda kv: min(c["case"] for c in kv[1])), 1):
        effects = {c["effect"] for c in members}
        if len(effects) != 1:
            sys.exit("joint_cases.py: runs %s carry several effects %s" % (sig, sorted(effects)))
        if len({c["foot"] for c in members}) != len(members):
            continue  # the same configuration twice on one foot: not a series over conditions
        cid = "joint_%02d" % n
        pairs = []
        for c in sorted(members, key=lambda c: c["foot"]):
            s, r = pair_files(suite, c["case"])
            # The generators press every foot into the same bed files (holdout.py: "both feet meet the same beds";
            # dem_suite.cpp: runs <foot>_<label>_<bed>): one bed label for the series, so that the joint fit
            # carries one bed level for them all rather than reading it as an effect.
            pairs.append({"label": "%s (%s)" % (c["foot"], c["case"]), "sim": s, "real": r,
                          "bed": "beds " + " | ".join(sig[0] + sig[1])})
        os.makedirs(os.path.join(out, cid), exist_ok=True)
        tmp = os.path.join(out, cid, "pairs.json.tmp")
        json.dump({"pairs": pairs}, open(tmp, "w"), indent=1)
        os.replace(tmp, os.path.join(out, cid, "pairs.json"))
        cases.append({"case": cid, "effect": effects.pop(), "members": [c["case"] for c in members],
                      "feet": sorted(c["foot"] for c in members)})
    json.dump({"source": os.path.abspath(suite), "cases": cases}, open(os.path.join(out, "answer_key.json"), "w"),
              indent=1)
    print("%d joint cases of %s feet from %d pairs" % (len(cases), sorted({len(c["feet"]) for c in cases}),
                                                      len(key["cases"])))


if __name__ == "__main__":
    main()
