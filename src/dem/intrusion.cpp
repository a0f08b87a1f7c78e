// The intrusion run: prepared (or loaded) bed, foot at constant speed, force sampled at fixed depth steps.
#include <chrono>
#include <ctime>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <sstream>

#include "terrafit/dem/bed.h"
#include "terrafit/dem/scenario.h"
#include "terrafit/error.h"
#include "terrafit/geometry/foot.h"
#include "terrafit/geometry/foot_json.h"
#include "terrafit/io/csv.h"
#include "terrafit/io/number_format.h"

namespace terrafit::dem {

IntrusionResult run_intrusion_detailed(const Scenario& s, const ProgressFn& progress) {
  const auto wall0 = std::chrono::steady_clock::now();
  const std::clock_t cpu0 = std::clock();
  std::string err;
  if (!s.IsValid(&err)) throw InputError("scenario: " + err);
  double tr = 0.0;
  const double dt = choose_time_step(s, &tr);  // refuses an unstable requested step before any work
  const int threads = resolve_threads(s.numerics.threads);
  const geometry::Foot foot = s.intrusion.solid();

  PreparedBed bed;
  const bool loaded = !s.bed_file.empty();
  const double prep_share = loaded ? 0.0 : 0.5;
  if (loaded) {
    bed = load_bed(s.bed_file);
    if (std::abs(bed.box_x_m - s.bed.box_x_m) > 1e-9 || std::abs(bed.box_y_m - s.bed.box_y_m) > 1e-9)
      throw InputError(s.bed_file + ": bed box " + std::to_string(bed.box_x_m) + " x " + std::to_string(bed.box_y_m) +
                       " m differs from the scenario's bed.box_x_m x bed.box_y_m");
  } else {
    ProgressFn p;
    if (progress) p = [&](double f, const std::string& ph) { progress(prep_share * f, ph); };
    bed = prepare_bed(s, p);
  }
  if (!s.output.save_bed.empty()) save_bed(s.output.save_bed, bed, s.output.save_bed_format);

  System sys(system_options(s, dt, threads));
  load_into(sys, bed.bodies, bed.box_x_m, bed.box_y_m);
  sys.sort_spatially();
  double d_mean = 0.0;
  for (const auto& b : bed.bodies) d_mean += b.diameter;
  d_mean /= static_cast<double>(bed.bodies.size());

  const double surface = bed.free_surface_z_m;
  Walls& w = sys.walls();
  w.foot_on = true;
  w.foot = foot;
  // Start above the free surface by start_gap, and in any case above the highest grain under the footprint
  // (the surface is a mean over columns, single grains stand higher), so that the foot never starts inside one.
  double top_under = -1e300;
  for (std::size_t k = 0; k < sys.n_spheres(); ++k) {
    const Vec3 p = sys.sphere_position(k);
    const double r = sys.sphere_radius(k);
    if (std::abs(p.x() - 0.5 * bed.box_x_m) < 0.5 * foot.extent_x_m() + r &&
        std::abs(p.y() - 0.5 * bed.box_y_m) < 0.5 * foot.extent_y_m() + r)
      top_under = std::max(top_under, p.z() + r);
  }
  const double start_z = std::max(surface + s.intrusion.start_gap_m, top_under + 1e-4);
  w.foot_origin = Vec3(0.5 * bed.box_x_m, 0.5 * bed.box_y_m, start_z);
  w.foot_vz = -s.intrusion.speed_m_per_s;

  const IntrusionOptions& io_ = s.intrusion;
  const std::size_t n_samples = static_cast<std::size_t>(std::floor(io_.max_depth_m / io_.depth_step_m + 1e-9));
  std::vector<double> sum(n_samples, 0.0);
  std::vector<Vec3> sum_torque(n_samples, Vec3::Zero());  // foot torque, averaged like the force
  std::vector<std::size_t> cnt(n_samples, 0);
  const double end_depth = n_samples * io_.depth_step_m;
  double next_vtk = surface - start_z;
  int vtk_index = 0;
  if (!s.output.vtk_dir.empty()) std::filesystem::create_directories(s.output.vtk_dir);
  std::vector<std::pair<double, std::string>> vtk_files;
  const auto wall1 = std::chrono::steady_clock::now();
  const std::clock_t cpu1 = std::clock();
  const std::size_t steps0 = sys.steps();
  const auto [one0, parallel0] = sys.steps_by_threads();
  std::size_t k = 0;
  for (;;) {
    sys.step();
    const double depth = surface - w.foot_origin.z();
    const double fz = sys.foot_force().z();
    const Vec3 tq = sys.foot_torque();
    // Each sample k (depth (k+1) step) averages the force over the window of travel ending at it.
    for (std::size_t j = 0; j < n_samples; ++j) {
      const double dk = (j + 1) * io_.depth_step_m;
      if (depth > dk - io_.average_window_m && depth <= dk) {
        sum[j] += fz;
        sum_torque[j] += tq;
        ++cnt[j];
      }
      if (dk - io_.average_window_m > depth) break;
    }
    if (!s.output.vtk_dir.empty() && depth >= next_vtk) {
      std::ostringstream name;
      name << "particles_" << std::setw(4) << std::setfill('0') << vtk_index++ << ".vtp";
      write_vtk_snapshot((std::filesystem::path(s.output.vtk_dir) / name.str()).string(), sys);
      vtk_files.emplace_back(sys.time(), name.str());
      next_vtk += s.output.vtk_every_m;
    }
    if (progress && (++k % 200 == 0))
      progress(prep_share + (1.0 - prep_share) * std::clamp((start_z - w.foot_origin.z()) / (end_depth + start_z - surface), 0.0, 1.0),
               "intrude");
    if (depth >= end_depth) break;
  }
  if (progress) progress(1.0, "done");
  if (!vtk_files.empty()) {
    std::ostringstream pvd;
    pvd << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>\n";
    for (const auto& [t, f] : vtk_files) pvd << "<DataSet timestep=\"" << t << "\" file=\"" << f << "\"/>\n";
    pvd << "</Collection>\n</VTKFile>\n";
    io::write_file_atomic((std::filesystem::path(s.output.vtk_dir) / "particles.pvd").string(), pvd.str());
  }

  IntrusionResult r;
  r.dt_s = dt;
  r.rayleigh_time_s = tr;
  r.n_bodies = sys.n_bodies();
  r.n_spheres = sys.n_spheres();
  r.free_surface_z_m = surface;
  r.packing_fraction = bed.packing_fraction;
  r.intrusion_steps = sys.steps() - steps0;
  r.steps = r.intrusion_steps + (loaded ? 0 : bed.steps);
  r.threads = threads;
  r.intrusion_steps_one_thread = sys.steps_by_threads().first - one0;
  r.intrusion_steps_parallel = sys.steps_by_threads().second - parallel0;
  r.threads_used = 2 * r.intrusion_steps_parallel > r.intrusion_steps ? threads : 1;
  Curve& c = r.curve;
  const double width = std::min(foot.extent_x_m(), foot.extent_y_m());
  std::vector<double> inertial;
  for (std::size_t j = 0; j < n_samples; ++j) {
    if (cnt[j] == 0) continue;
    const double d = (j + 1) * io_.depth_step_m;
    const double f = sum[j] / static_cast<double>(cnt[j]);
    const double a = foot.cross_section_m2(d);
    c.depth_m.push_back(d);
    c.force_N.push_back(f);
    c.pressure_Pa.push_back(a > 0.0 ? f / a : 0.0);
    const Vec3 tq = sum_torque[j] / static_cast<double>(cnt[j]);
    r.foot_torque_x_Nm.push_back(tq.x());
    r.foot_torque_y_Nm.push_back(tq.y());
    r.foot_torque_z_Nm.push_back(tq.z());
    if (f > 0.0 && a > 0.0 && d >= d_mean) {
      const double in = io_.speed_m_per_s / width * d_mean * std::sqrt(s.sand.particle.density_kg_m3 / (f / a));
      r.max_inertial_number = std::max(r.max_inertial_number, in);
    }
  }
  r.quasi_static = r.max_inertial_number <= io_.inertial_number_limit;
  c.meta.foot = foot.name();
  c.meta.medium = s.sand.name;
  c.meta.source = CurveMetadata::kSourceDem;
  c.meta.speed_m_per_s = io_.speed_m_per_s;
  c.meta.extra["shape_mix"] = std::string(to_string(s.shape));
  c.meta.extra["compacted"] = bed.compacted ? "true" : "false";
  c.meta.extra["seed"] = std::to_string(bed.seed);
  if (io_.foot_geometry)
    geometry::foot_to_metadata(*io_.foot_geometry, &c.meta);
  else
    c.meta.extra["foot_scale"] = io::number::significant(io_.foot_scale, 6);
  c.meta.extra["size_scale"] = io::number::significant(s.sand.size_scale, 6);
  c.meta.extra["particles"] = std::to_string(r.n_bodies);
  c.meta.extra["dt_s"] = io::number::significant(dt, 6);
  c.meta.extra["max_inertial_number"] = io::number::significant(r.max_inertial_number, 6);
  c.meta.extra["quasi_static"] = r.quasi_static ? "true" : "false";
  c.meta.extra["version"] = std::string(dem_version());
  c.meta.extra["torque_reference"] = "lowest point of the foot on its axis";
  c.validate("DEM curve");

  const auto wall2 = std::chrono::steady_clock::now();
  r.wall_seconds = std::chrono::duration<double>(wall2 - wall0).count();
  r.intrusion_wall_seconds = std::chrono::duration<double>(wall2 - wall1).count();
  const std::clock_t cpu2 = std::clock();
  r.cpu_seconds = static_cast<double>(cpu2 - cpu0) / CLOCKS_PER_SEC;
  r.intrusion_cpu_seconds = static_cast<double>(cpu2 - cpu1) / CLOCKS_PER_SEC;
  nlohmann::json j = nlohmann::json::parse(scenario_to_json_text(s));
  j["run"] = {{"version", std::string(dem_version())},
              {"seed", bed.seed},
              {"threads", r.threads},
              {"dt_s", dt},
              {"rayleigh_time_s", tr},
              {"skin_m", sys.options().skin},
              {"bodies", r.n_bodies},
              {"spheres", r.n_spheres},
              {"free_surface_z_m", surface},
              {"foot_start_z_m", start_z},
              {"packing_fraction", bed.packing_fraction},
              {"bed_compacted", bed.compacted},
              {"bed_loaded_from", s.bed_file},
              {"max_inertial_number", r.max_inertial_number},
              {"quasi_static", r.quasi_static},
              {"steps", r.steps},
              {"intrusion_steps", r.intrusion_steps},
              {"intrusion_steps_one_thread", r.intrusion_steps_one_thread},
              {"intrusion_steps_parallel", r.intrusion_steps_parallel},
              {"threads_used", r.threads_used},
              {"neighbour_rebuilds", sys.neighbour_rebuilds()},
              {"wall_seconds", r.wall_seconds},
              {"cpu_seconds", r.cpu_seconds},
              {"intrusion_wall_seconds", r.intrusion_wall_seconds},
              {"intrusion_cpu_seconds", r.intrusion_cpu_seconds}};
  r.scenario_json = j.dump(2) + "\n";
  return r;
}

Curve run_intrusion(const Scenario& s) { return run_intrusion_detailed(s).curve; }

void write_intrusion_csv(const std::string& path, const IntrusionResult& r) {
  io::write_curve_csv(path, r.curve,
                      {{"torque_x_Nm", r.foot_torque_x_Nm}, {"torque_y_Nm", r.foot_torque_y_Nm},
                       {"torque_z_Nm", r.foot_torque_z_Nm}});
}

}  // namespace terrafit::dem
