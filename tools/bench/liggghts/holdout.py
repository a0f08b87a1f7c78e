#!/usr/bin/env python3
"""A concealed-pair suite whose intrusions are run by LIGGGHTS, an independent DEM code (issue #5's hold-out
idea: the diagnosis is tuned on terrafit's own DEM; this suite asks whether it names the same physics when
another simulator's contact and wall implementations made the curves).

terrafit prepares the beds (spheres, quartz-sand-2 contact parameters, size scale 2, 50 mm box, 30 mm bed;
the same set-up as test_data/concealed/dem, other seeds); LIGGGHTS runs every intrusion (circular and
hemispherical feet, quarter scale, 10 mm at 0.1 m/s) with its own Hertz-Mindlin, wall and mesh code and epsd2
rolling resistance (an elastic-plastic rolling spring, where terrafit uses a constant torque). SIM is the base
physics on beds S; REAL has one effect switched on, on other beds (R, or its own). Five beds per curve
(--replicates; the paper's 5 repeats, as test_data/concealed/dem), written as replicates. The answer key is answer_key.json; the diagnosis never reads it.

  python3 tools/bench/liggghts/holdout.py --bin build/bin/terrafit --out /tmp/terrafit-liggghts-holdout
  build/bin/terrafit diagnose-bench /tmp/terrafit-liggghts-holdout

Effects (--magnitude large, the default): cohesion (SJKR k = 6e4 J/m^3 between grains only), shape (SIM rolling
friction 0.05 instead of 0.2), compaction (bed pressed by a plate at 8 kPa), floor (bed 17.5 mm instead of 30 mm),
wall (box 40 mm instead of 50 mm), inertia (0.5 m/s instead of 0.1 m/s), plus two null pairs; each for both feet
(16 pairs). --magnitude small: 2e4 J/m^3, SIM rolling friction 0.1, 2 kPa, 20 mm bed, 44 mm box, 0.25 m/s.
--draw N prepares fresh beds (seeds + 1000 N). Cost with 5 replicates: 30 beds (terrafit) and 90 LIGGGHTS
intrusions (20-40 s each), about 75 min of CPU (replicates 1-3 are the same beds and runs as with --replicates 3,
and cached). --feet
rectangular,semicylindrical runs the paper's other two feet on the same beds (write them to another --out, or the
case ids collide).
"""
import argparse
import concurrent.futures
import copy
import csv
import json
import math
import os
import random
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import compare  # noqa: E402

BASE = {
    "foot": "circular",
    "sand": "quartz-sand-2",
    "shape": "spheres",
    "physics": {"rolling": "constant-torque"},
    "sand_parameters": {"size_scale": 2.0},
    "bed": {"box_x_m": 0.05, "box_y_m": 0.05, "bed_depth_m": 0.03},
    "intrusion": {"foot_scale": 0.25, "speed_m_per_s": 0.1, "max_depth_m": 0.01, "depth_step_m": 0.00025,
                  "average_window_m": 0.00025, "start_gap_m": 0.001},
}
# Effect magnitudes: "large" (the original draw) and "small" (as test_data/concealed/dem's small magnitude).
MAGNITUDES = {
    "large": {"k_coh": 6e4, "mur_sim": 0.05, "v_fast": 0.5, "floor_bed_m": 0.0175, "wall_box_m": 0.04,
              "compaction_Pa": 8000.0},
    "small": {"k_coh": 2e4, "mur_sim": 0.1, "v_fast": 0.25, "floor_bed_m": 0.02, "wall_box_m": 0.044,
              "compaction_Pa": 2000.0},
}
MUR_BASE, V_BASE = 0.2, 0.1
BEDS, RUNS, PAIRS = {}, {}, {}
# --magnitude random (a validation draw, docs/holdout-liggghts.md): every effect's magnitude drawn from a continuous
# range by --seed (the ranges of terrafit conceal --dem-magnitude random), and stated conditions changed on pairs
# that do not carry the matching effect (0.07 m/s instead of 0.1 and a 36 mm bed instead of 30: measured inert) or
# the milder way on a pair of their own (a 60 mm box instead of 50: the wall effect, REAL the milder side), so a
# verdict cannot follow the changed field.
DECOY = {"speed": 0.07, "bed_m": 0.036, "box_m": 0.06}


