#!/usr/bin/env python3
"""Turn a LIGGGHTS foot-force file into a force-depth curve sampled as terrafit samples it, and compare.

Depth below the free surface at step n: v n dt - start_gap. Sample k (depth (k+1) step) is the mean force over
the travel window ending at it -- the same rule as terrafit's intrusion run. Prints both curves, the RMS
difference relative to the RMS of the LIGGGHTS force, and writes the LIGGGHTS curve as a terrafit CSV.
"""
import argparse
import csv
import json
import math


def liggghts_curve(force_file, meta):
    rows = []
    for line in open(force_file):
        if line.startswith("#") or not line.strip():
            continue
        p = line.split()
        rows.append((int(p[0]), float(p[3])))
    n = int(math.floor(meta["max_depth"] / meta["depth_step"] + 1e-9))
    sums, cnt = [0.0] * n, [0] * n
    for step, fz in rows:
        # ave/time reports the mean of the block that ends at `step`; use the block centre.
        t = (step - 0.5 * meta["nave"]) * meta["dt"]
        depth = meta["speed"] * t - meta["gap"]
        for j in range(n):
            dk = (j + 1) * meta["depth_step"]
            if dk - meta["window"] < depth <= dk:
                sums[j] += fz
                cnt[j] += 1
    return [((j + 1) * meta["depth_step"], sums[j] / cnt[j]) for j in range(n) if cnt[j] > 0]


def read_terrafit(path):
    out = []
    with open(path) as f:
        rows = [r for r in f if not r.startswith("#")]
    rd = csv.DictReader(rows)
    for r in rd:
        out.append((float(r["depth_m"]), float(r["force_N"])))
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--meta", required=True)
    ap.add_argument("--force", required=True)
    ap.add_argument("--terrafit", required=True)
    ap.add_argument("--out", required=True, help="LIGGGHTS curve as CSV")
    a = ap.parse_args()
    meta = json.load(open(a.meta))
    lig = liggghts_curve(a.force, meta)
    tf = dict(read_terrafit(a.terrafit))
    with open(a.out, "w") as f:
        f.write("# source: liggghts\n# foot: circular\ndepth_m,force_N\n")
        for d, v in lig:
            f.write("%.6g,%.9g\n" % (d, v))
    diffs, refs = [], []
    print("depth_mm  terrafit_N  liggghts_N")
    for d, v in lig:
        key = min(tf, key=lambda x: abs(x - d))
        if abs(key - d) > 1e-9:
            continue
        print("%7.2f  %10.4f  %10.4f" % (d * 1e3, tf[key], v))
        diffs.append(tf[key] - v)
        refs.append(v)
    rms = math.sqrt(sum(x * x for x in diffs) / len(diffs))
    ref = math.sqrt(sum(x * x for x in refs) / len(refs))
    print("curve RMS difference: %.4f N = %.1f %% of the LIGGGHTS RMS force (%.4f N)" % (rms, 100 * rms / ref, ref))


if __name__ == "__main__":
    main()
