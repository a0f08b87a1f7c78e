#!/usr/bin/env python3
"""Clump beds of the two engines measured by one rule, and a LIGGGHTS bed as a terrafit bed file
(docs/liggghts.md, "Clumps: the two engines"). Written for the default quartz-sand-3 scenario (70 mm box,
density 2650 kg/m^3: LX, LY, RHO below).

  clump_beds.py add-dump RUN_DIR          (an exported run folder: dump the bed at the start of the intrusion)
  clump_beds.py stats lig RUN_DIR         (RUN_DIR/bed.dump + in.terrafit + facts.txt, after the run)
  clump_beds.py stats vtp FILE.vtp DECK   (terrafit's first VTK snapshot, output.vtk_dir with vtk_every_m 1;
                                           DECK = any in.terrafit of the scenario, for the clump templates)
  clump_beds.py convert RUN_DIR OUT.json  (LIGGGHTS bed -> terrafit-dem-bed JSON, for bed_file)

Statistics: bodies, spheres, bed mass (rho * volume-equivalent sphere of each body), free surface (terrafit's
rule: columns 2 d_mean wide, 2 d_max from the walls, mean of the highest sphere tops), packing fraction of the
core (2 d_mean from walls, floor and surface; Monte Carlo over the union of spheres), coordination number
(distinct body-body contacts per body, bodies with their centre in the core), mean overlap, strip axis |n_z|.
Pure Python (no numpy on this machine).
"""
import itertools
import json
import math
import random
import re
import sys

RHO = 2650.0
LX = LY = 0.07


def templates_from_deck(deck):
    """unit member offsets (over d) and radii per nspheres: {3: [(x,y,z,r)...], 4: [...]}"""
    out = {}
    for line in open(deck):
        if 'particletemplate/multisphere' not in line:
            continue
        n = int(re.search(r'nspheres (\d+)', line).group(1))
        vals = [float(v) for v in re.search(r' spheres ((?:\S+ ){%d})' % (4 * n), line).group(1).split()]
        mass = float(re.search(r' mass (\S+)', line).group(1))
        d = (6 * mass / (math.pi * RHO)) ** (1 / 3)
        if n not in out:
            out[n] = [tuple(v / d for v in vals[4 * k:4 * k + 4]) for k in range(n)]
    return out


def read_lig(run):
    bodies = {}
    spheres = []
    with open(run + '/bed.dump') as f:
        lines = [l.strip() for l in f.read().split('\n')]
    i = lines.index('ITEM: ATOMS id mol type x y z radius') + 1
    for ln in lines[i:]:
        if not ln.strip():
            continue
        aid, mol, typ, x, y, z, r = ln.split()
        mol = int(mol)
        key = mol if mol >= 0 else -int(aid) - 1
        spheres.append((float(x), float(y), float(z), float(r), key))
    return spheres


def read_vtp(path):
    txt = open(path).read()

    def arr(name):
        m = re.search(r'Name="%s"[^>]*>\s*(.*?)</DataArray>' % name, txt, re.S)
        return m.group(1).split()
    pts = re.search(r'<Points>\s*<DataArray[^>]*>\s*(.*?)</DataArray>', txt, re.S).group(1).split()
    rad = arr('radius')
    body = arr('body')
    sp = []
    for k in range(len(rad)):
        sp.append((float(pts[3 * k]), float(pts[3 * k + 1]), float(pts[3 * k + 2]), float(rad[k]), int(body[k])))
    return sp


def group(spheres):
    b = {}
    for s in spheres:
        b.setdefault(s[4], []).append(s)
    return b


def body_d(members, tmpl):
    if len(members) == 1:
        return 2 * members[0][3]
    return members[0][3] / tmpl[len(members)][0][3]