def draw_magnitudes(seed):
    rng = random.Random(seed)
    sig3 = lambda v: float("%.3g" % v)
    log_uniform = lambda lo, hi: math.exp(rng.uniform(math.log(lo), math.log(hi)))
    return {"k_coh": sig3(log_uniform(1.5e4, 8e4)), "mur_sim": sig3(rng.uniform(0.03, 0.12)),
            "compaction_Pa": sig3(log_uniform(2e3, 1e4)), "floor_bed_m": sig3(rng.uniform(0.0165, 0.021)),
            "wall_box_m": sig3(rng.uniform(0.039, 0.045)), "v_fast": sig3(rng.uniform(0.25, 0.6))}


def effect_beds(m, off):
    """The bed families of every configuration: S, R, N as prepared, and the floor, wall and compaction beds of
    magnitudes m; first seeds moved by off."""
    return {
        "S": ({}, 9101 + off), "R": ({}, 9201 + off), "N": ({}, 9301 + off),
        "F": ({"bed_depth_m": m["floor_bed_m"]}, 9401 + off),
        "W": ({"box_x_m": m["wall_box_m"], "box_y_m": m["wall_box_m"]}, 9501 + off),
        "C": ({"compacted": True, "compaction_pressure_Pa": m["compaction_Pa"]}, 9601 + off),
    }


def configure(magnitude, draw, seed=None):
    """Fills BEDS (name -> (changes to the base scenario's "bed", first seed)), RUNS (name -> (bed family,
    rolling friction, cohesion k, speed)) and PAIRS (id -> (effect, SIM run, REAL run, truth)). Draw d > 0 moves
    every bed seed by 1000 d (fresh beds; draw 0 is the original suite)."""
    if magnitude == "random":
        return configure_random(seed, draw)
    m = MAGNITUDES[magnitude]
    off = 1000 * draw
    BEDS.update(effect_beds(m, off))
    RUNS.update({
        "base_S": ("S", MUR_BASE, 0.0, V_BASE),
        "base_R": ("R", MUR_BASE, 0.0, V_BASE),
        "base_N": ("N", MUR_BASE, 0.0, V_BASE),
        "lowroll_S": ("S", m["mur_sim"], 0.0, V_BASE),
        "coh_R": ("R", MUR_BASE, m["k_coh"], V_BASE),
        "fast_R": ("R", MUR_BASE, 0.0, m["v_fast"]),
        "base_F": ("F", MUR_BASE, 0.0, V_BASE),
        "base_W": ("W", MUR_BASE, 0.0, V_BASE),
        "base_C": ("C", MUR_BASE, 0.0, V_BASE),
    })
    PAIRS.update({
        "lig_01": ("none", "base_S", "base_R", {}),
        "lig_02": ("none", "base_S", "base_N", {}),
        "lig_03": ("cohesion", "base_S", "coh_R", {"cohesion_energy_density_J_m3": m["k_coh"]}),
        "lig_04": ("shape", "lowroll_S", "base_R", {"sim_rolling_friction": m["mur_sim"], "rolling_friction": MUR_BASE}),
        "lig_05": ("compaction", "base_S", "base_C", {"compaction_pressure_Pa": m["compaction_Pa"]}),
        "lig_06": ("floor", "base_S", "base_F", {"bed_depth_target_m": m["floor_bed_m"], "sim_bed_depth_target_m": 0.03}),
        "lig_07": ("wall", "base_S", "base_W", {"box_m": m["wall_box_m"], "sim_box_m": 0.05}),
        "lig_08": ("inertia", "base_S", "fast_R", {"speed_m_per_s": m["v_fast"], "sim_speed_m_per_s": V_BASE}),
    })


