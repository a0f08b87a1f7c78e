#!/usr/bin/env python3
"""Write the LIGGGHTS inputs (bed.data, foot.stl, vars.in) for the terrafit reference intrusion.

Reads the prepared bed (terrafit JSON bed file) and the scenario JSON that `terrafit simulate` wrote beside its
curve (it carries every parameter plus the run facts: time step, skin, free surface, intrusion steps), so that
LIGGGHTS runs exactly the same bed, contact parameters, time step, foot motion and number of steps.
Only the circular (flat disc) foot is supported: its bottom is exact as a mesh, its rim is a 96-gon.
"""
import argparse
import json
import math
import os


def stl_cylinder(cx, cy, z0, radius, height, n=96):
    tris = []
    z1 = z0 + height
    pts = [(cx + radius * math.cos(2 * math.pi * k / n), cy + radius * math.sin(2 * math.pi * k / n)) for k in range(n)]
    for k in range(n):
        a, b = pts[k], pts[(k + 1) % n]
        tris.append(((0, 0, -1), (cx, cy, z0), (b[0], b[1], z0), (a[0], a[1], z0)))  # bottom, normal down
        tris.append(((0, 0, 1), (cx, cy, z1), (a[0], a[1], z1), (b[0], b[1], z1)))    # top
        mx, my = math.cos(2 * math.pi * (k + 0.5) / n), math.sin(2 * math.pi * (k + 0.5) / n)
        tris.append(((mx, my, 0), (a[0], a[1], z0), (b[0], b[1], z0), (b[0], b[1], z1)))
        tris.append(((mx, my, 0), (a[0], a[1], z0), (b[0], b[1], z1), (a[0], a[1], z1)))
    out = ["solid foot"]
    for nrm, *vs in tris:
        out.append("  facet normal %.9e %.9e %.9e" % nrm)
        out.append("    outer loop")
        for v in vs:
            out.append("      vertex %.12e %.12e %.12e" % v)
        out.append("    endloop")
        out.append("  endfacet")
    out.append("endsolid foot")
    return "\n".join(out) + "\n"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bed", required=True, help="terrafit bed file in JSON format")
    ap.add_argument("--scenario", required=True, help="scenario JSON written by terrafit simulate")
    ap.add_argument("--out", required=True, help="folder for the LIGGGHTS inputs")
    ap.add_argument("--nave", type=int, default=10, help="force averaging block [steps]")
    a = ap.parse_args()
    bed = json.load(open(a.bed))
    sc = json.load(open(a.scenario))
    run = sc["run"]
    sp = sc["sand_parameters"]
    if sc["foot"] != "circular":
        raise SystemExit("make_inputs.py: only the circular foot is supported for the LIGGGHTS comparison")
    if any(b[0] != 0 for b in bed["bodies"]):
        raise SystemExit("make_inputs.py: the LIGGGHTS comparison needs a spheres-only bed")
    os.makedirs(a.out, exist_ok=True)
    lx, ly = bed["box_x_m"], bed["box_y_m"]
    rho = sp["particle"]["density_kg_m3"]
    zmax = max(b[4] for b in bed["bodies"]) + 0.06
    with open(os.path.join(a.out, "bed.data"), "w") as f:
        f.write("terrafit reference bed\n\n%d atoms\n2 atom types\n\n" % len(bed["bodies"]))
        f.write("%.9e %.9e xlo xhi\n%.9e %.9e ylo yhi\n%.9e %.9e zlo zhi\n\nAtoms\n\n"
                % (-0.002, lx + 0.002, -0.002, ly + 0.002, -0.002, zmax))
        for i, b in enumerate(bed["bodies"]):
            f.write("%d 1 %.17g %.17g %.17g %.17g %.17g\n" % (i + 1, b[1], rho, b[2], b[3], b[4]))
    radius = math.sqrt(9815e-6 / math.pi) * sc["intrusion"]["foot_scale"]
    z0 = run["foot_start_z_m"]
    gap = z0 - run["free_surface_z_m"]
    with open(os.path.join(a.out, "foot.stl"), "w") as f:
        f.write(stl_cylinder(0.5 * lx, 0.5 * ly, z0, radius, 0.03))

    def young(m):
        return 2.0 * m["shear_modulus_Pa"] * (1.0 + m["poisson"])

    pp, pf, pw = sp["particle_particle"], sp["particle_foot"], sp["particle_wall"]
    if pf != pw or sp["foot_material"] != sp["wall_material"]:
        raise SystemExit("make_inputs.py: foot and walls must share one material for the 2-type LIGGGHTS deck")
    v = {
        "dt": run["dt_s"], "skin": run["skin_m"], "lx": lx, "ly": ly,
        "E_p": young(sp["particle"]), "E_s": young(sp["foot_material"]),
        "nu_p": sp["particle"]["poisson"], "nu_s": sp["foot_material"]["poisson"],
        "e_pp": pp["restitution"], "e_ps": pf["restitution"],
        "mu_pp": pp["friction"], "mu_ps": pf["friction"],
        "mur_pp": pp["rolling_friction"], "mur_ps": pf["rolling_friction"],
        "vz": -sc["intrusion"]["speed_m_per_s"], "nsteps": run["intrusion_steps"], "nave": a.nave,
    }
    # The deck names LIGGGHTS's CDT rolling model; with terrafit's rolling model off it is left out of every
    # pair and wall style (otherwise the particle-steel coefficient, 0.2 in the presets, would still act).
    deck = open(os.path.join(os.path.dirname(os.path.abspath(__file__)), "in.intrusion")).read()
    if sc["physics"]["rolling"] == "none":
        deck = deck.replace(" rolling_friction cdt", "")
        v["mur_pp"] = v["mur_ps"] = 0.0
    with open(os.path.join(a.out, "in.intrusion"), "w") as f:
        f.write(deck)
    with open(os.path.join(a.out, "vars.in"), "w") as f:
        for k, val in v.items():
            f.write("variable %s equal %.17g\n" % (k, val) if not isinstance(val, int) else "variable %s equal %d\n" % (k, val))
    meta = {"z0": z0, "surface": run["free_surface_z_m"], "gap": gap, "speed": sc["intrusion"]["speed_m_per_s"],
            "dt": run["dt_s"], "nave": a.nave, "depth_step": sc["intrusion"]["depth_step_m"],
            "window": sc["intrusion"]["average_window_m"], "max_depth": sc["intrusion"]["max_depth_m"],
            "atoms": len(bed["bodies"]), "steps": run["intrusion_steps"]}
    json.dump(meta, open(os.path.join(a.out, "meta.json"), "w"), indent=1)


if __name__ == "__main__":
    main()
