// Query throughput of the Predictor (docs/predict.md reports the numbers). Each iteration answers one query
// from a pre-generated pool of 4096 loads (or depths) spread over both pieces of the revised model, so the
// branch predictor cannot learn a single path. items_per_second = queries per second on one core.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "terrafit/predict.h"

namespace {

using terrafit::predict::ModelParameters;
using terrafit::predict::Predictor;

// Han et al. 2020: hemispherical foot, quartz sand 2 (Table 4 K, n; Table 5 a, b; Zt = 35 mm), with a
// covariance so that the interval is computed too.
ModelParameters revised() {
  ModelParameters p;
  p.model = terrafit::models::ModelKind::kRevised;
  p.foot = terrafit::geometry::Foot::paper(terrafit::geometry::FootShape::kHemispherical);
  p.K = 0.13966e6;
  p.n = 0.90701;
  p.a = 0.1125;
  p.b = 0.8409;
  p.zt_m = 0.035;
  p.covariance.assign(25, 0.0);
  p.covariance[0] = 4e6;
  p.covariance[6] = 1e-4;
  p.covariance[1] = p.covariance[5] = -0.9 * 2e3 * 1e-2;
  p.dof = 200;
  p.depth_min_m = 0.0005;
  p.depth_max_m = 0.06;
  return p;
}

ModelParameters exact_area() {
  ModelParameters p;
  p.model = terrafit::models::ModelKind::kPressureSinkage;
  p.foot = terrafit::geometry::Foot::paper(terrafit::geometry::FootShape::kHemispherical);
  p.K = 0.13966e6;
  p.n = 0.90701;
  p.covariance = {4e6, -18.0, -18.0, 1e-4};
  p.dof = 200;
  return p;
}

std::vector<double> pool(double lo, double hi) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(lo, hi);
  std::vector<double> v(4096);
  for (double& x : v) x = u(rng);
  return v;
}

void BM_RevisedDepthForLoad(benchmark::State& state) {
  const Predictor p(revised());
  const auto loads = pool(0.5, 150.0);  // breakpoint load ~45 N: both pieces
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(p.depth_for_load(loads[i++ & 4095]));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_RevisedDepthForLoad);

void BM_RevisedDepthValueOnly(benchmark::State& state) {
  const Predictor p(revised());
  const auto loads = pool(0.5, 150.0);
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(p.depth_m(loads[i++ & 4095]));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_RevisedDepthValueOnly);

void BM_RevisedDepthForLoadBatch(benchmark::State& state) {
  const Predictor p(revised());
  const auto loads = pool(0.5, 150.0);
  std::vector<terrafit::predict::Prediction> out(loads.size());
  for (auto _ : state) {
    p.depth_for_load(loads, out);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(loads.size()));
}
BENCHMARK(BM_RevisedDepthForLoadBatch);

void BM_RevisedLoadAtDepth(benchmark::State& state) {
  const Predictor p(revised());
  const auto depths = pool(0.001, 0.06);
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(p.load_at_depth(depths[i++ & 4095]));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_RevisedLoadAtDepth);

void BM_RevisedStiffness(benchmark::State& state) {
  const Predictor p(revised());
  const auto depths = pool(0.001, 0.06);
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(p.stiffness(depths[i++ & 4095]));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_RevisedStiffness);

// Pressure-sinkage on the exact hemispherical cross-section: safeguarded Newton below the foot thickness.
void BM_ExactAreaDepthForLoad(benchmark::State& state) {
  const Predictor p(exact_area());
  const auto loads = pool(0.5, 150.0);
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(p.depth_for_load(loads[i++ & 4095]));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_ExactAreaDepthForLoad);

}  // namespace

BENCHMARK_MAIN();
