// `terrafit bulk-test`: virtual bulk tests in the DEM (docs/dem-bulk-tests.md): the angle of stability by the
// drawing-plate or the funnel method, and the bulk density of a settled bed, with the seed paper's Table 2 beside.
//   terrafit bulk-test --sand quartz-sand-N --method drawing-plate|funnel|density [--replicates R] [--out DIR]
//                      [--shape irregular|spheres] [--size-scale X] [--seed N] [--threads N]
//                      [--friction MU] [--rolling-friction MU_R] [--restitution E]
// Writes DIR/bulk_test.csv (one row per replicate), DIR/bulk_test.json (the summary) and DIR/heap_<k>.svg (side
// view of each final heap with the fitted slope); all together, after the runs (docs/robustness.md).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>

#include "command.h"
#include "terrafit/dem/bulk.h"
#include "terrafit/dem/scenario.h"
#include "terrafit/error.h"
#include "terrafit/io/csv.h"
#include "terrafit/io/output_set.h"
#include "terrafit/study/study.h"

namespace terrafit::cli {
namespace {

struct BulkCliOptions {
  std::string sand = "quartz-sand-3", method, out, shape;
  int replicates = 3;
  long long seed = 1;
  int threads = 1;
  double size_scale = 0.0, friction = -1.0, rolling_friction = -1.0, restitution = -1.0;
  dem::BulkTestOptions test;  // geometry (the defaults of dem::BulkTestOptions unless given)
};

using Stats = study::MeanInterval;

nlohmann::json num(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

int run(const BulkCliOptions& o, CLI::App& sub) {
  const dem::BulkMethod method = dem::bulk_method_from_string(o.method);
  dem::Scenario s = dem::Scenario::preset("circular", o.sand);  // the foot is not used
  if (!o.shape.empty()) s.shape = dem::shape_mix_from_string(o.shape);
  if (sub.count("--size-scale")) s.sand.size_scale = o.size_scale;
  if (sub.count("--friction")) s.sand.particle_particle.friction = o.friction;
  if (sub.count("--rolling-friction")) s.sand.particle_particle.rolling_friction = o.rolling_friction;
  if (sub.count("--restitution")) s.sand.particle_particle.restitution = o.restitution;
  s.numerics.threads = o.threads;
  std::string err;
  if (!s.IsValid(&err)) throw InputError("scenario: " + err);
  dem::BulkTestOptions bo = o.test;
  bo.method = method;
  if (!bo.IsValid(&err)) throw InputError("bulk test: " + err);
  const std::string mname(dem::to_string(method));
  const std::string out = o.out.empty() ? "bulk-test_" + o.sand + "_" + mname : o.out;
  io::OutputSet outputs;  // checked before the runs
  outputs.add_dir(out, "--out");

  std::cout << "bulk-test " << mname << " " << s.sand.name << " (" << dem::to_string(s.shape) << ", size scale "
            << s.sand.size_scale << ", friction " << s.sand.particle_particle.friction << ", rolling friction "
            << s.sand.particle_particle.rolling_friction << ", restitution " << s.sand.particle_particle.restitution
            << "), " << o.replicates << " replicate(s)" << std::endl;
  std::vector<dem::BulkTestResult> results;
  std::vector<double> angles, densities;
  for (int k = 0; k < o.replicates; ++k) {
    const uint64_t seed = static_cast<uint64_t>(o.seed) + static_cast<uint64_t>(k);
    dem::BulkTestResult r = dem::run_bulk_test(s, bo, seed);
    // No angle of stability without a heap: say so and stop (exit 1, nothing written), never print it as one.
    if (!r.heap_problem.empty())
      throw SolverError("bulk-test " + mname + ", replicate " + std::to_string(k + 1) + " (seed " + std::to_string(seed) +
                        "): no angle of stability: " + r.heap_problem);
    std::cout << std::fixed << std::setprecision(2) << "  replicate " << k + 1 << " (seed " << seed << "):";
    if (r.fit.n > 0) {
      std::cout << " angle " << r.fit.angle_deg << " +- " << r.fit.angle_se_deg << " deg (" << r.fit.n << " bins)";
      angles.push_back(r.fit.angle_deg);
    }
    if (r.bulk_density_kg_m3 > 0.0) {
      std::cout << " bulk density " << std::setprecision(1) << r.bulk_density_kg_m3 << " kg/m3 (packing "
                << std::setprecision(3) << r.packing_fraction << ")";
      densities.push_back(r.bulk_density_kg_m3);
    }
    std::cout << std::setprecision(2) << ", bodies " << r.bodies_initial << " -> " << r.bodies_final << ", "
              << r.sim_time_s << " s simulated, " << std::setprecision(1) << r.wall_seconds << " s wall" << std::endl;
    results.push_back(std::move(r));
  }
  const Stats a = study::mean_t_interval(angles), d = study::mean_t_interval(densities);
  const dem::MeasuredBulk m = dem::measured_bulk(dem::base_sand_name(s.sand.name));  // a calibrated preset: its base sand
  const double m_angle = method == dem::BulkMethod::kFunnel ? m.funnel_deg : m.plate_deg;
  const double m_angle_sd = method == dem::BulkMethod::kFunnel ? m.funnel_sd : m.plate_sd;
  std::cout << std::fixed;
  if (a.n > 0) {
    std::cout << std::setprecision(2) << "angle of stability: " << a.mean;
    if (a.n > 1) std::cout << " +- " << a.sd << " deg (mean +- SD, n = " << a.n << "), 95 % t-interval [" << a.lo << ", " << a.hi << "]";
    else std::cout << " deg (n = 1)";
    if (m.found)
      std::cout << "; Table 2 " << mname << " " << m_angle << " +- " << m_angle_sd << " deg: difference " << std::showpos
                << a.mean - m_angle << std::noshowpos << " deg";
    std::cout << "\n";
  }
  if (d.n > 0) {
    std::cout << std::setprecision(1) << "bulk density: " << d.mean;
    if (d.n > 1) std::cout << " +- " << d.sd << " kg/m3 (mean +- SD, n = " << d.n << ")";
    else std::cout << " kg/m3 (n = 1)";
    if (m.found)
      std::cout << "; Table 2 " << m.density_kg_m3 << " +- " << m.density_sd << " kg/m3: difference " << std::showpos
                << d.mean - m.density_kg_m3 << std::noshowpos << " kg/m3 (" << std::showpos
                << 100.0 * (d.mean / m.density_kg_m3 - 1.0) << std::noshowpos << " %)";
    std::cout << "\n";
  }

  // Outputs.
  std::ostringstream csv;
  csv << std::setprecision(10);
  csv << "replicate,seed,angle_deg,angle_se_deg,fit_bins,bulk_density_kg_m3,packing_fraction,bodies_initial,"
         "bodies_final,spheres_final,sim_time_s,steps,dt_s,wall_s\n";
  nlohmann::json reps = nlohmann::json::array();
  for (std::size_t k = 0; k < results.size(); ++k) {
    const auto& r = results[k];
    const bool has_angle = r.fit.n > 0, has_density = r.bulk_density_kg_m3 > 0.0;
    csv << k + 1 << "," << r.seed << ",";
    if (has_angle) csv << r.fit.angle_deg << "," << r.fit.angle_se_deg << "," << r.fit.n;
    else csv << ",,";
    csv << ",";
    if (has_density) csv << r.bulk_density_kg_m3 << "," << r.packing_fraction;
    else csv << ",";
    csv << "," << r.bodies_initial << "," << r.bodies_final << "," << r.spheres_final << "," << r.sim_time_s << ","
        << r.steps << "," << r.dt_s << "," << r.wall_seconds << "\n";
    nlohmann::json prof = nlohmann::json::array();
    for (std::size_t b = 0; b < r.fit.profile.size(); ++b)
      prof.push_back({{"s_m", r.fit.profile[b].s}, {"top_m", num(r.fit.profile[b].top)}, {"fitted", r.fit.used[b] != 0}});
    reps.push_back({{"replicate", k + 1},
                    {"seed", r.seed},
                    {"angle_deg", has_angle ? num(r.fit.angle_deg) : nlohmann::json(nullptr)},
                    {"angle_se_deg", has_angle ? num(r.fit.angle_se_deg) : nlohmann::json(nullptr)},
                    {"fit", {{"bins", r.fit.n}, {"slope", num(r.fit.slope)}, {"intercept_m", num(r.fit.intercept)},
                             {"s_lo_m", r.fit.s_lo}, {"s_hi_m", r.fit.s_hi}, {"profile", prof}}},
                    {"bulk_density_kg_m3", has_density ? num(r.bulk_density_kg_m3) : nlohmann::json(nullptr)},
                    {"packing_fraction", has_density ? num(r.packing_fraction) : nlohmann::json(nullptr)},
                    {"bodies_initial", r.bodies_initial},
                    {"bodies_final", r.bodies_final},
                    {"spheres_final", r.spheres_final},
                    {"sim_time_s", r.sim_time_s},
                    {"steps", r.steps},
                    {"dt_s", r.dt_s},
                    {"wall_s", r.wall_seconds},
                    {"picture", "heap_" + std::to_string(k + 1) + ".svg"}});
  }
  auto stats_json = [&](const Stats& st, const char* unit) {
    return nlohmann::json{{"n", st.n}, {"mean", st.n ? num(st.mean) : nlohmann::json(nullptr)}, {"sd", num(st.sd)},
                          {"t95_lo", num(st.lo)}, {"t95_hi", num(st.hi)}, {"unit", unit}};
  };
  nlohmann::json j;
  j["format"] = "terrafit-bulk-test";
  j["version"] = 1;
  j["method"] = mname;
  j["sand"] = s.sand.name;
  j["shape_mix"] = std::string(dem::to_string(s.shape));
  j["size_scale"] = s.sand.size_scale;
  j["particle_particle"] = {{"friction", s.sand.particle_particle.friction},
                            {"rolling_friction", s.sand.particle_particle.rolling_friction},
                            {"restitution", s.sand.particle_particle.restitution}};
  j["rolling_model"] = std::string(dem::to_string(s.physics.rolling));
  j["angle_deg"] = stats_json(a, "deg");
  j["bulk_density_kg_m3"] = stats_json(d, "kg/m^3");
  if (m.found)
    j["table2"] = {{"source", "Han et al., Energies 2020, 13, 1867, Table 2"},
                   {"bulk_density_kg_m3", m.density_kg_m3}, {"bulk_density_sd", m.density_sd},
                   {"angle_deg", m_angle}, {"angle_sd", m_angle_sd},
                   {"angle_difference_deg", a.n ? num(a.mean - m_angle) : nlohmann::json(nullptr)},
                   {"density_difference_kg_m3", d.n ? num(d.mean - m.density_kg_m3) : nlohmann::json(nullptr)}};
  j["geometry"] = {{"plate_box_m", {bo.plate_box_x_m, bo.plate_box_y_m, bo.plate_fill_height_m}},
                   {"plate_speed_m_per_s", bo.plate_speed_m_per_s},
                   {"funnel_base_radius_m", bo.base_radius_m},
                   {"funnel_pour_time_s", bo.pour_time_s},
                   {"density_box_m", {bo.density_box_x_m, bo.density_box_y_m, bo.density_fill_height_m}},
                   {"bin_dmean", bo.bin_dmean}, {"wall_margin_dmean", bo.wall_margin_dmean},
                   {"toe_margin_dmean", bo.toe_margin_dmean}, {"min_top_dmean", bo.min_top_dmean},
                   {"settle_ke_fraction", s.bed.settle_ke_fraction}};
  j["replicates"] = reps;

  const std::filesystem::path dir(outputs.staging_dir(out));
  io::write_file_atomic((dir / "bulk_test.csv").string(), csv.str());
  io::write_file_atomic((dir / "bulk_test.json").string(), json_text(j));
  for (std::size_t k = 0; k < results.size(); ++k)
    io::write_file_atomic((dir / ("heap_" + std::to_string(k + 1) + ".svg")).string(),
                          dem::bulk_test_svg(results[k], mname + " " + s.sand.name + " replicate " + std::to_string(k + 1)));
  outputs.commit();
  std::cout << "wrote " << out << "/bulk_test.csv, bulk_test.json, heap_1.." << results.size() << ".svg\n";
  return kExitOk;
}

const bool registered = register_command(
    "bulk-test", "Virtual bulk tests in the DEM: angle of stability (drawing plate, funnel) and bulk density",
    [](CLI::App& sub) {
      auto o = std::make_shared<BulkCliOptions>();
      sub.add_option("--sand", o->sand, "sand preset: " + dem::sand_preset_list())->capture_default_str();
      sub.add_option("--method", o->method, "drawing-plate | funnel | density")->required();
      sub.add_option("--replicates", o->replicates, "independent beds (seeds seed, seed+1, ...)")
          ->check(integer_in(1, 1000))
          ->capture_default_str();
      sub.add_option("--out", o->out, "output folder (default bulk-test_<sand>_<method>; must be new or empty)");
      sub.add_option("--shape", o->shape, "particle shapes: irregular (sphere/strip/polygon mix) | spheres");
      sub.add_option("--size-scale", o->size_scale, "coarse-graining factor on particle diameters (>= 1)")
          ->check(kPositive);
      sub.add_option("--seed", o->seed, "seed of the first replicate")->check(kSeed)->capture_default_str();
      sub.add_option("--threads", o->threads, "OpenMP threads (default 1; 0 = all cores)")->check(kThreads);
      sub.add_option("--friction", o->friction, "particle-particle static friction (default: the preset's)")
          ->check(kNonNegative);
      sub.add_option("--rolling-friction", o->rolling_friction, "particle-particle rolling friction (default: the preset's)")
          ->check(kNonNegative);
      sub.add_option("--restitution", o->restitution, "particle-particle restitution (default: the preset's)")
          ->check(kPositive);
      sub.add_option("--box-x", o->test.plate_box_x_m, "drawing plate: box length [m]")->check(kPositive)->capture_default_str();
      sub.add_option("--box-y", o->test.plate_box_y_m, "drawing plate: box width [m]")->check(kPositive)->capture_default_str();
      sub.add_option("--fill-height", o->test.plate_fill_height_m, "drawing plate: fill height [m]")
          ->check(kPositive)
          ->capture_default_str();
      sub.add_option("--base-radius", o->test.base_radius_m, "funnel: base disc radius [m]")->check(kPositive)->capture_default_str();
      sub.footer("Example:\n  terrafit bulk-test --sand quartz-sand-3 --method drawing-plate --replicates 3 --out bulk3\n"
                 "Geometry and the angle estimator: docs/dem-bulk-tests.md.\n"
                 "Exit codes: 0 written, 1 a run did not settle or gave no slope, 2 bad input (nothing is written).");
      CLI::App* app = &sub;
      return Runner([o, app] { return run(*o, *app); });
    });

}  // namespace
}  // namespace terrafit::cli
