// Confirmation of a verdict in the DEM (confirm.h). Built only when the DEM module is part of the build.
#include "terrafit/diagnosis/confirm.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <random>

#include "terrafit/error.h"
#include "terrafit/io/csv.h"
#include "terrafit/io/number_format.h"
#if defined(TERRAFIT_DIAGNOSIS_HAS_DEM)
#include "terrafit/dem/bed.h"
#include "terrafit/dem/scenario.h"
#endif

namespace terrafit::diagnosis {

namespace fs = std::filesystem;

bool ConfirmOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (scenario_path.empty()) return fail("scenario_path must name SIM's scenario JSON");
  if (threads < 0) return fail("threads must be >= 0");
  if (max_runs < 1 || max_runs > 10) return fail("max_runs must lie in 1..10");
  if (replicates < 1 || replicates > 10) return fail("replicates must lie in 1..10");
  return true;
}

nlohmann::json ConfirmResult::to_json() const {
  nlohmann::json rs = nlohmann::json::array();
  for (const auto& r : runs)
    rs.push_back({{"setting", r.setting}, {"rmse_N", r.rmse_N}, {"seconds", r.seconds}, {"seeds", r.seeds}});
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

bool has_switch(Effect e) {
  return e == Effect::kCohesion || e == Effect::kShape || e == Effect::kCompaction || e == Effect::kFloor ||
         e == Effect::kWall || e == Effect::kInertia;
}

#if defined(TERRAFIT_DIAGNOSIS_HAS_DEM)
struct Step {
  std::string label;
  dem::Scenario s;
  bool reuse_bed = false;  // physics of the intrusion only: run on a bed prepared with SIM's physics
};

double largest_grain(const dem::Scenario& s) {
  double d = 0.0;
  for (const auto& c : s.sand.size_distribution) d = std::max(d, c.d_max_m);
  return d * s.sand.size_scale;
}

std::vector<Step> make_ladder(const Diagnosis& d, const dem::Scenario& base, const nlohmann::json& raw, int max_runs) {
  auto param = [&](const char* name) {
    for (const auto& p : d.verdict.parameters)
      if (p.name == name) return p.value;
    return std::numeric_limits<double>::quiet_NaN();
  };
  const double dmax = largest_grain(base);
  std::vector<Step> ladder;
  auto add = [&](std::string label, dem::Scenario s, bool reuse) {
    std::string err;
    if (s.IsValid(&err)) ladder.push_back({std::move(label), std::move(s), reuse});
  };
  switch (d.verdict.effect) {
    case Effect::kCohesion:
      // SJKR between grains and on the container walls; never on the foot (adhesion would pull the foot down,
      // a force the recording of a real foot does not contain). Measured response of a loose bed of 1.3-3.2 mm
      // spheres: +10 %, +26 %, +74 % mean force for 1e4, 3e4, 1e5 J/m^3 (docs/concealed-dem.md).
      for (double k : {1e4, 3e4, 1e5}) {
        dem::Scenario s = base;
        s.physics.cohesion = dem::CohesionModel::kSjkr;
        s.sand.particle_particle.cohesion_energy_density_J_m3 = k;
        s.sand.particle_wall.cohesion_energy_density_J_m3 = k;
        s.sand.particle_foot.cohesion_energy_density_J_m3 = 0.0;
        add("SJKR cohesion energy density " + io::number::significant(k, 3) + " J/m^3 (grains and walls)", s,
            true);
      }
      break;
    case Effect::kShape:
      // Spheres without rolling resistance: try the irregular clumps first. Otherwise more rolling friction
      // (x2, x4: in the suite's sand the force stops rising above ~0.2, docs/concealed-dem.md), on SIM's beds.
      if (base.shape == dem::ShapeMix::kSpheres && base.physics.rolling == dem::RollingModel::kNone) {
        dem::Scenario s = base;
        s.shape = dem::ShapeMix::kIrregular;
        add("irregular grain shapes (sphere/strip/polygon mix)", s, false);
      }
      for (double f : {2.0, 4.0}) {
        dem::Scenario s = base;
        s.physics.rolling = dem::RollingModel::kConstantTorque;
        s.sand.particle_particle.rolling_friction = std::max(0.05, base.sand.particle_particle.rolling_friction) * f;
        add("rolling friction x " + io::number::significant(f, 3) + " (" +
                io::number::significant(s.sand.particle_particle.rolling_friction, 3) + ")",
            s, true);
      }
      break;
    case Effect::kCompaction:
      for (double p : {1e3, 3e3, 1e4}) {
        dem::Scenario s = base;
        s.bed.compacted = true;
        s.bed.compaction_pressure_Pa = p;
        add("bed compacted at " + io::number::significant(p, 3) + " Pa", s, false);
      }
      break;
    case Effect::kFloor: {
      // H is the floor's depth below the free surface; a bed settles below its target depth (ratio from SIM's
      // run facts when given, else 0.9).
      const double H = param("H");
      double settle = 0.9;
      if (raw.contains("run") && raw["run"].contains("free_surface_z_m") && raw["run"]["free_surface_z_m"].is_number())
        settle = std::clamp(raw["run"]["free_surface_z_m"].get<double>() / base.bed.bed_depth_m, 0.5, 1.0);
      for (double f : {1.0, 0.85, 1.2}) {
        if (!(H > 0)) break;
        dem::Scenario s = base;
        s.bed.bed_depth_m = std::max({base.intrusion.max_depth_m + 2.0 * dmax + 1e-4, 3.0 * dmax, f * H / settle});
        add("bed depth " + io::number::significant(s.bed.bed_depth_m * 1e3, 3) + " mm (floor ~" +
                io::number::significant(settle * s.bed.bed_depth_m * 1e3, 3) + " mm below the surface)",
            s, false);
      }
      break;
    }
    case Effect::kWall: {
      const double zw = param("z_w");
      const geometry::Foot foot = geometry::Foot::paper(base.intrusion.foot, base.intrusion.foot_scale);
      const double bmax = std::max(foot.extent_x_m(), foot.extent_y_m());
      const double bmin = std::min(foot.extent_x_m(), foot.extent_y_m());
      // Failure-zone reach 4.8 (B/2 + z) for phi ~ 32 deg (docs/physics.md): width that puts the walls at z_w.
      // z_w < 0 (walls within reach at first contact) down to -B/2 (walls at the rim).
      const double w0 = bmax + 2.0 * 4.8 * std::max(0.0, 0.5 * bmin + zw);
      const double wmin = bmax + 2.0 * dmax + 1e-3;  // the DEM's narrowest box for this foot and sand
      const double wsim = std::min(base.bed.box_x_m, base.bed.box_y_m);
      if (0.8 * w0 < wsim) {
        for (double f : {1.0, 0.8, 1.25}) {
          if (f * w0 >= wsim) continue;
          dem::Scenario s = base;
          s.bed.box_x_m = s.bed.box_y_m = std::max(wmin, f * w0);
          add("container " + io::number::significant(s.bed.box_x_m * 1e3, 3) + " mm wide", s, false);
        }
      } else {
        // The reach puts the walls outside SIM's own box (SIM's walls are already inside the failure zone by
        // that estimate): try narrower boxes than SIM's instead.
        for (double f : {0.88, 0.8, 0.72}) {
          dem::Scenario s = base;
          s.bed.box_x_m = s.bed.box_y_m = std::max(wmin, f * wsim);
          add("container " + io::number::significant(s.bed.box_x_m * 1e3, 3) + " mm wide (x" +
                  io::number::significant(f, 3) + " SIM's; the 4.8 (B/2 + z) reach at z_w puts walls at " +
                  io::number::significant(w0 * 1e3, 3) + " mm, outside SIM's box)",
              s, false);
        }
      }
      break;
    }
    case Effect::kInertia: {
      const double v = d.speed_m_per_s;
      if (v > 0 && std::isfinite(v)) {
        dem::Scenario s = base;
        s.intrusion.speed_m_per_s = v;
        add("speed " + io::number::significant(v, 3) + " m/s", s, true);
      }
      break;
    }
    default: break;
  }
  // Identical settings (e.g. a clamped width) are run once.
  std::vector<Step> unique;
  for (auto& st : ladder)
    if (std::none_of(unique.begin(), unique.end(), [&](const Step& u) { return u.label == st.label; })) unique.push_back(std::move(st));
  if (static_cast<int>(unique.size()) > max_runs) unique.resize(static_cast<std::size_t>(max_runs));
  return unique;
}

// Pointwise mean of runs with the same depth samples (the same scenario on several beds).
Curve mean_curve(const std::vector<Curve>& cs) {
  Curve m = cs.front();
  std::size_t n = m.size();
  for (const auto& c : cs) n = std::min(n, c.size());
  m.depth_m.resize(n);
  m.force_N.assign(n, 0.0);
  m.pressure_Pa.clear();
  for (const auto& c : cs)
    for (std::size_t i = 0; i < n; ++i) m.force_N[i] += c.force_N[i] / static_cast<double>(cs.size());
  m.n_replicates = static_cast<int>(cs.size());
  return m;
}
#endif

}  // namespace

