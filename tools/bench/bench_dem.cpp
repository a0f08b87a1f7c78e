// DEM throughput (particle-timesteps per second) on the reference intrusion scenario of
// tools/bench/liggghts/reference.json: about 10,000 spheres, quarter-scale circular foot, intrusion phase,
// with 1 and 2 OpenMP threads. The prepared bed is cached (TERRAFIT_BENCH_BED or /tmp/terrafit_bench_bed.bin)
// so that only the intrusion is timed. Compare with LIGGGHTS: tools/bench/dem-vs-liggghts (docs/dem.md).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdlib>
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
}
BENCHMARK(BM_DemIntrusion)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(3.0);

}  // namespace

BENCHMARK_MAIN();
