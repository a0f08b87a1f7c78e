#!/usr/bin/env python3
"""Datum and compliance pairs with a granular bed's noise, made from the null pairs of holdout.py suites.

A DEM cannot misplace its own depth zero or bend its rig, so these two effects are made the way a lab gets them:
REAL's recorded depth column is changed, SIM is left as it is.
  datum:      z_rec = z + dz            (force at recorded depth z_rec is F(z_rec - dz); dz < 0: zero set late)
  compliance: z_rec = z + C F(z)        (crosshead travel includes the rig's deflection C F; readings whose
                                         z_rec does not increase, while the force drops, are not recorded)
Each null pair of every SUITE gives four pairs: datum dz = -a zmax and +b zmax, compliance C F_max = c zmax and
d zmax (defaults 6 / 2.5 / 6 / 2.5 %, the analytic suite's large and small magnitudes). The answer key is
written beside the pairs; `terrafit diagnose-bench OUT` scores them (docs/holdout-liggghts.md).

Usage: datum_compliance.py --out DIR [--datum 0.06,0.025] [--compliance 0.06,0.025] SUITE [SUITE ...]
"""
import argparse
import collections
import json
import os


def read_curve(path):
    head, header, rows = [], None, []
    for line in open(path):
        if line.startswith("#"):
            head.append(line)
        elif header is None:
            header = line
        elif line.strip():
            r, z, f = line.strip().split(",")[:3]
            rows.append((r, float(z), float(f)))
    if header is None or not header.lower().startswith("replicate"):
        raise SystemExit("%s: expected a long-form replicate,depth_m,force_N file" % path)
    reps = collections.OrderedDict()
    for r, z, f in rows:
        reps.setdefault(r, []).append((z, f))
    return head, header, reps


def pair_magnitudes(text, name):
    try:
        big, small = (float(x) for x in text.split(","))
    except ValueError:
        raise SystemExit("--%s: expected two fractions of the stroke, e.g. 0.06,0.025; found '%s'" % (name, text))
    if not (0 < big < 0.5 and 0 < small < 0.5):
        raise SystemExit("--%s: fractions must lie in (0, 0.5)" % name)
    return big, small


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", required=True, help="folder for pairs/ and answer_key.json")
    ap.add_argument("--datum", default="0.06,0.025", help="large (REAL late) and small (REAL early) shift / stroke")
    ap.add_argument("--compliance", default="0.06,0.025", help="large and small C F_max / stroke")
    ap.add_argument("suites", nargs="+", help="holdout.py output folders (their null pairs are used)")
    a = ap.parse_args()
    d_big, d_small = pair_magnitudes(a.datum, "datum")
    c_big, c_small = pair_magnitudes(a.compliance, "compliance")
    os.makedirs(os.path.join(a.out, "pairs"), exist_ok=True)
    cases, n = [], 0
    for suite in a.suites:
        key = json.load(open(os.path.join(suite, "answer_key.json")))
        for c in key["cases"]:
            if c["effect"] != "none":
                continue
            src = os.path.join(suite, "pairs", c["case"])
            head, header, reps = read_curve(os.path.join(src, "real.csv"))
            zmax = max(z for v in reps.values() for z, _ in v)
            fmax = max(sum(f for _, f in v[-3:]) / len(v[-3:]) for v in reps.values())
            for effect, magnitude, value in (("datum", "large", -d_big * zmax), ("datum", "small", d_small * zmax),
                                             ("compliance", "large", c_big * zmax / fmax),
                                             ("compliance", "small", c_small * zmax / fmax)):
                n += 1
                cid = "dc_%02d" % n
                dst = os.path.join(a.out, "pairs", cid)
                os.makedirs(dst, exist_ok=True)
                for f in ("sim.csv", "foot"):
                    open(os.path.join(dst, f), "w").write(open(os.path.join(src, f)).read())
                with open(os.path.join(dst, "real.csv"), "w") as out:
                    out.writelines(head)
                    out.write(header)
                    for r, v in reps.items():
                        last = 0.0
                        for z, f in v:
                            zr = z + value if effect == "datum" else z + value * f
                            if zr <= last:
                                continue
                            last = zr
                            out.write("%s,%.7g,%.10g\n" % (r, zr, f))
                truth = {"delta_z_m": value} if effect == "datum" else {"C_m_per_N": value}
                cases.append({"case": cid, "effect": effect, "foot": c["foot"], "foot_scale": c.get("foot_scale", 0.25),
                              "magnitude": magnitude, "from": "%s:%s" % (os.path.basename(os.path.normpath(suite)), c["case"]),
                              "truth": truth})
    json.dump({"note": "REAL's depth column changed (datum_compliance.py); SIM as in the source null pair",
               "cases": cases}, open(os.path.join(a.out, "answer_key.json"), "w"), indent=1)
    print("%d pairs in %s" % (n, a.out))


if __name__ == "__main__":
    main()