def configure_random(seed, draw):
    """The random-magnitude draw with decoys (10 pairs per foot); bed seeds move by 1000 x draw as above."""
    m = draw_magnitudes(seed)
    off = 1000 * draw
    BEDS.update(effect_beds(m, off))
    BEDS.update({
        "D": ({"bed_depth_m": DECOY["bed_m"]}, 9701 + off),
        "X": ({"box_x_m": DECOY["box_m"], "box_y_m": DECOY["box_m"]}, 9801 + off),
    })
    RUNS.update({
        "base_S": ("S", MUR_BASE, 0.0, V_BASE),
        "base_R": ("R", MUR_BASE, 0.0, V_BASE),
        "slow_N": ("N", MUR_BASE, 0.0, DECOY["speed"]),
        "base_D": ("D", MUR_BASE, 0.0, V_BASE),
        "base_X": ("X", MUR_BASE, 0.0, V_BASE),
        "slow_S": ("S", MUR_BASE, 0.0, DECOY["speed"]),
        "lowroll_S": ("S", m["mur_sim"], 0.0, V_BASE),
        "coh_D": ("D", MUR_BASE, m["k_coh"], V_BASE),
        "fast_R": ("R", MUR_BASE, 0.0, m["v_fast"]),
        "base_F": ("F", MUR_BASE, 0.0, V_BASE),
        "base_W": ("W", MUR_BASE, 0.0, V_BASE),
        "base_C": ("C", MUR_BASE, 0.0, V_BASE),
    })
    PAIRS.update({
        "lig_01": ("none", "base_S", "base_R", {}),
        "lig_02": ("none", "base_S", "slow_N", {"decoy_speed_m_per_s": DECOY["speed"]}),
        "lig_03": ("none", "base_S", "base_D", {"decoy_bed_depth_target_m": DECOY["bed_m"]}),
        # The 60 mm box is not inert: REAL 18-30 % below SIM (draw 7, seed 52; docs/holdout-liggghts.md), the
        # wall effect with REAL the milder side. 0.07 m/s and the 36 mm bed measured inert (as the plain null).
        "lig_04": ("wall", "base_S", "base_X", {"box_m": DECOY["box_m"], "sim_box_m": 0.05,
                                                "direction": "REAL's container wider than SIM's"}),
        "lig_05": ("cohesion", "base_S", "coh_D", {"cohesion_energy_density_J_m3": m["k_coh"],
                                                  "decoy_bed_depth_target_m": DECOY["bed_m"]}),
        "lig_06": ("shape", "lowroll_S", "base_X", {"sim_rolling_friction": m["mur_sim"], "rolling_friction": MUR_BASE,
                                                    "also": "REAL's container 60 mm against SIM's 50 mm (wall, milder)"}),
        "lig_07": ("compaction", "slow_S", "base_C", {"compaction_pressure_Pa": m["compaction_Pa"],
                                                      "decoy_sim_speed_m_per_s": DECOY["speed"]}),
        "lig_08": ("floor", "base_S", "base_F", {"bed_depth_target_m": m["floor_bed_m"], "sim_bed_depth_target_m": 0.03}),
        "lig_09": ("wall", "base_S", "base_W", {"box_m": m["wall_box_m"], "sim_box_m": 0.05}),
        "lig_10": ("inertia", "base_S", "fast_R", {"speed_m_per_s": m["v_fast"], "sim_speed_m_per_s": V_BASE}),
    })


REPLICATES = 5
FEET = ("circular", "hemispherical")


