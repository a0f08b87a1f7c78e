// Calibration benchmarks (docs/performance.md, section "Calibration"): one 500-point P = K Z^n fit
//   BM_FitFast           ceres::TinySolver, analytic Jacobian, ln Z precomputed, log-log start  (target <= 20 us)
//   BM_FitReferenceCeres the straightforward Ceres set-up: one AutoDiff residual block per point, default options
//                        (the issue measured 588 us for it; scipy curve_fit 156 us, lmfit 1.33 ms)
//   BM_FitFullStatistics fit_model(kPressureSinkage): exactly what `terrafit fit --model pressure-sinkage` calls,
//                        full statistics (covariance, SE, t-CI, correlations, R^2, AICc, BIC, DW, runs test);
//                        takes the power-law fast path (target <= 25 us)
//   BM_FitFullStatisticsGeneral  the same with allow_fast_path = false: the general Ceres path
//   BM_FitFullStatisticsUsableBand  fit_model + usable() (Spearman test) + the 95 % band at 50 depths
//   BM_BatchFast/threads throughput of fit_power_law_batch (target >= 100,000 fits/s with 2 threads)
//   BM_BatchFullStatistics/threads  fit_pressure_sinkage_batch (target >= 150,000 fits/s with 2 threads)
//   BM_FitRevisedZtAuto  fit_revised with --zt auto, 240 points (target <= 1 ms); ...General: without the
//                        closed-form profile nodes (every node through the general engine)
// The ratio reference / fast is printed as a counter of BM_FitReferenceCeres.
// `bench_fit --write-curve=PATH` writes make_curve(1) as a CSV (depth_m,pressure_Pa, %.17g) and prints, as
// one JSON line, the start values and fit_model's estimates by both paths (tools/bench/fit_vs_scipy.py).
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>

#include "terrafit/calibration/fit.h"
#include "terrafit/calibration/power_fit.h"
#include "terrafit/geometry/foot.h"
#include "terrafit/models/models.h"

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

terrafit::Curve as_curve(const Curve500& c) {
  terrafit::Curve cv;
  cv.depth_m = c.z;
  cv.pressure_Pa = c.p;
  return cv;
}

const terrafit::geometry::Foot& circular_foot() {
  static const terrafit::geometry::Foot foot = terrafit::geometry::Foot::paper(terrafit::geometry::FootShape::kCircular);
  return foot;
}

void full_statistics(benchmark::State& state, bool fast) {
  const terrafit::Curve cv = as_curve(make_curve(1));
  tc::ModelOptions mo;
  mo.fit.allow_fast_path = fast;
  tc::FitResult f;
  for (auto _ : state) {
    f = tc::fit_model(terrafit::models::ModelKind::kPressureSinkage, cv, circular_foot(), mo);
    benchmark::DoNotOptimize(f.statistics.chi2);
  }
  state.counters["K"] = f.value("K");
  state.counters["n"] = f.value("n");
  state.counters["fast_path"] = f.statistics.fast_path ? 1 : 0;
  state.SetItemsProcessed(state.iterations());
}
void BM_FitFullStatistics(benchmark::State& state) { full_statistics(state, true); }
BENCHMARK(BM_FitFullStatistics)->Unit(benchmark::kMicrosecond);
void BM_FitFullStatisticsGeneral(benchmark::State& state) { full_statistics(state, false); }
BENCHMARK(BM_FitFullStatisticsGeneral)->Unit(benchmark::kMicrosecond);

void BM_FitFullStatisticsUsableBand(benchmark::State& state) {
  const terrafit::Curve cv = as_curve(make_curve(1));
  std::vector<double> zq;
  for (int i = 1; i <= 50; ++i) zq.push_back(0.06 * i / 50);
  for (auto _ : state) {
    const tc::FitResult f = tc::fit_model(terrafit::models::ModelKind::kPressureSinkage, cv, circular_foot());
    const bool usable = f.usable();
    const tc::Band b = tc::confidence_band(f, zq);
    benchmark::DoNotOptimize(usable);
    benchmark::DoNotOptimize(b.high.data());
  }
}
BENCHMARK(BM_FitFullStatisticsUsableBand)->Unit(benchmark::kMicrosecond);

