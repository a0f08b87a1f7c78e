#!/usr/bin/env python3
"""Single-run suites from a replicated suite: for each k in --replicates, OUT/r<k>/ holds every pair of SUITE with
only replicate k of SIM and replicate k of REAL (other beds on each side, as in the replicated pair), the same
answer key, foot file and SIM scenario. Scores of the diagnosis on one run per side (issue 16: "single runs and 3
replicates per side") come from `terrafit diagnose-bench OUT/r<k>`; the k suites share effect magnitudes, so pool
them only with that caveat (docs/diagnosis.md, "Validation draws").

  python3 tools/suites/single_runs.py SUITE OUT [--replicates 1,2,3]
"""
import argparse
import os
import shutil


def one_replicate(src, dst, k):
    """Copies the CSV at src to dst with its comment lines and header, keeping the rows of replicate k only."""
    lines = open(src).read().splitlines()
    out, col = [], None
    for line in lines:
        if line.startswith("#") or not line.strip():
            out.append(line)
            continue
        cells = line.split(",")
        if col is None:
            if "replicate" not in cells:
                raise SystemExit("%s: expected a 'replicate' column in the header, found %s" % (src, line))
            col = cells.index("replicate")
            out.append(line)
            continue
        if cells[col].strip() == str(k):
            out.append(line)
    if col is None or len(out) == sum(1 for x in out if x.startswith("#") or not x.strip()) + 1:
        raise SystemExit("%s: no rows of replicate %d" % (src, k))
    tmp = dst + ".tmp"
    open(tmp, "w").write("\n".join(out) + "\n")
    os.replace(tmp, dst)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("suite", help="folder with pairs/<id>/{sim,real}.csv and answer_key.json")
    ap.add_argument("out", help="output folder (r<k>/ per replicate)")
    ap.add_argument("--replicates", default="1,2,3", help="replicate numbers, comma-separated (default %(default)s)")
    a = ap.parse_args()
    reps = [int(x) for x in a.replicates.split(",") if x.strip()]
    key = os.path.join(a.suite, "answer_key.json")
    if not os.path.exists(key):
        raise SystemExit("%s: no answer_key.json" % a.suite)
    for k in reps:
        d = os.path.join(a.out, "r%d" % k)
        for pid in sorted(os.listdir(os.path.join(a.suite, "pairs"))):
            s = os.path.join(a.suite, "pairs", pid)
            if not (os.path.exists(os.path.join(s, "sim.csv")) and os.path.exists(os.path.join(s, "real.csv"))):
                continue
            t = os.path.join(d, "pairs", pid)
            os.makedirs(t, exist_ok=True)
            for side in ("sim", "real"):
                one_replicate(os.path.join(s, side + ".csv"), os.path.join(t, side + ".csv"), k)
            for f in ("foot", "sim.scenario.json"):
                if os.path.exists(os.path.join(s, f)):
                    shutil.copyfile(os.path.join(s, f), os.path.join(t, f))
        shutil.copyfile(key, os.path.join(d, "answer_key.json"))
        print("wrote", d)


if __name__ == "__main__":
    main()
