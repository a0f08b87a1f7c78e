// Calibration benchmarks (docs/performance.md, section "Calibration"): one 500-point P = K Z^n fit
//   BM_FitFast           ceres::TinySolver, analytic Jacobian, ln Z precomputed, log-log start  (target <= 20 us)
//   BM_FitReferenceCeres the straightforward Ceres set-up: one AutoDiff residual block per point, default options
//                        (the issue measured 588 us for it; scipy curve_fit 156 us, lmfit 1.33 ms)
//   BM_FitFullStatistics fit_generic with the full statistics (covariance, CI, tests): the `terrafit fit` path
//   BM_BatchFast/threads throughput of fit_power_law_batch (target >= 100,000 fits/s with 2 threads)
// The ratio reference / fast is printed as a counter of BM_FitReferenceCeres.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <random>

#include "terrafit/calibration/fit.h"
#include "terrafit/calibration/power_fit.h"

namespace tc = terrafit::calibration;

namespace {

struct Curve500 {
  std::vector<double> z, p;
};

// P = 2.5e5 Z^1.09 (circular foot, sand 2 of Table 4) with 2 % + 20 Pa noise, Z = 0.12 .. 60 mm.
Curve500 make_curve(unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> nd(0.0, 1.0);
  Curve500 c;
  for (int i = 1; i <= 500; ++i) {
    const double z = 0.06 * i / 500.0, p = 2.4921e5 * std::pow(z, 1.09116);
    c.z.push_back(z);
    c.p.push_back(p * (1.0 + 0.02 * nd(rng)) + 20.0 * nd(rng));
  }
  return c;
}

double g_fast_ns = 0.0;

void BM_FitFast(benchmark::State& state) {
  const Curve500 c = make_curve(1);
  tc::PowerLawWorkspace ws;
  tc::PowerLawFit f;
  for (auto _ : state) {
    f = tc::fit_power_law_fast(c.z.data(), c.p.data(), c.z.size(), ws);
    benchmark::DoNotOptimize(f);
  }
  state.counters["iterations_lm"] = f.iterations;
  state.counters["K"] = f.K;
  state.counters["n"] = f.n;
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_FitFast)->Unit(benchmark::kMicrosecond);

void BM_FitReferenceCeres(benchmark::State& state) {
  const Curve500 c = make_curve(1);
  // Time the fast path here too, so the ratio is measured under the same conditions.
  {
    tc::PowerLawWorkspace ws;
    const auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < 2000; ++i) benchmark::DoNotOptimize(tc::fit_power_law_fast(c.z.data(), c.p.data(), 500, ws));
    g_fast_ns = std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count() / 2000;
  }
  tc::PowerLawFit f;
  const auto t0 = std::chrono::steady_clock::now();
  long n = 0;
  for (auto _ : state) {
    f = tc::fit_power_law_reference(c.z, c.p);
    benchmark::DoNotOptimize(f);
    ++n;
  }
  const double ref_ns = std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count() / n;
  state.counters["ratio_ref_over_fast"] = ref_ns / g_fast_ns;
  state.counters["K"] = f.K;
  state.counters["n"] = f.n;
}
BENCHMARK(BM_FitReferenceCeres)->Unit(benchmark::kMicrosecond);

void BM_FitFullStatistics(benchmark::State& state) {
  const Curve500 c = make_curve(1);
  tc::DataSet d;
  d.x = c.z;
  d.y = c.p;
  auto value = [](double z, int, const double* p) { return p[0] * std::exp(p[1] * std::log(z)); };
  auto grad = [](double z, int, const double* p, double* g) {
    const double lz = std::log(z), zn = std::exp(p[1] * lz);
    g[0] = zn;
    g[1] = p[0] * zn * lz;
  };
  for (auto _ : state) {
    const auto [K0, n0] = tc::guess_power_law(d.x, d.y);
    tc::Parameter K, n;
    K.name = "K";
    K.value = K0;
    K.min = 0;
    n.name = "n";
    n.value = n0;
    const tc::FitResult f = tc::fit_generic("pressure-sinkage", {K, n}, d, value, grad, {});
    benchmark::DoNotOptimize(f.statistics.chi2);
  }
}
BENCHMARK(BM_FitFullStatistics)->Unit(benchmark::kMicrosecond);

void BM_BatchFast(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  const int curves = 20000;
  std::vector<std::vector<double>> z, p;
  for (int i = 0; i < 64; ++i) {
    const Curve500 c = make_curve(100u + static_cast<unsigned>(i));
    z.push_back(c.z);
    p.push_back(c.p);
  }
  std::vector<std::vector<double>> zz, pp;
  for (int i = 0; i < curves; ++i) {
    zz.push_back(z[static_cast<std::size_t>(i % 64)]);
    pp.push_back(p[static_cast<std::size_t>(i % 64)]);
  }
  for (auto _ : state) {
    auto out = tc::fit_power_law_batch(zz, pp, threads);
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(state.iterations() * curves);
  state.counters["fits_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * curves, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_BatchFast)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
