#!/usr/bin/python3
"""terrafit's full-statistics fit against scipy.optimize.curve_fit (and lmfit Model.fit if importable), in ONE run.

The curve is bench_fit's make_curve(1) (500 points of P = 2.4921e5 Z^1.09116 with 2 % + 20 Pa noise), written by
`bench_fit --write-curve=PATH` with 17 significant digits, so every solver fits the same doubles from the same
start (the log-log line terrafit uses). Parameters are compared to 1e-9 relative to terrafit's general Ceres path.
scipy and lmfit run with tight tolerances (ftol = xtol = gtol = 1e-15) so that they reach that agreement; timing
includes the covariance (curve_fit returns it; lmfit computes it with its full statistics report).
Rounds are interleaved: in each round scipy, lmfit, then the Google Benchmark binary
(BM_FitFullStatistics = fit_model, what `terrafit fit` calls). Every round is printed, then medians and ratios.

(Debian python3: scipy and lmfit are the python3-scipy / python3-lmfit packages scripts/bootstrap installs.)
usage: tools/bench/fit_vs_scipy.py [--bench build/bench/bench_fit] [--rounds 5]
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
import timeit

import numpy as np


def rel(a, b):
    return abs(a - b) / max(abs(a), abs(b))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bench", default="build/bench/bench_fit")
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--min-time", default="0.5", help="Google Benchmark --benchmark_min_time per round [s]")
    a = ap.parse_args()
    try:
        from scipy.optimize import curve_fit
    except ImportError:
        sys.exit("fit_vs_scipy: scipy is not installed (apt-get install python3-scipy; scripts/bootstrap does)")
    try:
        import lmfit
    except ImportError:
        lmfit = None

    with tempfile.TemporaryDirectory() as tmp:
        csv = os.path.join(tmp, "curve500.csv")
        info = json.loads(subprocess.run([a.bench, "--write-curve=" + csv], check=True, capture_output=True,
                                         text=True).stdout)
        data = np.loadtxt(csv, delimiter=",", skiprows=1)
    z, p = data[:, 0].copy(), data[:, 1].copy()
    p0 = [info["K0"], info["n0"]]
    lz = np.log(z)

    def model(zz, K, n):
        return K * np.exp(n * np.log(zz))

    tight = dict(ftol=1e-15, xtol=1e-15, gtol=1e-15)

    def jac(zz, K, n):
        e = np.exp(n * np.log(zz))
        return np.column_stack((e, K * e * np.log(zz)))

    def run_scipy():  # what a user writes: finite-difference Jacobian
        return curve_fit(model, z, p, p0=p0, method="lm", **tight)

    def run_scipy_jac():  # with the analytic Jacobian, as terrafit has
        return curve_fit(model, z, p, p0=p0, method="lm", jac=jac, **tight)

    popt_fd, _ = run_scipy()
    popt, pcov = run_scipy_jac()
    g = info["general"]
    f = info["fast"]
    print(f"curve: 500 points, start K0 = {p0[0]:.10g}, n0 = {p0[1]:.10g}")
    print(f"terrafit general : K = {g['K']:.15g}  n = {g['n']:.15g}  SE {g['se_K']:.6g}, {g['se_n']:.6g}  ({g['method']})")
    print(f"terrafit fit_model: K = {f['K']:.15g}  n = {f['n']:.15g}  SE {f['se_K']:.6g}, {f['se_n']:.6g}  ({f['method']})")
    print(f"scipy curve_fit (finite-difference Jacobian): K = {popt_fd[0]:.15g}  n = {popt_fd[1]:.15g}")
    print(f"scipy curve_fit (analytic jac): K = {popt[0]:.15g}  n = {popt[1]:.15g}  SE {np.sqrt(pcov[0, 0]):.6g}, "
          f"{np.sqrt(pcov[1, 1]):.6g}")
    checks = {
        "fit_model K vs general": rel(f["K"], g["K"]), "fit_model n vs general": rel(f["n"], g["n"]),
        "scipy(jac) K vs general": rel(popt[0], g["K"]), "scipy(jac) n vs general": rel(popt[1], g["n"]),
        "scipy(fd) K vs general": rel(popt_fd[0], g["K"]), "scipy(fd) n vs general": rel(popt_fd[1], g["n"]),
        "scipy SE(K) vs general": rel(np.sqrt(pcov[0, 0]), g["se_K"]),
        "scipy SE(n) vs general": rel(np.sqrt(pcov[1, 1]), g["se_n"]),
        "scipy cov(K,n) vs general": rel(pcov[0, 1], g["cov_Kn"]),
    }
    lm_model = None
    if lmfit is not None:
        lm_model = lmfit.Model(lambda zz, K, n: K * np.exp(n * np.log(zz)))
        lm_params = lm_model.make_params(K=p0[0], n=p0[1])

        def run_lmfit():
            return lm_model.fit(p, lm_params, zz=z, fit_kws=tight)

        r = run_lmfit()
        checks["lmfit K vs general"] = rel(r.params["K"].value, g["K"])
        checks["lmfit n vs general"] = rel(r.params["n"].value, g["n"])
        print(f"lmfit Model.fit  : K = {r.params['K'].value:.15g}  n = {r.params['n'].value:.15g}  "
              f"SE {r.params['K'].stderr:.6g}, {r.params['n'].stderr:.6g}")
    else:
        print("lmfit: not importable, skipped")
    # terrafit's two paths must agree to 1e-9; the Python solvers' own stopping rules are reported as they are
    # (MINPACK stops on its relative-reduction rules, ~1e-9 from the optimum on this curve).
    ok = True
    for k, v in checks.items():
        flag = "ok (<= 1e-9)" if v <= 1e-9 else ("within 1e-8" if v <= 1e-8 else "DIFFERS (> 1e-8)")
        if k.startswith("fit_model") and v > 1e-9:
            ok = False
        print(f"  {k:28s} relative difference {v:.2e}  {flag}")

    rows = []
    for rnd in range(1, a.rounds + 1):
        n_sp = 200
        t_sp = timeit.timeit(run_scipy, number=n_sp) / n_sp * 1e6
        t_spj = timeit.timeit(run_scipy_jac, number=n_sp) / n_sp * 1e6
        t_sp_cpu = timeit.Timer(run_scipy, timer=time.process_time).timeit(number=n_sp) / n_sp * 1e6
        t_lm = float("nan")
        if lm_model is not None:
            n_lm = 20
            t_lm = timeit.timeit(run_lmfit, number=n_lm) / n_lm * 1e6
        out = subprocess.run([a.bench, "--benchmark_filter=^BM_FitFullStatistics$|^BM_FitFast$",
                              "--benchmark_format=json", "--benchmark_min_time=" + a.min_time],
                             check=True, capture_output=True, text=True).stdout
        bm = {b["name"]: b for b in json.loads(out)["benchmarks"]}
        t_tf = bm["BM_FitFullStatistics"]["real_time"]
        t_tf_cpu = bm["BM_FitFullStatistics"]["cpu_time"]
        t_fast = bm["BM_FitFast"]["real_time"]
        rows.append((t_sp, t_lm, t_tf, t_tf_cpu, t_fast, t_spj, t_sp_cpu))
        print(f"round {rnd}: scipy curve_fit {t_sp:8.1f} us (cpu {t_sp_cpu:7.1f}; analytic jac {t_spj:7.1f}) | lmfit {t_lm:8.1f} us | terrafit fit_model "
              f"{t_tf:6.2f} us (cpu {t_tf_cpu:6.2f}) | BM_FitFast {t_fast:6.2f} us | scipy/terrafit "
              f"{t_sp / t_tf:5.1f}x (cpu/cpu {t_sp_cpu / t_tf_cpu:5.1f}x, jac {t_spj / t_tf:5.1f}x) | lmfit/terrafit {t_lm / t_tf:6.1f}x", flush=True)
    med = [statistics.median(c) for c in zip(*rows)]
    print(f"median of {a.rounds} rounds: scipy {med[0]:.1f} us (analytic jac {med[5]:.1f} us), lmfit {med[1]:.1f} us, terrafit fit_model "
          f"{med[2]:.2f} us (cpu {med[3]:.2f}; scipy cpu {med[6]:.1f}), BM_FitFast {med[4]:.2f} us")
    ratios = [r[0] / r[2] for r in rows]
    print(f"scipy/terrafit per round: {', '.join(f'{x:.1f}' for x in ratios)}; median {statistics.median(ratios):.1f}x"
          f" (target >= 5x); terrafit <= 25 us: {'met' if med[2] <= 25 else 'NOT met'} (median {med[2]:.2f} us)")
    print(f"scipy(analytic jac)/terrafit median {statistics.median([r[5] / r[2] for r in rows]):.1f}x; "
          f"scipy/terrafit CPU time / CPU time median {statistics.median([r[6] / r[3] for r in rows]):.1f}x")
    if lm_model is not None:
        print(f"lmfit/terrafit median {statistics.median([r[1] / r[2] for r in rows]):.1f}x")
    print(f"load average at the end: {os.getloadavg()}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
