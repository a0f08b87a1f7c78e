// Confirmation of a verdict in the DEM (confirm.h). Built only when the DEM module is part of the build.
#include "terrafit/diagnosis/confirm.h"

#include <chrono>
#include <cmath>
#include <sstream>

#include "terrafit/error.h"
#if defined(TERRAFIT_DIAGNOSIS_HAS_DEM)
#include "terrafit/dem/scenario.h"
#endif

namespace terrafit::diagnosis {

bool ConfirmOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (scenario_path.empty()) return fail("scenario_path must name SIM's scenario JSON");
  if (threads < 0) return fail("threads must be >= 0");
  if (max_runs < 1 || max_runs > 10) return fail("max_runs must lie in 1..10");
  return true;
}

nlohmann::json ConfirmResult::to_json() const {
  nlohmann::json rs = nlohmann::json::array();
  for (const auto& r : runs) rs.push_back({{"setting", r.setting}, {"rmse_N", r.rmse_N}, {"seconds", r.seconds}});
  return {{"confirmable", confirmable}, {"effect", effect}, {"note", note}, {"rmse_sim_N", rmse_sim_N},
          {"runs", rs}, {"best", best}};
}

namespace {

// RMS(REAL - curve) over the diagnosis grid points inside the curve's depth range.
double rmse_against(const Diagnosis& d, const Curve& c) {
  if (c.size() < 2) return std::numeric_limits<double>::infinity();
  const MonotoneInterpolant f(c.depth_m, c.force_N);
  double s = 0;
  std::size_t m = 0;
  for (std::size_t i = 0; i < d.grid.size(); ++i) {
    const double z = d.grid.z_m[i];
    if (z < c.depth_m.front() || z > c.depth_m.back()) continue;
    const double r = d.grid.real_N[i] - f(z);
    s += r * r;
    ++m;
  }
  return m ? std::sqrt(s / static_cast<double>(m)) : std::numeric_limits<double>::infinity();
}

std::string fmt(double v) {
  std::ostringstream os;
  os.precision(3);
  os << v;
  return os.str();
}

}  // namespace