def stats(spheres, tmpl, label):
    bodies = group(spheres)
    ds = {k: body_d(m, tmpl) for k, m in bodies.items()}
    dmean = sum(ds.values()) / len(ds)
    dmax = max(ds.values())
    mass = sum(RHO * math.pi / 6 * d ** 3 for d in ds.values())
    # free surface (terrafit's measure_free_surface)
    margin = min(2 * dmax, 0.25 * LX)
    w = 2 * dmean
    nx = max(1, int((LX - 2 * margin) / w))
    ny = max(1, int((LY - 2 * margin) / w))
    cx, cy = (LX - 2 * margin) / nx, (LY - 2 * margin) / ny
    tops = [[-1e9] * ny for _ in range(nx)]
    for x, y, z, r, _ in spheres:
        i, j = int((x - margin) // cx), int((y - margin) // cy)
        if 0 <= i < nx and 0 <= j < ny:
            tops[i][j] = max(tops[i][j], z + r)
    surf = sum(sum(c) for c in tops) / (nx * ny)
    # core packing, Monte Carlo on a cell grid
    lo = [2 * dmean, 2 * dmean, 2 * dmean]
    hi = [LX - 2 * dmean, LY - 2 * dmean, surf - 2 * dmean]
    rmax = max(s[3] for s in spheres)
    h = 2 * rmax
    cells = {}
    for idx, s in enumerate(spheres):
        cells.setdefault((int(s[0] // h), int(s[1] // h), int(s[2] // h)), []).append(idx)
    rng = random.Random(1)
    n_in = 0
    n_pts = 200000
    # profile: the central region (2 d_mean from the side walls), floor to the surface + 5 mm, 5 mm slabs
    # counted down from the free surface (slab 0 = [surface - 5 mm, surface])
    prof_hits = {}
    prof_n = {}
    lo_all = [lo[0], lo[1], 0.0]
    hi_all = [hi[0], hi[1], surf + 0.005]
    n_core = 0
    for it in range(n_pts):
        p = [lo_all[k] + (hi_all[k] - lo_all[k]) * rng.random() for k in range(3)]
        c = (int(p[0] // h), int(p[1] // h), int(p[2] // h))
        hit = False
        for di in (-1, 0, 1):
            for dj in (-1, 0, 1):
                for dk in (-1, 0, 1):
                    for idx in cells.get((c[0] + di, c[1] + dj, c[2] + dk), ()):
                        s = spheres[idx]
                        if (p[0] - s[0]) ** 2 + (p[1] - s[1]) ** 2 + (p[2] - s[2]) ** 2 < s[3] ** 2:
                            hit = True
                            break
                    if hit:
                        break
                if hit:
                    break
            if hit:
                break
        slab = int(math.floor((surf - p[2]) / 0.005))
        prof_n[slab] = prof_n.get(slab, 0) + 1
        prof_hits[slab] = prof_hits.get(slab, 0) + hit
        if lo[2] < p[2] < hi[2]:
            n_core += 1
            n_in += hit
    phi = n_in / n_core
    se = math.sqrt(phi * (1 - phi) / n_core)
    profile = {f"{-5 * (k + 1)}..{-5 * k} mm": round(prof_hits[k] / prof_n[k], 4) for k in sorted(prof_n)}
    top10 = (prof_hits.get(0, 0) + prof_hits.get(1, 0)) / (prof_n.get(0, 0) + prof_n.get(1, 0))
    top20 = sum(prof_hits.get(k, 0) for k in range(4)) / sum(prof_n.get(k, 0) for k in range(4))
    # contacts between spheres of different bodies
    pairs = set()
    overlaps = []
    for (ci, cj, ck), idxs in cells.items():
        for di in (-1, 0, 1):
            for dj in (-1, 0, 1):
                for dk in (-1, 0, 1):
                    for a in idxs:
                        for b in cells.get((ci + di, cj + dj, ck + dk), ()):
                            if b <= a:
                                continue
                            sa, sb = spheres[a], spheres[b]
                            if sa[4] == sb[4]:
                                continue
                            dd = math.sqrt((sa[0] - sb[0]) ** 2 + (sa[1] - sb[1]) ** 2 + (sa[2] - sb[2]) ** 2)
                            if dd < sa[3] + sb[3]:
                                pairs.add((min(sa[4], sb[4]), max(sa[4], sb[4])))
                                overlaps.append((sa[3] + sb[3] - dd) / (sa[3] + sb[3]))
    com = {k: (sum(s[0] for s in m) / len(m), sum(s[1] for s in m) / len(m), sum(s[2] for s in m) / len(m))
           for k, m in bodies.items()}
    incore = {k for k, c in com.items() if all(lo[q] < c[q] < hi[q] for q in range(3))}
    zc = {k: 0 for k in incore}
    for a, b in pairs:
        if a in zc:
            zc[a] += 1
        if b in zc:
            zc[b] += 1
    Z = sum(zc.values()) / max(1, len(zc))
    # strip orientation: |n_z| of the long axis (isotropic 0.5)
    nz = []
    for k, m in bodies.items():
        if len(m) == 3 and k in incore:
            ms = sorted(m, key=lambda s: s[0])
            a, c = m[0], m[2]
            v = [c[0] - a[0], c[1] - a[1], c[2] - a[2]]
            nz.append(abs(v[2]) / math.sqrt(sum(q * q for q in v)))
    counts = {1: 0, 3: 0, 4: 0}
    for m in bodies.values():
        counts[len(m)] = counts.get(len(m), 0) + 1
    res = dict(label=label, bodies=len(bodies), spheres=len(spheres), shapes=counts, mass_kg=mass,
               d_mean_m=dmean, free_surface_m=surf, bulk_density=mass / (LX * LY * surf),
               core_packing=phi, core_packing_se=se, packing_top10mm=top10, packing_top20mm=top20, profile=profile, core_bodies=len(incore), coordination=Z,
               mean_overlap_rel=sum(overlaps) / max(1, len(overlaps)), contacts_body_pairs=len(pairs),
               contacts_sphere_pairs=len(overlaps), strip_nz=sum(nz) / max(1, len(nz)))
    return res


def sub(a, b):
    return [a[0] - b[0], a[1] - b[1], a[2] - b[2]]


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def norm(a):
    n = math.sqrt(sum(q * q for q in a))
    return [q / n for q in a]


def frame(u, v):
    e1 = norm(u)
    e3 = norm(cross(u, v))
    e2 = cross(e3, e1)
    return [e1, e2, e3]  # rows


def rot_to_quat(R):
    tr = R[0][0] + R[1][1] + R[2][2]
    if tr > 0:
        s = math.sqrt(tr + 1) * 2
        return (0.25 * s, (R[2][1] - R[1][2]) / s, (R[0][2] - R[2][0]) / s, (R[1][0] - R[0][1]) / s)
    if R[0][0] > R[1][1] and R[0][0] > R[2][2]:
        s = math.sqrt(1 + R[0][0] - R[1][1] - R[2][2]) * 2
        return ((R[2][1] - R[1][2]) / s, 0.25 * s, (R[0][1] + R[1][0]) / s, (R[0][2] + R[2][0]) / s)
    if R[1][1] > R[2][2]:
        s = math.sqrt(1 + R[1][1] - R[0][0] - R[2][2]) * 2
        return ((R[0][2] - R[2][0]) / s, (R[0][1] + R[1][0]) / s, 0.25 * s, (R[1][2] + R[2][1]) / s)
    s = math.sqrt(1 + R[2][2] - R[0][0] - R[1][1]) * 2
    return ((R[1][0] - R[0][1]) / s, (R[0][2] + R[2][0]) / s, (R[1][2] + R[2][1]) / s, 0.25 * s)


def convert(run, out):
    tmpl = templates_from_deck(run + '/in.terrafit')
    facts = dict(l.split(' ', 1) for l in open(run + '/facts.txt').read().split('\n') if ' ' in l)
    bodies = group(read_lig(run))
    rows = []
    worst = 0.0
    for k, m in bodies.items():
        if len(m) == 1:
            x, y, z, r, _ = m[0]
            rows.append([0, 2 * r, x, y, z, 1.0, 0.0, 0.0, 0.0])
            continue
        t = tmpl[len(m)]
        d = m[0][3] / t[0][3]
        c = [sum(s[q] for s in m) / len(m) for q in range(3)]
        tc = [sum(s[q] for s in t) / len(t) for q in range(3)]  # template member centroid (0 by symmetry)
        best = None
        for perm in itertools.permutations(range(len(m))):
            W = [sub(m[p][:3], c) for p in perm]
            T = [[(t[i][q] - tc[q]) * d for q in range(3)] for i in range(len(t))]
            if len(m) == 3:
                # strip: axisymmetric about its long axis (x); any perpendicular completes the frame
                u_t, u_w = sub(T[2], T[0]), sub(W[2], W[0])
                aux_t = [0, 0, 1.0]
                aux_w = [0, 0, 1.0] if abs(norm(u_w)[2]) < 0.9 else [1.0, 0, 0]
                Ft, Fw = frame(u_t, cross(aux_t, u_t)), frame(u_w, cross(aux_w, u_w))
            else:
                Ft, Fw = frame(sub(T[1], T[0]), sub(T[2], T[0])), frame(sub(W[1], W[0]), sub(W[2], W[0]))
            R = [[sum(Fw[k2][i] * Ft[k2][j] for k2 in range(3)) for j in range(3)] for i in range(3)]
            res = 0.0
            for i in range(len(t)):
                p = [sum(R[a][b] * T[i][b] for b in range(3)) for a in range(3)]
                res = max(res, math.sqrt(sum((p[q] - W[i][q]) ** 2 for q in range(3))))
            if best is None or res < best[0]:
                best = (res, R)
            if res < 1e-9:
                break
        res, R = best
        worst = max(worst, res / d)
        q = rot_to_quat(R)
        com = [c[a] - sum(R[a][b] * tc[b] * d for b in range(3)) for a in range(3)]
        rows.append([1 if len(m) == 3 else 2, d, com[0], com[1], com[2], q[0], q[1], q[2], q[3]])
    j = {"format": "terrafit-dem-bed", "version": 1, "box_x_m": LX, "box_y_m": LY,
         "free_surface_z_m": float(facts['free_surface_z_m']), "packing_fraction": 0.0, "compacted": False,
         "sand": "quartz-sand-3", "shape_mix": "irregular", "size_scale": 3.2, "seed": 0, "steps": 0,
         "bodies": rows, "bodies_columns": ["shape", "diameter_m", "x_m", "y_m", "z_m", "qw", "qx", "qy", "qz"]}
    json.dump(j, open(out, 'w'))
    print(f"{len(rows)} bodies written to {out}; worst member misfit {worst:.2e} d; free surface {facts['free_surface_z_m']}")


def add_dump(run):
    p = run + '/in.terrafit'
    t = open(p).read()
    key = 'run             ${nint}\n'
    assert t.count(key) == 1, 'not a terrafit LIGGGHTS deck'
    # "first yes": the dump is written at the run's setup (the step is not a multiple of its interval)
    t = t.replace(key, 'dump            dbed all custom 100000000 bed.dump id mol type x y z radius\n'
                  'dump_modify     dbed sort id first yes\n' + key)
    open(p, 'w').write(t)


if __name__ == '__main__':
    if sys.argv[1] == 'add-dump':
        add_dump(sys.argv[2])
    elif sys.argv[1] == 'stats' and sys.argv[2] == 'lig':
        run = sys.argv[3]
        print(json.dumps(stats(read_lig(run), templates_from_deck(run + '/in.terrafit'), run)))
    elif sys.argv[1] == 'stats' and sys.argv[2] == 'vtp':
        print(json.dumps(stats(read_vtp(sys.argv[3]), templates_from_deck(sys.argv[4]), sys.argv[3])))
    elif sys.argv[1] == 'convert':
        convert(sys.argv[2], sys.argv[3])
