#!/usr/bin/env python3
"""Curve agreement of terrafit's DEM and LIGGGHTS over an ensemble of beds (tools/bench/dem-vs-liggghts).

One intrusion curve of a ~10,000-grain bed is dominated by force-chain build-up and collapse that no code
reproduces from one run to the next (even terrafit with 1 vs 2 threads on the same bed differs by ~20 % RMS).
The quantity both codes should agree on is therefore the scenario's *expected* curve. For each of K bed seeds,
terrafit prepares the bed (saved as JSON) and runs the intrusion; LIGGGHTS runs the same intrusion on the same
bed (make_inputs.py). Both codes use one core per run; two runs go at once.

Printed and written to WORK/ensemble.json:
  * the two ensemble-mean curves with their standard errors (sample SD / sqrt K) per depth;
  * RMS(mean_T - mean_L) / RMS(mean_L)  -- the agreement figure compared with the 10 % target;
  * the RMS expected from the ensemble noise alone, sqrt(mean(SE_T^2 + SE_L^2)) / RMS(mean_L), so that a reader
    can tell a model difference from too few beds;
  * each code's single-run spread (RMS over beds of a curve minus its code's mean, relative).
"""
import argparse
import concurrent.futures as cf
import json
import math
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import compare  # noqa: E402


def run_seed(args, seed):
    """terrafit (prepares the bed, or reuses WORK/seed_N/bed.json) then LIGGGHTS on that bed; curves are
    always recomputed, so a rebuilt binary is never compared through stale results."""
    d = os.path.join(args.work, "seed_%d" % seed)
    os.makedirs(d, exist_ok=True)
    tf_csv = os.path.join(d, "terrafit.csv")
    subprocess.run([args.bin, "simulate", "--scenario", args.ref, "--seed", str(seed), "--bed",
                    os.path.join(d, "bed.json"), "--threads", "1", "--no-progress", "--out", tf_csv],
                   check=True, stdout=subprocess.DEVNULL)
    lig = os.path.join(d, "liggghts")
    subprocess.run([sys.executable, os.path.join(HERE, "make_inputs.py"), "--bed", os.path.join(d, "bed.json"),
                    "--scenario", os.path.join(d, "terrafit.scenario.json"), "--out", lig], check=True)
    with open(os.path.join(lig, "out.txt"), "w") as out:
        subprocess.run(["mpirun", "--allow-run-as-root", "-np", "1", "liggghts", "-in", "in.intrusion",
                        "-log", "log.lammps"], cwd=lig, check=True, stdout=out, stderr=subprocess.STDOUT)
    meta = json.load(open(os.path.join(lig, "meta.json")))
    return compare.read_terrafit(tf_csv), compare.liggghts_curve(os.path.join(lig, "force.txt"), meta)


def mean_se(curves):
    k = len(curves)
    n = min(len(c) for c in curves)
    mean = [sum(c[i][1] for c in curves) / k for i in range(n)]
    sd = [math.sqrt(sum((c[i][1] - mean[i]) ** 2 for c in curves) / (k - 1)) if k > 1 else float("nan")
          for i in range(n)]
    return [curves[0][i][0] for i in range(n)], mean, [s / math.sqrt(k) for s in sd]


def rms(v):
    return math.sqrt(sum(x * x for x in v) / len(v))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", required=True, help="terrafit binary")
    ap.add_argument("--ref", required=True, help="reference scenario JSON")
    ap.add_argument("--work", required=True)
    ap.add_argument("--beds", type=int, default=8)
    ap.add_argument("--first-seed", type=int, default=101)
    ap.add_argument("--jobs", type=int, default=2)
    a = ap.parse_args()
    a.work = os.path.abspath(a.work)
    seeds = list(range(a.first_seed, a.first_seed + a.beds))
    with cf.ThreadPoolExecutor(max_workers=a.jobs) as ex:
        results = list(ex.map(lambda s: run_seed(a, s), seeds))
    tf = [r[0] for r in results]
    lg = [r[1] for r in results]
    n = min(min(len(c) for c in tf), min(len(c) for c in lg))
    tf = [c[:n] for c in tf]
    lg = [c[:n] for c in lg]
    depth, mt, st = mean_se(tf)
    _, ml, sl = mean_se(lg)
    ref = rms(ml)
    diff = rms([x - y for x, y in zip(mt, ml)]) / ref
    noise = math.sqrt(sum(x * x + y * y for x, y in zip(st, sl)) / n) / ref
    spread_t = math.sqrt(sum((c[i][1] - mt[i]) ** 2 for c in tf for i in range(n)) / (n * len(tf))) / ref
    spread_l = math.sqrt(sum((c[i][1] - ml[i]) ** 2 for c in lg for i in range(n)) / (n * len(lg))) / ref
    mean_ratio = sum(mt) / sum(ml) - 1.0
    print("ensemble of %d beds (seeds %d-%d), one core per run" % (len(seeds), seeds[0], seeds[-1]))
    print("depth_mm  terrafit_N (SE)    LIGGGHTS_N (SE)")
    for i in range(n):
        print("%7.2f  %7.3f (%5.3f)   %7.3f (%5.3f)" % (depth[i] * 1e3, mt[i], st[i], ml[i], sl[i]))
    print("mean force: terrafit %.3f N, LIGGGHTS %.3f N (%+.1f %%)" % (sum(mt) / n, sum(ml) / n, 100 * mean_ratio))
    print("single-run spread about its code's mean: terrafit %.1f %%, LIGGGHTS %.1f %%" % (100 * spread_t, 100 * spread_l))
    print("RMS difference of the ensemble means: %.1f %% of the LIGGGHTS RMS force (target 10 %%); "
          "expected from the ensemble noise alone: %.1f %%" % (100 * diff, 100 * noise))
    out = {"beds": len(seeds), "seeds": seeds, "depth_m": depth, "terrafit_mean_N": mt, "terrafit_se_N": st,
           "liggghts_mean_N": ml, "liggghts_se_N": sl, "rms_difference_rel": diff, "noise_expected_rel": noise,
           "single_run_spread_terrafit_rel": spread_t, "single_run_spread_liggghts_rel": spread_l,
           "mean_force_difference_rel": mean_ratio}
    with open(os.path.join(a.work, "ensemble.json"), "w") as f:
        json.dump(out, f, indent=1)


if __name__ == "__main__":
    main()
