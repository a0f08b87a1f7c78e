#!/usr/bin/env python3
"""How far one bed differs from another of the same condition, against how far single-run effect pairs differ:
for every pair of the null suites (replicate_nulls.py) and of the single-run suites (single_runs.py), the mean
relative difference L = mean(REAL - SIM) / mean(SIM) over the shared stroke and its RMS R, on 100 depths
(linear interpolation). Prints the nulls' 95th / 99th percentile and largest |L| and R, and how many effect
pairs lie beyond each envelope in |L| or R: the share of single-run mismatches a level-and-RMS test calibrated
on those nulls could report (docs/diagnosis.md, "How much a single run can show"). Statistics of the curves
only; no diagnosis is run.

  python3 tools/suites/null_envelope.py --nulls NULLS [NULLS ...] --singles SUITE [SUITE ...]
"""
import argparse
import json
import math
import os


def read_curve(path):
    """Depth and force columns of a terrafit curve CSV (comment lines skipped)."""
    z, f, iz, i_f = [], [], None, None
    for n, line in enumerate(open(path), 1):
        if line.startswith("#") or not line.strip():
            continue
        cells = [c.strip() for c in line.split(",")]
        if iz is None:
            if "depth_m" not in cells or "force_N" not in cells:
                raise SystemExit("%s:%d: expected a header with depth_m and force_N, found %s" % (path, n, line.strip()))
            iz, i_f = cells.index("depth_m"), cells.index("force_N")
            continue
        try:
            z.append(float(cells[iz]))
            f.append(float(cells[i_f]))
        except (ValueError, IndexError):
            raise SystemExit("%s:%d: expected numbers in depth_m and force_N, found %s" % (path, n, line.strip()))
    if len(z) < 2:
        raise SystemExit("%s: expected at least two rows, found %d" % (path, len(z)))
    return z, f


def interp(z, f, x):
    if x <= z[0]:
        return f[0]
    for i in range(1, len(z)):
        if z[i] >= x:
            t = (x - z[i - 1]) / (z[i] - z[i - 1]) if z[i] > z[i - 1] else 0.0
            return f[i - 1] + t * (f[i] - f[i - 1])
    return f[-1]


def level_and_rms(pair):
    zs, fs = read_curve(os.path.join(pair, "sim.csv"))
    zr, fr = read_curve(os.path.join(pair, "real.csv"))
    lo, hi = max(zs[0], zr[0]), min(zs[-1], zr[-1])
    grid = [lo + (hi - lo) * i / 99 for i in range(100)]
    s = [interp(zs, fs, x) for x in grid]
    r = [interp(zr, fr, x) for x in grid]
    ms = sum(s) / len(s)
    d = [(b - a) / ms for a, b in zip(s, r)]
    return sum(d) / len(d), math.sqrt(sum(x * x for x in d) / len(d))


def suite_stats(root):
    key = json.load(open(os.path.join(root, "answer_key.json")))
    cases = key["cases"] if isinstance(key, dict) else key
    return [(c["case"], c["effect"], level_and_rms(os.path.join(root, "pairs", c["case"]))) for c in cases]


def quantile(v, p):
    v = sorted(v)
    i = p * (len(v) - 1)
    a = int(math.floor(i))
    b = min(a + 1, len(v) - 1)
    return v[a] + (i - a) * (v[b] - v[a])


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--nulls", nargs="+", required=True, help="null suites (replicate_nulls.py output)")
    ap.add_argument("--singles", nargs="+", required=True, help="single-run suites (single_runs.py output)")
    a = ap.parse_args()
    nulls = [s for root in a.nulls for (_, _, s) in suite_stats(root)]
    effects = [s for root in a.singles for (_, e, s) in suite_stats(root) if e != "none"]
    if not nulls or not effects:
        raise SystemExit("expected null pairs and effect pairs, found %d and %d" % (len(nulls), len(effects)))
    lev = [abs(l) for l, _ in nulls]
    rms = [r for _, r in nulls]
    print("%d null pairs, %d single-run effect pairs" % (len(nulls), len(effects)))
    for name, p in (("95th percentile", 0.95), ("99th percentile", 0.99), ("largest", 1.0)):
        L, R = quantile(lev, p), quantile(rms, p)
        beyond = sum(1 for l, r in effects if abs(l) > L or r > R)
        print("%-16s |level| %5.1f %%  RMS %5.1f %%  effect pairs beyond: %d (%.0f %%)" %
              (name, 100 * L, 100 * R, beyond, 100.0 * beyond / len(effects)))


if __name__ == "__main__":
    main()