// The revised model with --zt auto on the hemispherical foot: 240 points of Table 6's law with a breakpoint at
// 30 mm, 1 % + 0.05 N noise (the curve of test RevisedAutoZtLocatesTheBreakpoint), the area law given.
// `fast` = false forbids the closed-form profile nodes (every node through the general engine, as before).
void revised_auto(benchmark::State& state, bool fast) {
  const double K = 1.4e5, n = 0.9, a = 0.0737, b = 0.733, zt = 0.030;
  std::mt19937 rng(5);
  std::normal_distribution<double> nd(0.0, 1.0);
  terrafit::Curve cv;
  for (int i = 1; i <= 240; ++i) {
    const double z = 0.06 * i / 240, f = terrafit::models::revised_force(z, K, n, a, b, zt);
    cv.depth_m.push_back(z);
    cv.force_N.push_back(f + (0.01 * f + 0.05) * nd(rng));
  }
  static const terrafit::geometry::Foot foot =
      terrafit::geometry::Foot::paper(terrafit::geometry::FootShape::kHemispherical);
  tc::ModelOptions mo;
  mo.zt_mode = tc::ZtMode::kAuto;
  mo.area_a = a;
  mo.area_b = b;
  mo.fit.allow_fast_path = fast;
  tc::FitResult f;
  for (auto _ : state) {
    f = tc::fit_revised(cv, foot, mo);
    benchmark::DoNotOptimize(f.statistics.chi2);
  }
  state.counters["Z_t_mm"] = 1e3 * f.value("Z_t");
  state.counters["n"] = f.value("n");
}
// The area law A = a Z^b fitted to the hemispherical foot's exact A(Z) at 200 depths (Table 5's analogue), with
// every statistic: the power-law fast path against the general Ceres path (`fast` = false), same result to 1e-9
// (test AreaLawFitsEqualTheGeneralPath...).
void area_law(benchmark::State& state, bool fast) {
  static const terrafit::geometry::Foot foot =
      terrafit::geometry::Foot::paper(terrafit::geometry::FootShape::kHemispherical);
  tc::ModelOptions mo;
  mo.fit.allow_fast_path = fast;
  tc::FitResult f;
  for (auto _ : state) {
    f = tc::fit_area_law(foot, 200, mo);
    benchmark::DoNotOptimize(f.statistics.chi2);
  }
  state.counters["b"] = f.value("b");
}
void BM_FitAreaLaw(benchmark::State& state) { area_law(state, true); }
BENCHMARK(BM_FitAreaLaw)->Unit(benchmark::kMicrosecond);
void BM_FitAreaLawGeneral(benchmark::State& state) { area_law(state, false); }
BENCHMARK(BM_FitAreaLawGeneral)->Unit(benchmark::kMicrosecond);

void BM_FitRevisedZtAuto(benchmark::State& state) { revised_auto(state, true); }
BENCHMARK(BM_FitRevisedZtAuto)->Unit(benchmark::kMillisecond);
void BM_FitRevisedZtAutoGeneral(benchmark::State& state) { revised_auto(state, false); }
BENCHMARK(BM_FitRevisedZtAutoGeneral)->Unit(benchmark::kMillisecond);

void BM_BatchFullStatistics(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  const int curves = 4000;
  std::vector<terrafit::Curve> distinct;
  for (int i = 0; i < 64; ++i) distinct.push_back(as_curve(make_curve(100u + static_cast<unsigned>(i))));
  std::vector<terrafit::Curve> all;
  for (int i = 0; i < curves; ++i) all.push_back(distinct[static_cast<std::size_t>(i % 64)]);
  long fast = 0;
  for (auto _ : state) {
    auto out = tc::fit_pressure_sinkage_batch(all, circular_foot(), {}, threads);
    benchmark::DoNotOptimize(out.data());
    fast = 0;
    for (const auto& f : out) fast += f.statistics.fast_path ? 1 : 0;
  }
  state.SetItemsProcessed(state.iterations() * curves);
  state.counters["fits_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * curves, benchmark::Counter::kIsRate);
  state.counters["fast_path_share"] = static_cast<double>(fast) / curves;
}
BENCHMARK(BM_BatchFullStatistics)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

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

// --write-curve=PATH: the curve and fit_model's estimates for tools/bench/fit_vs_scipy.py.
int write_curve(const char* path) {
  const Curve500 c = make_curve(1);
  std::FILE* out = std::fopen(path, "w");
  if (!out) {
    std::fprintf(stderr, "bench_fit: cannot write %s\n", path);
    return 2;
  }
  std::fprintf(out, "depth_m,pressure_Pa\n");
  for (std::size_t i = 0; i < c.z.size(); ++i) std::fprintf(out, "%.17g,%.17g\n", c.z[i], c.p[i]);
  std::fclose(out);
  const auto [K0, n0] = tc::guess_power_law(c.z, c.p);
  const terrafit::Curve cv = as_curve(c);
  tc::ModelOptions general;
  general.fit.allow_fast_path = false;
  const tc::FitResult f = tc::fit_model(terrafit::models::ModelKind::kPressureSinkage, cv, circular_foot());
  const tc::FitResult g = tc::fit_model(terrafit::models::ModelKind::kPressureSinkage, cv, circular_foot(), general);
  auto fit_json = [](const tc::FitResult& r) {
    char buf[1024];
    std::snprintf(buf, sizeof buf,
                  "{\"K\": %.17g, \"n\": %.17g, \"se_K\": %.17g, \"se_n\": %.17g, \"cov_Kn\": %.17g, "
                  "\"method\": \"%s\", \"message\": \"%s\", \"iterations\": %d}",
                  r.value("K"), r.value("n"), r.param("K").stderr_, r.param("n").stderr_, r.covariance(0, 1),
                  r.statistics.method.c_str(), r.statistics.message.c_str(), r.statistics.iterations);
    return std::string(buf);
  };
  std::printf("{\"K0\": %.17g, \"n0\": %.17g, \"fast\": %s, \"general\": %s}\n", K0, n0, fit_json(f).c_str(),
              fit_json(g).c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i)
    if (std::strncmp(argv[i], "--write-curve=", 14) == 0) return write_curve(argv[i] + 14);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
