// `terrafit calibrate-dem`: the particle-particle static and rolling friction of a sand, calibrated against its
// angle of stability and bulk density by a response surface over DEM bulk tests (docs/dem-calibration.md).
// Every run is cached in --out/runs: an interrupted calibration continues from its finished runs.
//   terrafit calibrate-dem --sand S [--method drawing-plate|funnel] [--target-angle DEG] [--target-density KG_M3]
//                          [--static-range LO,HI] [--rolling-range LO,HI] [--replicates R] [--verify R] [--out DIR]
#include <unistd.h>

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
#include "terrafit/io/number_format.h"
#include "terrafit/study/calibrate.h"

namespace terrafit::cli {
namespace {

struct CalibrateCliOptions {
  std::string sand = "quartz-sand-3", method = "drawing-plate", shape, out;
  std::vector<double> static_range, rolling_range;
  study::CalibrationOptions cal;
  double size_scale = 0.0;
  long long seed = 1;
  int threads = 1;
  bool no_density = false;
  bool emit_preset = false;
};

std::string g(double v, int n = 4) { return io::number::significant(v, n); }

// One row per run: key, static, rolling, seed, angle, density, problem (design and confirmation).
std::string runs_csv(const study::CalibrationResult& r) {
  std::ostringstream os;
  os << "key,static_friction,rolling_friction,seed,angle_deg,density_kg_m3,problem\n";
  for (const auto* runs : {&r.design, &r.verification})
    for (const auto& x : *runs) {
      std::string problem = x.outcome.problem;
      for (char& ch : problem)
        if (ch == ',' || ch == '\n') ch = ';';
      os << x.key << "," << g(x.static_friction, 9) << "," << g(x.rolling_friction, 9) << "," << x.seed << ","
         << (std::isfinite(x.outcome.angle_deg) ? g(x.outcome.angle_deg, 9) : "") << ","
         << (std::isfinite(x.outcome.density_kg_m3) ? g(x.outcome.density_kg_m3, 9) : "") << "," << problem << "\n";
    }
  return os.str();
}

// The command that reproduces this calibration (its non-default options; the output folder left out).
std::string command_text(const CalibrateCliOptions& o, CLI::App& sub) {
  std::ostringstream c;
  c << "terrafit calibrate-dem --sand " << o.sand;
  if (o.method != "drawing-plate") c << " --method " << o.method;
  c << " --replicates " << o.cal.replicates << " --verify " << o.cal.verify_replicates;
  if (sub.count("--static-range")) c << " --static-range " << g(o.cal.static_lo, 9) << "," << g(o.cal.static_hi, 9);
  if (sub.count("--rolling-range")) c << " --rolling-range " << g(o.cal.rolling_lo, 9) << "," << g(o.cal.rolling_hi, 9);
  for (const auto& [flag, v] : {std::pair{"--target-angle", o.cal.target_angle_deg},
                                {"--target-angle-sd", o.cal.target_angle_sd_deg},
                                {"--target-density", o.cal.target_density_kg_m3},
                                {"--target-density-sd", o.cal.target_density_sd}})
    if (sub.count(flag)) c << " " << flag << " " << g(v, 9);
  if (o.no_density) c << " --no-density";
  if (sub.count("--draws")) c << " --draws " << o.cal.draws;
  if (!o.shape.empty()) c << " --shape " << o.shape;
  if (sub.count("--size-scale")) c << " --size-scale " << g(o.size_scale, 9);
  c << " --seed " << o.seed;
  return c.str();
}

// `--emit-preset`: the calibration as a row of dem::calibrated_sand_presets() (src/dem/scenario.cpp), to be
// pasted there by hand with its note -- a preset is a reviewed decision, not a side effect of a run.
std::string preset_row(const study::CalibrationResult& r, const std::string& command, std::uint64_t seed) {
  int angles = 0;
  for (const auto& x : r.verification) angles += std::isfinite(x.outcome.angle_deg) ? 1 : 0;
  auto num = [](double v) { return std::isfinite(v) ? g(v, 4) : std::string("kNoValue"); };
  std::ostringstream os;
  os << "      {.name = \"" << r.sand << "-calibrated\",\n"
     << "       .base = \"" << r.sand << "\",\n"
     << "       .usable = true,\n"
     << "       .command = \"" << command << "\",\n"
     << "       .seed = " << seed << ",\n"
     << "       .static_friction = " << g(r.static_friction, 4) << ", .static_lo95 = " << g(r.static_lo95, 4)
     << ", .static_hi95 = " << g(r.static_hi95, 4) << ",\n"
     << "       .rolling_friction = " << g(r.rolling_friction, 4) << ", .rolling_lo95 = " << g(r.rolling_lo95, 4)
     << ", .rolling_hi95 = " << g(r.rolling_hi95, 4) << ",\n"
     << "       .confirm_beds = " << r.verification.size() << ", .confirm_angles = " << angles << ",\n"
     << "       .confirm_angle_deg = " << num(r.verify_angle_mean) << ", .confirm_angle_lo95 = " << num(r.verify_angle_lo)
     << ", .confirm_angle_hi95 = " << num(r.verify_angle_hi) << ",\n"
     << "       .confirm_density_kg_m3 = " << num(r.verify_density_mean)
     << ", .confirm_density_lo95 = " << num(r.verify_density_lo) << ", .confirm_density_hi95 = " << num(r.verify_density_hi)
     << ",\n"
     << "       .angle_resolved = " << (r.angle_resolved() ? "true" : "false") << ",\n"
     << "       .note = \"\"},\n";
  return os.str();
}

void set_range(const std::vector<double>& v, const char* name, double& lo, double& hi) {
  if (v.empty()) return;
  if (v.size() != 2) throw InputError(std::string(name) + ": expected LO,HI, found " + std::to_string(v.size()) + " values");
  lo = v[0];
  hi = v[1];
}

int run(CalibrateCliOptions o, CLI::App& sub) {
  o.cal.method = dem::bulk_method_from_string(o.method);
  set_range(o.static_range, "--static-range", o.cal.static_lo, o.cal.static_hi);
  set_range(o.rolling_range, "--rolling-range", o.cal.rolling_lo, o.cal.rolling_hi);
  o.cal.use_density = !o.no_density;
  o.cal.seed = static_cast<std::uint64_t>(o.seed);
  dem::Scenario base = dem::Scenario::preset("circular", o.sand);  // the foot is not used
  if (!o.shape.empty()) base.shape = dem::shape_mix_from_string(o.shape);
  if (sub.count("--size-scale")) base.sand.size_scale = o.size_scale;
  base.numerics.threads = o.threads;
  std::string err;
  if (!o.cal.IsValid(&err)) throw InputError("calibrate-dem: " + err);
  const std::string dir = o.out.empty() ? "calibrate-dem_" + o.sand + "_" + o.method : o.out;
  const bool tty = isatty(STDERR_FILENO);
  std::cerr << "terrafit: calibrate-dem " << o.sand << " (" << o.method << "): 9 design points x " << o.cal.replicates
            << " bed seeds + " << o.cal.verify_replicates << " confirmation runs; cached in " << dir << "/runs\n";
  const study::CalibrationResult r =
      study::run_calibration(base, o.cal, dir, [tty](int done, int total, const study::CalibrationRun& run) {
        std::cerr << (tty ? "\r" : "") << "  [" << done << "/" << total << "] " << run.key << " static "
                  << g(run.static_friction, 3) << " rolling " << g(run.rolling_friction, 3) << ": "
                  << (std::isfinite(run.outcome.angle_deg) ? g(run.outcome.angle_deg, 4) + " deg" : "no angle")
                  << (run.cached ? " (cached)" : "") << (tty ? "        " : "\n") << std::flush;
      });
  if (tty) std::cerr << "\n";
  // The calibrated sand as a scenario (`terrafit simulate --scenario`, `study --scenario`).
  dem::Scenario cal = base;
  cal.sand.particle_particle.friction = r.static_friction;
  cal.sand.particle_particle.rolling_friction = r.rolling_friction;
  const std::filesystem::path d(dir);
  const std::string scenario_file = (d / (o.sand + "-calibrated.scenario.json")).string();
  io::write_file_atomic((d / "calibration.json").string(), json_text(r.to_json()));
  io::write_file_atomic((d / "runs.csv").string(), runs_csv(r));
  io::write_file_atomic(scenario_file, dem::scenario_to_json_text(cal));

  std::cout << "calibrate-dem " << r.sand << " " << r.method << " (" << r.shape << ", size scale " << g(r.size_scale, 3)
            << "): target angle " << g(r.target_angle_deg) << " +- " << g(r.target_angle_sd_deg, 2) << " deg";
  if (r.density_used) std::cout << ", density " << g(r.target_density_kg_m3) << " +- " << g(r.target_density_sd, 2) << " kg/m3";
  std::cout << "\n  angle surface: residual SD " << g(r.angle.residual_sd, 3) << " deg, R^2 " << g(r.angle.r2, 3)
            << ", lack of fit p = " << g(r.angle.lof_p, 2) << " (" << r.angle.n << " runs at " << r.angle.points << " points)\n";
  if (r.density_used)
    std::cout << "  density surface: residual SD " << g(r.density.residual_sd, 3) << " kg/m3, R^2 " << g(r.density.r2, 3)
              << ", lack of fit p = " << g(r.density.lof_p, 2) << "\n";
  std::cout << "  calibrated: static friction " << g(r.static_friction, 3) << " [95 %: " << g(r.static_lo95, 3) << ", "
            << g(r.static_hi95, 3) << "], rolling friction " << g(r.rolling_friction, 3) << " [95 %: "
            << g(r.rolling_lo95, 3) << ", " << g(r.rolling_hi95, 3) << "]; Table 3: " << g(r.table3_static, 3) << ", "
            << g(r.table3_rolling, 3) << " (restitution " << g(r.table3_restitution, 3) << ", not searched)\n"
            << "  predicted there: angle " << g(r.predicted_angle_deg) << " deg"
            << (r.density_used ? ", density " + g(r.predicted_density_kg_m3) + " kg/m3" : std::string()) << "\n"
            << "  sets matching the angle at 95 %: " << g(100.0 * r.match_share, 3) << " % of the box (static "
            << g(r.match_static_min, 3) << "-" << g(r.match_static_max, 3) << ", rolling " << g(r.match_rolling_min, 3)
            << "-" << g(r.match_rolling_max, 3) << ")\n";
  if (!r.verification.empty())
    std::cout << "  confirmed on " << r.verification.size() << " new beds: angle " << g(r.verify_angle_mean) << " deg [95 %: "
              << g(r.verify_angle_lo) << ", " << g(r.verify_angle_hi) << "], error " << std::showpos
              << g(r.verify_angle_mean - r.target_angle_deg, 3) << std::noshowpos << " deg"
              << (std::isfinite(r.verify_density_mean) ? "; density " + g(r.verify_density_mean) + " kg/m3 [95 %: " +
                                                             g(r.verify_density_lo) + ", " + g(r.verify_density_hi) + "]"
                                                       : std::string())
              << "\n";
  std::cout << "  DEM runs: " << r.design.size() + r.verification.size() << " (" << r.runs_made << " made, "
            << std::setprecision(4) << r.cpu_seconds << " s CPU; " << r.runs_cached << " from the cache)\n"
            << "written: " << dir << "/calibration.json, " << dir << "/runs.csv, " << scenario_file << "\n";
  if (o.emit_preset)
    std::cout << "preset row for dem::calibrated_sand_presets() (src/dem/scenario.cpp; write its note):\n"
              << preset_row(r, command_text(o, sub), o.cal.seed);
  return kExitOk;
}

const bool registered = register_command(
    "calibrate-dem",
    "calibrate a sand's particle friction and rolling friction to its angle of stability and bulk density (DEM)",
    [](CLI::App& sub) {
      auto o = std::make_shared<CalibrateCliOptions>();
      sub.add_option("--sand", o->sand, "sand preset: " + dem::sand_preset_list())->capture_default_str();
      sub.add_option("--method", o->method, "drawing-plate (angle and density) | funnel (angle)")->capture_default_str();
      sub.add_option("--target-angle", o->cal.target_angle_deg, "angle of stability to match [deg] (default: Table 2)");
      sub.add_option("--target-angle-sd", o->cal.target_angle_sd_deg, "its measured SD [deg] (default: Table 2)");
      sub.add_option("--target-density", o->cal.target_density_kg_m3, "bulk density to match [kg/m3] (default: Table 2)");
      sub.add_option("--target-density-sd", o->cal.target_density_sd, "its measured SD [kg/m3] (default: Table 2)");
      sub.add_flag("--no-density", o->no_density, "match the angle alone (ties broken by the distance to Table 3)");
      sub.add_option("--static-range", o->static_range, "static friction searched, LO,HI (default 0.1,1.2)")->delimiter(',');
      sub.add_option("--rolling-range", o->rolling_range, "rolling friction searched, LO,HI (default 0,0.3)")->delimiter(',');
      sub.add_option("--replicates", o->cal.replicates, "bed seeds per design point (2-20)")->capture_default_str();
      sub.add_option("--verify", o->cal.verify_replicates, "confirmation runs at the calibrated set (0-20)")->capture_default_str();
      sub.add_option("--draws", o->cal.draws, "surfaces drawn for the calibrated set's interval")->capture_default_str();
      sub.add_option("--shape", o->shape, "particle shapes: irregular (sphere/strip/polygon mix) | spheres");
      sub.add_option("--size-scale", o->size_scale, "coarse-graining factor of the grains (>= 1)")->check(kPositive);
      sub.add_option("--seed", o->seed, "bed seed of the first replicate")->capture_default_str();
      sub.add_option("--threads", o->threads, "OpenMP threads of each DEM run")->capture_default_str();
      sub.add_flag("--emit-preset", o->emit_preset,
                   "print the result as a row of the calibrated-preset table (src/dem/scenario.cpp)");
      sub.add_option("--out,-o", o->out, "folder (default calibrate-dem_<sand>_<method>; runs/ inside is the cache)");
      sub.footer(
          "Example:\n"
          "  terrafit calibrate-dem --sand quartz-sand-3 --replicates 2 --verify 3 --out cal3   # rerun: continues\n"
          "Method and outputs: docs/dem-calibration.md. Exit codes: 0 written, 1 too few runs gave an angle, 2 bad input.");
      CLI::App* self = &sub;
      return Runner([o, self] { return run(*o, *self); });
    });

}  // namespace
}  // namespace terrafit::cli