ConfirmResult confirm_in_dem(const Diagnosis& d, const Curve& real, const ConfirmOptions& o) {
  (void)real;
  std::string err;
  if (!o.IsValid(&err)) throw InputError("confirm options: " + err);
  ConfirmResult out;
  const Effect e = d.verdict.effect;
  out.effect = std::string(to_string(e));
  {
    Curve sim_on_grid;
    sim_on_grid.depth_m = d.grid.z_m;
    sim_on_grid.force_N = d.grid.sim_N;
    out.rmse_sim_N = rmse_against(d, sim_on_grid);
  }
  const bool has_switch = e == Effect::kCohesion || e == Effect::kShape || e == Effect::kCompaction ||
                          e == Effect::kFloor || e == Effect::kWall || e == Effect::kInertia;
  if (!has_switch) {
    out.note = e == Effect::kNone ? "verdict none: nothing to confirm"
                                  : "the DEM has no switch for '" + out.effect + "': not confirmable in the simulator";
    return out;
  }
#if defined(TERRAFIT_DIAGNOSIS_HAS_DEM)
  const dem::Scenario base = dem::load_scenario(o.scenario_path);
  auto param = [&](const char* name) {
    for (const auto& p : d.verdict.parameters)
      if (p.name == name) return p.value;
    return std::numeric_limits<double>::quiet_NaN();
  };
  std::vector<std::pair<std::string, dem::Scenario>> ladder;
  auto add = [&](std::string label, dem::Scenario s) { ladder.emplace_back(std::move(label), std::move(s)); };
  switch (e) {
    case Effect::kCohesion:
      for (double k : {1e5, 3e5, 1e6}) {
        dem::Scenario s = base;
        s.physics.cohesion = dem::CohesionModel::kSjkr;
        s.sand.particle_particle.cohesion_energy_density_J_m3 = k;
        s.sand.particle_foot.cohesion_energy_density_J_m3 = k;
        add("SJKR cohesion energy density = " + fmt(k) + " J/m^3", s);
      }
      break;
    case Effect::kShape:
      if (base.shape == dem::ShapeMix::kSpheres) {
        dem::Scenario s = base;
        s.shape = dem::ShapeMix::kIrregular;
        add("irregular grain shapes (sphere/strip/polygon mix)", s);
      }
      for (double f : {1.5, 2.5}) {
        dem::Scenario s = base;
        s.physics.rolling = dem::RollingModel::kConstantTorque;
        s.sand.particle_particle.rolling_friction = std::max(0.05, base.sand.particle_particle.rolling_friction) * f;
        add("rolling friction x " + fmt(f) + " (" + fmt(s.sand.particle_particle.rolling_friction) + ")", s);
      }
      break;
    case Effect::kCompaction:
      for (double p : {1e3, 3e3, 1e4}) {
        dem::Scenario s = base;
        s.bed.compacted = true;
        s.bed.compaction_pressure_Pa = p;
        add("bed compacted at " + fmt(p) + " Pa", s);
      }
      break;
    case Effect::kFloor: {
      const double H = param("H");
      for (double f : {1.0, 0.85, 1.2}) {
        if (!(H > 0)) break;
        dem::Scenario s = base;
        s.bed.bed_depth_m = std::max(base.intrusion.max_depth_m + 0.002, f * H);
        add("bed depth " + fmt(s.bed.bed_depth_m * 1e3) + " mm", s);
      }
      break;
    }
    case Effect::kWall: {
      const double zw = param("z_w");
      dem::Scenario probe = base;
      const geometry::Foot foot = geometry::Foot::paper(base.intrusion.foot, base.intrusion.foot_scale);
      const double bmax = std::max(foot.extent_x_m(), foot.extent_y_m());
      const double bmin = std::min(foot.extent_x_m(), foot.extent_y_m());
      // Failure-zone reach 4.8 (B/2 + z) for phi ~ 32 deg (docs/physics.md): width that puts the walls at z_w.
      const double w0 = bmax + 2.0 * 4.8 * (0.5 * bmin + (zw > 0 ? zw : 0.0));
      for (double f : {1.0, 0.8, 1.25}) {
        dem::Scenario s = base;
        s.bed.box_x_m = s.bed.box_y_m = std::max(bmax * 1.1, f * w0);
        add("container " + fmt(s.bed.box_x_m * 1e3) + " mm wide", s);
      }
      break;
    }
    case Effect::kInertia: {
      const double v = d.speed_m_per_s;
      if (v > 0) {
        dem::Scenario s = base;
        s.intrusion.speed_m_per_s = v;
        add("speed " + fmt(v) + " m/s", s);
      }
      break;
    }
    default: break;
  }
  if (ladder.empty()) {
    out.note = e == Effect::kNone ? "verdict none: nothing to confirm"
                                  : "the DEM has no switch for '" + out.effect + "' (or the needed metadata is missing)";
    return out;
  }
  out.confirmable = true;
  if (static_cast<int>(ladder.size()) > o.max_runs) ladder.resize(static_cast<std::size_t>(o.max_runs));
  double best = std::numeric_limits<double>::infinity();
  for (auto& [label, s] : ladder) {
    s.numerics.threads = o.threads;
    s.output = dem::OutputOptions{};
    const auto t0 = std::chrono::steady_clock::now();
    Curve c = dem::run_intrusion(s);
    ConfirmRun r;
    r.setting = label;
    r.rmse_N = rmse_against(d, c);
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    out.runs.push_back(r);
    if (r.rmse_N < best) {
      best = r.rmse_N;
      out.best = static_cast<int>(out.runs.size()) - 1;
      out.best_curve = std::move(c);
    }
  }
  out.note = "re-simulated with " + out.runs[static_cast<std::size_t>(out.best)].setting + ": RMSE against REAL " +
             fmt(out.rmse_sim_N) + " N -> " + fmt(best) + " N";
  return out;
#else
  out.note = "this build has no DEM module: confirmation unavailable";
  return out;
#endif
}

}  // namespace terrafit::diagnosis