std::vector<std::pair<std::string, std::string>> confirm_ladder(const Diagnosis& d, const std::string& scenario_json,
                                                                const ConfirmOptions& o) {
#if defined(TERRAFIT_DIAGNOSIS_HAS_DEM)
  std::vector<std::pair<std::string, std::string>> out;
  if (!has_switch(d.verdict.effect)) return out;
  const dem::Scenario base = dem::scenario_from_json_text(scenario_json, "SIM scenario");
  nlohmann::json raw;
  try {
    raw = nlohmann::json::parse(scenario_json);
  } catch (const nlohmann::json::exception&) {
  }
  for (const auto& st : make_ladder(d, base, raw, o.max_runs)) out.emplace_back(st.label, dem::scenario_to_json_text(st.s));
  return out;
#else
  (void)d;
  (void)scenario_json;
  (void)o;
  throw InputError("confirm: this build has no DEM module");
#endif
}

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
  if (!has_switch(e)) {
    out.note = e == Effect::kNone ? "verdict none: nothing to confirm"
                                  : "the DEM has no switch for '" + out.effect + "': not confirmable in the simulator";
    return out;
  }
#if defined(TERRAFIT_DIAGNOSIS_HAS_DEM)
  const std::string text = io::read_file(o.scenario_path);
  const dem::Scenario base = dem::scenario_from_json_text(text, o.scenario_path);
  nlohmann::json raw = nlohmann::json::parse(text);
  std::vector<Step> ladder = make_ladder(d, base, raw, o.max_runs);
  if (ladder.empty()) {
    out.note = "the DEM has no switch for '" + out.effect + "' (or the needed metadata is missing)";
    return out;
  }
  // Bed seeds: run.replicate_bed_seeds (SIM's replicates) or the scenario's own.
  std::vector<std::uint64_t> seeds;
  if (raw.contains("run") && raw["run"].contains("replicate_bed_seeds") && raw["run"]["replicate_bed_seeds"].is_array())
    for (const auto& v : raw["run"]["replicate_bed_seeds"])
      if (v.is_number_unsigned() || v.is_number_integer()) seeds.push_back(v.get<std::uint64_t>());
  if (seeds.empty()) seeds.push_back(base.bed.seed);
  if (static_cast<int>(seeds.size()) > o.replicates) seeds.resize(static_cast<std::size_t>(o.replicates));
  // Work folder for the beds prepared once with SIM's physics (removed afterwards when temporary).
  fs::path work = o.work_dir;
  const bool temporary = work.empty();
  if (temporary) {
    std::random_device rd;
    work = fs::temp_directory_path() / ("terrafit-confirm-" + std::to_string(rd()) + std::to_string(rd()));
  }
  fs::create_directories(work);
  struct Cleanup {
    fs::path p;
    bool on;
    ~Cleanup() {
      std::error_code ec;
      if (on) fs::remove_all(p, ec);
    }
  } cleanup{work, temporary};
  auto bed_for = [&](std::uint64_t seed) {
    const fs::path p = work / ("sim_bed_" + std::to_string(seed) + ".bin");
    if (!fs::exists(p)) {
      dem::Scenario b = base;
      b.bed.seed = seed;
      b.bed_file.clear();
      b.numerics.threads = o.threads;
      dem::save_bed(p.string(), dem::prepare_bed(b), dem::BedFileFormat::kBinary);
    }
    return p.string();
  };
  out.confirmable = true;
  double best = std::numeric_limits<double>::infinity();
  for (auto& st : ladder) {
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<Curve> cs;
    for (std::uint64_t seed : seeds) {
      dem::Scenario s = st.s;
      s.numerics.threads = o.threads;
      s.output = dem::OutputOptions{};
      s.bed.seed = seed;
      s.bed_file = st.reuse_bed ? bed_for(seed) : std::string();
      cs.push_back(dem::run_intrusion(s));
    }
    Curve c = mean_curve(cs);
    ConfirmRun r;
    r.setting = st.label;
    r.rmse_N = rmse_against(d, c);
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    r.seeds = static_cast<int>(seeds.size());
    out.runs.push_back(r);
    if (r.rmse_N < best) {
      best = r.rmse_N;
      out.best = static_cast<int>(out.runs.size()) - 1;
      out.best_curve = std::move(c);
    }
  }
  out.note = "re-simulated with " + out.runs[static_cast<std::size_t>(out.best)].setting + " (" +
             std::to_string(seeds.size()) + (seeds.size() == 1 ? " bed" : " beds") + "): RMSE against REAL " +
             io::number::significant(out.rmse_sim_N, 3) + " N -> " + io::number::significant(best, 3) + " N";
  return out;
#else
  out.note = "this build has no DEM module: confirmation unavailable";
  return out;
#endif
}

}  // namespace terrafit::diagnosis