def prepare_bed(a, fam, k):
    """terrafit prepares (or reuses) the bed and runs a 0.5 mm intrusion whose scenario JSON carries the
    run facts (time step, skin, free surface) that the LIGGGHTS deck needs."""
    changes, seed0 = BEDS[fam]
    name = "%s_%d" % (fam, k)
    d = os.path.join(a.out, "work", "beds")
    os.makedirs(d, exist_ok=True)
    sc = copy.deepcopy(BASE)
    sc["bed"].update(changes)
    sc["bed"]["seed"] = seed0 + k
    sc["intrusion"]["max_depth_m"] = 0.0005
    sp = os.path.join(d, name + ".in.json")
    json.dump(sc, open(sp, "w"), indent=1)
    prep_json = os.path.join(d, name + ".prep.scenario.json")
    if not os.path.exists(prep_json):
        subprocess.run([a.bin, "simulate", "--scenario", sp, "--bed", os.path.join(d, name + ".json"), "--threads", "1",
                        "--no-progress", "--out", os.path.join(d, name + ".prep.csv"), "--json", prep_json],
                       check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return os.path.join(d, name + ".json"), json.load(open(prep_json))


def run_name(run, foot, k):
    return "%s_%d" % (run, k) if foot == "circular" else "%s_%s_%d" % (run, foot[:4], k)


def liggghts_run(a, run, foot, k):
    fam, mur, k_coh, speed = RUNS[run]
    d = os.path.join(a.out, "work", "runs", run_name(run, foot, k))
    curve_path = os.path.join(d, "curve.json")
    bed, sc = prepare_bed(a, fam, k)
    # The container and bed as a lab would record them: measured bed depth (surface above the floor), inner
    # width, and the dry bulk density of a core sample from the middle (grain density x central solid fraction).
    container = {"bed_depth_m": sc["run"]["free_surface_z_m"],
                 "container_width_m": min(sc["bed"]["box_x_m"], sc["bed"]["box_y_m"]),
                 "bulk_density_kg_m3": sc["run"]["packing_fraction"] * sc["sand_parameters"]["particle"]["density_kg_m3"]}
    if os.path.exists(curve_path):
        return dict(json.load(open(curve_path)), **container)
    sc = copy.deepcopy(sc)
    sc["foot"] = foot
    sc["intrusion"]["max_depth_m"] = 0.01
    sc["intrusion"]["speed_m_per_s"] = speed
    # Sampling: one point per depth step, the mean force over that step (the bed preparation does not use it).
    sc["intrusion"]["depth_step_m"] = a.depth_step
    sc["intrusion"]["average_window_m"] = a.depth_step
    gap = sc["run"]["foot_start_z_m"] - sc["run"]["free_surface_z_m"]
    sc["run"]["intrusion_steps"] = int(math.ceil((gap + 0.01) / (speed * sc["run"]["dt_s"]))) + 20
    sc["sand_parameters"]["particle_particle"]["rolling_friction"] = mur
    for key in ("particle_foot", "particle_wall"):
        sc["sand_parameters"][key]["rolling_friction"] = MUR_BASE
    os.makedirs(d, exist_ok=True)
    sj = os.path.join(d, "scenario.json")
    json.dump(sc, open(sj, "w"), indent=1)
    subprocess.run([sys.executable, os.path.join(HERE, "make_inputs.py"), "--bed", bed, "--scenario", sj, "--out", d],
                   check=True)
    deck = open(os.path.join(d, "in.intrusion")).read()
    # LIGGGHTS's own rolling model: the elastic-plastic spring epsd2 (terrafit's is a constant torque).
    deck = deck.replace("rolling_friction cdt", "rolling_friction epsd2")
    if k_coh > 0.0:
        # SJKR between grains only (type 1 - type 1); the walls and the foot stay cohesionless.
        deck = deck.replace("pair_style      gran model hertz tangential history rolling_friction epsd2",
                            "pair_style      gran model hertz tangential history cohesion sjkr rolling_friction epsd2")
        deck = deck.replace("pair_coeff      * *",
                            "fix m6 all property/global cohesionEnergyDensity peratomtypepair 2 %.9g 0 0 0\n"
                            "pair_coeff      * *" % k_coh)
    open(os.path.join(d, "in.intrusion"), "w").write(deck)
    with open(os.path.join(d, "out.txt"), "w") as out:
        subprocess.run(["mpirun", "--allow-run-as-root", "--bind-to", "none", "-np", "1", "liggghts", "-in",
                        "in.intrusion", "-log", "log.lammps"], cwd=d, check=True, stdout=out, stderr=subprocess.STDOUT)
    meta = json.load(open(os.path.join(d, "meta.json")))
    curve = compare.liggghts_curve(os.path.join(d, "force.txt"), meta)
    json.dump({"curve": curve, "speed": speed}, open(curve_path, "w"))
    os.remove(os.path.join(d, "force.txt"))
    return dict({"curve": curve, "speed": speed}, **container)


def write_curve(path, runs, foot):
    """One CSV of replicates with what a lab would know: foot, speed, mean measured bed depth, container width,
    mean bulk density."""
    depth = sum(r["bed_depth_m"] for r in runs) / len(runs)
    density = sum(r["bulk_density_kg_m3"] for r in runs) / len(runs)
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        f.write("# foot: %s\n# medium: quartz-sand-2\n# source: dem\n# speed_m_per_s: %g\n# bed_depth_m: %.4f\n"
                "# container_width_m: %g\n# bulk_density_kg_m3: %.0f\n# foot_scale: 0.25\n"
                % (foot, runs[0]["speed"], depth, runs[0]["container_width_m"], density))
        f.write("replicate,depth_m,force_N\n")
        for k, r in enumerate(runs, 1):
            for depth, force in r["curve"]:
                f.write("%d,%.6g,%.10g\n" % (k, depth, force))
    os.replace(tmp, path)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--bin", required=True, help="terrafit binary (prepares the beds)")
    ap.add_argument("--out", required=True, help="suite folder (pairs/, answer_key.json, work/ cache)")
    ap.add_argument("--jobs", type=int, default=2, help="LIGGGHTS runs at once (one core each)")
    ap.add_argument("--replicates", type=int, default=REPLICATES, help="beds per curve")
    ap.add_argument("--feet", default=",".join(FEET),
                    help="comma-separated feet (circular, hemispherical, rectangular, semicylindrical); default "
                         "%(default)s")
    ap.add_argument("--seed", type=int, default=None,
                    help="with --magnitude random: the seed of the magnitudes and of the case-id order")
    ap.add_argument("--magnitude", choices=sorted(MAGNITUDES) + ["random"], default="large",
                    help="effect magnitudes (default %(default)s; small: SJKR 2e4 J/m^3, SIM rolling friction 0.1, "
                         "0.25 m/s, 20 mm bed, 44 mm box, 2 kPa)")
    ap.add_argument("--draw", type=int, default=0,
                    help="fresh beds: every bed seed + 1000 x DRAW (default 0, the original beds)")
    ap.add_argument("--depth-step", type=float, default=BASE["intrusion"]["depth_step_m"],
                    help="sampling of the curves [m]: one point per step, the mean force over it (default "
                         "%(default)s; an independent simulator may write denser curves)")
    a = ap.parse_args()
    if a.draw < 0:
        ap.error("--draw must be 0 or positive")
    if not (1e-6 <= a.depth_step <= 1e-3):
        ap.error("--depth-step must lie in [1e-6, 1e-3] m")
    if (a.magnitude == "random") != (a.seed is not None):
        ap.error("--seed goes with --magnitude random, and --magnitude random needs a --seed")
    configure(a.magnitude, a.draw, a.seed)
    # One --out holds one configuration: the bed and run caches are named by family, not by magnitude or draw.
    os.makedirs(os.path.join(a.out, "work"), exist_ok=True)
    cfg_path, cfg = os.path.join(a.out, "work", "config.json"), {"magnitude": a.magnitude, "draw": a.draw}
    if a.seed is not None:
        cfg["seed"] = a.seed
    if a.depth_step != BASE["intrusion"]["depth_step_m"]:
        cfg["depth_step_m"] = a.depth_step
    if os.path.exists(cfg_path) and json.load(open(cfg_path)) != cfg:
        ap.error("--out %s was made with %s; use another folder" % (a.out, json.load(open(cfg_path))))
    json.dump(cfg, open(cfg_path, "w"))
    feet = [f.strip() for f in a.feet.split(",") if f.strip()]
    for f in feet:
        if f not in ("circular", "hemispherical", "rectangular", "semicylindrical"):
            ap.error("--feet: unknown foot '%s'" % f)
    if not feet or len(set(feet)) != len(feet):
        ap.error("--feet: name each foot once")
    os.makedirs(os.path.join(a.out, "pairs"), exist_ok=True)
    if a.replicates < 2:
        ap.error("--replicates must be at least 2 (the noise comes from the replicate SD)")
    reps = range(1, a.replicates + 1)
    with concurrent.futures.ThreadPoolExecutor(a.jobs) as pool:
        # Beds first (each once; both feet meet the same beds), then every intrusion.
        beds = sorted({(RUNS[r][0], k) for r in RUNS for k in reps})
        list(pool.map(lambda fk: prepare_bed(a, *fk), beds))
        jobs = sorted({(r, foot, k) for _, (_, sr, rr, _) in PAIRS.items() for r in (sr, rr) for foot in feet
                       for k in reps})
        curves = dict(zip(jobs, pool.map(lambda j: liggghts_run(a, *j), jobs)))
    cases = []
    order = list(range(1, len(feet) * len(PAIRS) + 1))
    if a.seed is not None:  # case ids shuffled so that their order reveals nothing
        random.Random(a.seed ^ 0xDE3).shuffle(order)
    for n, (foot, (pid, (effect, sim_run, real_run, truth))) in enumerate(
            ((f, item) for f in feet for item in PAIRS.items()), 1):
        cid = "lig_%02d" % order[n - 1]
        sims = [curves[(sim_run, foot, k)] for k in reps]
        reals = [curves[(real_run, foot, k)] for k in reps]
        pd = os.path.join(a.out, "pairs", cid)
        os.makedirs(pd, exist_ok=True)
        write_curve(os.path.join(pd, "sim.csv"), sims, foot)
        write_curve(os.path.join(pd, "real.csv"), reals, foot)
        open(os.path.join(pd, "foot"), "w").write(foot + "\n")
        cases.append({"case": cid, "effect": effect, "foot": foot, "foot_scale": 0.25, "magnitude": a.magnitude,
                      "draw": a.draw,
                      "sim_runs": [run_name(sim_run, foot, k) for k in reps],
                      "real_runs": [run_name(real_run, foot, k) for k in reps], "truth": truth})
        print("%s %-13s %-10s" % (cid, foot, effect), flush=True)
    cases.sort(key=lambda c: c["case"])
    json.dump({"simulator": "LIGGGHTS (intrusions), terrafit (beds)", "cases": cases},
              open(os.path.join(a.out, "answer_key.json"), "w"), indent=1)


if __name__ == "__main__":
    main()
