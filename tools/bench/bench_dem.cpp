// DEM throughput (particle-timesteps per second) on the reference intrusion scenario of
// tools/bench/liggghts/reference.json: about 10,000 spheres, quarter-scale circular foot, intrusion phase,
// with 1 and 2 OpenMP threads. The prepared bed is cached (TERRAFIT_BENCH_BED or /tmp/terrafit_bench_bed.bin)
// so that only the intrusion is timed. Compare with LIGGGHTS: tools/bench/dem-vs-liggghts (docs/dem.md).
//   bench_dem [--spheres=N] [benchmark flags]
// --spheres=N adds BM_DemSize: the reference bed tiled kx x ky times side by side (kx ky ~ N / 10,000; the
// tiles' spheres stand off their former walls, so the seams hold no overlap), the foot above its centre,
// timing cost per particle-timestep against system size (docs/dem.md, "Throughput").
// Thread counts: "threads" is the requested count; the running count is pinned to it (no contention
// fallback) so that the numbers measure the parallel code, and "running" reports it.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>

#include "terrafit/dem/bed.h"
#include "terrafit/dem/scenario.h"

namespace {
using namespace terrafit::dem;

Scenario reference() {
  const char* src = std::getenv("TERRAFIT_SOURCE_DIR");
  std::filesystem::path p = std::filesystem::path(src ? src : ".") / "tools/bench/liggghts/reference.json";
  if (!std::filesystem::exists(p)) p = std::filesystem::path(__FILE__).parent_path() / "liggghts/reference.json";
  return load_scenario(p.string());
}

const PreparedBed& bed() {
  static PreparedBed b = [] {
    const char* env = std::getenv("TERRAFIT_BENCH_BED");
    const std::string path = env ? env : "/tmp/terrafit_bench_bed.bin";
    if (std::filesystem::exists(path)) return load_bed(path);
    std::cerr << "bench_dem: preparing the reference bed (cached in " << path << ") ...\n";
    PreparedBed fresh = prepare_bed(reference());
    save_bed(path, fresh, BedFileFormat::kBinary);
    return fresh;
  }();
  return b;
}

void BM_DemIntrusion(benchmark::State& state) {
  const Scenario s = reference();
  const PreparedBed& b = bed();
  const int threads = static_cast<int>(state.range(0));
  System sys(system_options(s, choose_time_step(s), threads));
  load_into(sys, b.bodies, b.box_x_m, b.box_y_m);
  sys.sort_spatially();
  sys.set_running_threads(threads);
  const terrafit::geometry::Foot foot = terrafit::geometry::Foot::paper(s.intrusion.foot, s.intrusion.foot_scale);
  Walls& w = sys.walls();
  w.foot_on = true;
  w.foot = foot;
  // Start just above the free surface, as the intrusion run does, and warm up until the foot is 1 mm deep,
  // so that every timed step is a typical intrusion step (a foot started inside the bed would launch grains
  // and time an unrepresentative burst of neighbour rebuilds).
  w.foot_origin = Vec3(0.5 * b.box_x_m, 0.5 * b.box_y_m, b.free_surface_z_m + s.intrusion.start_gap_m);
  w.foot_vz = -s.intrusion.speed_m_per_s;
  while (w.foot_origin.z() > b.free_surface_z_m - 0.001) sys.step();
  const std::size_t steps_per_iter = 200;
  const std::size_t rebuilds0 = sys.neighbour_rebuilds();
  for (auto _ : state) sys.run(steps_per_iter);
  state.counters["steps_per_rebuild"] =
      static_cast<double>(steps_per_iter * state.iterations()) /
      static_cast<double>(std::max<std::size_t>(1, sys.neighbour_rebuilds() - rebuilds0));
  const double pts = static_cast<double>(sys.n_spheres()) * steps_per_iter * state.iterations();
  state.counters["particle_timesteps_per_s"] = benchmark::Counter(pts, benchmark::Counter::kIsRate);
  state.counters["spheres"] = static_cast<double>(sys.n_spheres());
  state.counters["threads"] = threads;
  state.counters["running"] = sys.running_threads();
}
BENCHMARK(BM_DemIntrusion)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(3.0);

// The reference bed tiled kx x ky times (kx ky = n tiles, ky the largest divisor of n not above sqrt(n)).
void BM_DemSize(benchmark::State& state) {
  const Scenario s = reference();
  const PreparedBed& b = bed();
  const int threads = static_cast<int>(state.range(0));
  const long tiles = std::max<long>(1, state.range(1));
  long ky = 1;
  for (long d = 1; d * d <= tiles; ++d)
    if (tiles % d == 0) ky = d;
  const long kx = tiles / ky;
  std::vector<BodyState> bodies;
  bodies.reserve(b.bodies.size() * static_cast<std::size_t>(tiles));
  for (long ix = 0; ix < kx; ++ix)
    for (long iy = 0; iy < ky; ++iy)
      for (BodyState body : b.bodies) {
        body.position += Vec3(static_cast<double>(ix) * b.box_x_m, static_cast<double>(iy) * b.box_y_m, 0.0);
        bodies.push_back(body);
      }
  const double box_x = static_cast<double>(kx) * b.box_x_m, box_y = static_cast<double>(ky) * b.box_y_m;
  System sys(system_options(s, choose_time_step(s), threads));
  load_into(sys, bodies, box_x, box_y);
  sys.sort_spatially();
  sys.set_running_threads(threads);
  Walls& w = sys.walls();
  w.foot_on = true;
  w.foot = terrafit::geometry::Foot::paper(s.intrusion.foot, s.intrusion.foot_scale);
  // The foot waits start_gap above the surface: the timed steps are those of the resting bed, whose cost per
  // sphere is what changes with size (driving it 1 mm deep first would take ~1,000 steps, a minute at 2e5).
  w.foot_origin = Vec3(0.5 * box_x, 0.5 * box_y, b.free_surface_z_m + s.intrusion.start_gap_m);
  sys.run(100);
  const std::size_t steps_per_iter = 50;
  const std::size_t rebuilds0 = sys.neighbour_rebuilds();
  for (auto _ : state) sys.run(steps_per_iter);
  const double pts = static_cast<double>(sys.n_spheres()) * steps_per_iter * state.iterations();
  state.counters["particle_timesteps_per_s"] = benchmark::Counter(pts, benchmark::Counter::kIsRate);
  state.counters["ns_per_particle_timestep"] =
      benchmark::Counter(pts * 1e-9, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["spheres"] = static_cast<double>(sys.n_spheres());
  state.counters["rebuilds"] = static_cast<double>(sys.neighbour_rebuilds() - rebuilds0);
  state.counters["threads"] = threads;
  state.counters["running"] = sys.running_threads();
}

}  // namespace

int main(int argc, char** argv) {
  // --spheres=N (ours) is taken out before the benchmark library parses the rest.
  long spheres = 0;
  int out = 1;
  for (int k = 1; k < argc; ++k) {
    if (std::strncmp(argv[k], "--spheres=", 10) == 0) spheres = std::atol(argv[k] + 10);
    else argv[out++] = argv[k];
  }
  argc = out;
  if (spheres > 0) {
    const long tiles = std::max<long>(1, std::lround(static_cast<double>(spheres) / 10000.0));
    benchmark::RegisterBenchmark("BM_DemSize", BM_DemSize)
        ->Args({1, tiles})->Args({2, tiles})->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
