// Confirmation of a verdict in the DEM (confirm.h). Built only when the DEM module is part of the build.
#include "terrafit/diagnosis/confirm.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <functional>
#include <optional>
#include <random>
#include <tuple>

#include "diagnosis/pipeline.h"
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
  if (!effect.empty()) {
    try {
      (void)effect_from_string(effect);
    } catch (const InputError& e) {
      return fail(std::string("effect: ") + e.what());
    }
  }
  return true;
}

nlohmann::json ConfirmResult::to_json() const {
  nlohmann::json rs = nlohmann::json::array();
  for (const auto& r : runs)
    rs.push_back({{"setting", r.setting},
                  {"value", r.value},
                  {"rmse_N", r.rmse_N},
                  {"chi2", std::isfinite(r.chi2) ? nlohmann::json(r.chi2) : nlohmann::json(nullptr)},
                  {"seconds", r.seconds},
                  {"seeds", r.seeds}});
  auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  nlohmann::json cal = {{"parameter", parameter},
                        {"unit", unit},
                        {"value", num(value)},
                        {"ci95", {num(ci95_low), num(ci95_high)}},
                        {"bracketed", bracketed},
                        {"usable", usable},
                        {"unusable_reason", unusable_reason},
                        {"lack_of_fit_p", num(lack_of_fit_p)},
                        {"within_noise", within_noise}};
  return {{"confirmable", confirmable}, {"effect", effect}, {"note", note},   {"rmse_sim_N", rmse_sim_N},
          {"chi2_sim", num(chi2_sim)},  {"runs", rs},         {"best", best}, {"conditions", conditions},
          {"calibration", cal}};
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

// chi^2 of REAL - curve over the grid points inside the curve's depth range, in units of the diagnosis's noise
// (sigma of REAL - SIM at each point, its correlation time tau), with the beds' random level as a common
// multiplicative term of variance level_var along the curve (decision 38: REAL's beds and the re-simulated
// ones are different preparations): r^T (D + u u^T)^-1 r with D = diag(sigma^2 tau), u = sqrt(level_var) f,
// by Sherman-Morrison: A - B^2 / (1 + C), A = sum r^2/D, B = sum u r/D, C = sum u^2/D. Also the points used.
std::pair<double, std::size_t> chi2_against(const Diagnosis& d, const Curve& c, double level_var) {
  if (c.size() < 2 || d.noise.sigma_N.size() != d.grid.size()) return {std::numeric_limits<double>::infinity(), 0};
  const MonotoneInterpolant f(c.depth_m, c.force_N);
  const double tau = std::max(1.0, d.noise.tau()), sl = std::sqrt(std::max(0.0, level_var));
  double A = 0, B = 0, C = 0;
  std::size_t m = 0;
  for (std::size_t i = 0; i < d.grid.size(); ++i) {
    const double z = d.grid.z_m[i];
    if (z < c.depth_m.front() || z > c.depth_m.back() || !(d.noise.sigma_N[i] > 0)) continue;
    const double D = d.noise.sigma_N[i] * d.noise.sigma_N[i] * tau, fz = f(z);
    const double r = d.grid.real_N[i] - fz, u = sl * fz;
    A += r * r / D;
    B += u * r / D;
    C += u * u / D;
    ++m;
  }
  if (!m) return {std::numeric_limits<double>::infinity(), 0};
  return {A - B * B / (1.0 + C), m};
}

// The level variance between REAL's n_real beds and n_sim re-simulated ones: s_b^2 (1/n_real + 1/n_sim), s_b the
// between-preparation level SD (decision 38).
double level_variance(int n_real, int n_sim) {
  return pipeline::kPreparationLevelSd * pipeline::kPreparationLevelSd *
         (1.0 / std::max(1, n_real) + 1.0 / std::max(1, n_sim));
}

bool has_switch(Effect e) {
  return e == Effect::kCohesion || e == Effect::kShape || e == Effect::kCompaction || e == Effect::kFloor ||
         e == Effect::kWall || e == Effect::kInertia;
}

#if defined(TERRAFIT_DIAGNOSIS_HAS_DEM)
// The DEM parameter of the named physics that the calibration searches (docs/diagnosis.md 5): its bounds, the
// first settings tried (the ladder), whether the search runs in ln(value), and how a value becomes a scenario.
struct Knob {
  std::string name, unit;
  double lo = 0.0, hi = 0.0;
  bool log = true;
  std::vector<double> starts;
  bool reuse_bed = false;  // physics of the intrusion only: run on a bed prepared with SIM's physics
  std::function<void(dem::Scenario&, double)> set;
  std::function<std::string(double)> label;
};

double largest_grain(const dem::Scenario& s) {
  double d = 0.0;
  for (const auto& c : s.sand.size_distribution) d = std::max(d, c.d_max_m);
  return d * s.sand.size_scale;
}

std::string sig(double v) { return io::number::significant(v, 3); }

// The bed-depth target that leaves the free surface at H (a bed settles below its target: ratio from SIM's run
// facts when given, else 0.9).
double settle_ratio(const dem::Scenario& base, const nlohmann::json& raw) {
  if (raw.contains("run") && raw["run"].contains("free_surface_z_m") && raw["run"]["free_surface_z_m"].is_number())
    return std::clamp(raw["run"]["free_surface_z_m"].get<double>() / base.bed.bed_depth_m, 0.5, 1.0);
  return 0.9;
}

// SIM's scenario with REAL's stated test conditions (speed, container width, bed depth) where they are known and
// differ from SIM's by more than kSameCondition: the test as it was run, before the missing physics is searched.
dem::Scenario as_tested(const Diagnosis& d, dem::Scenario s, const nlohmann::json& raw, std::vector<std::string>& notes) {
  auto differs = [](double real, double sim) {
    return std::isfinite(real) && real > 0 && std::fabs(real - sim) > kSameCondition * sim;
  };
  if (differs(d.speed_m_per_s, s.intrusion.speed_m_per_s)) {
    notes.push_back("speed " + sig(d.speed_m_per_s) + " m/s (REAL's; SIM " + sig(s.intrusion.speed_m_per_s) + ")");
    s.intrusion.speed_m_per_s = d.speed_m_per_s;
  }
  const double w = std::min(s.bed.box_x_m, s.bed.box_y_m);
  if (differs(d.container_width_m, w)) {
    notes.push_back("container " + sig(d.container_width_m * 1e3) + " mm (REAL's; SIM " + sig(w * 1e3) + " mm)");
    s.bed.box_x_m = s.bed.box_y_m = d.container_width_m;
  }
  const double settle = settle_ratio(s, raw);
  if (differs(d.bed_depth_m, settle * s.bed.bed_depth_m)) {
    notes.push_back("bed " + sig(d.bed_depth_m * 1e3) + " mm deep (REAL's; SIM ~" + sig(settle * s.bed.bed_depth_m * 1e3) +
                    " mm)");
    s.bed.bed_depth_m = d.bed_depth_m / settle;
  }
  return s;
}

std::optional<Knob> make_knob(const Diagnosis& d, Effect e, const dem::Scenario& base, const nlohmann::json& raw) {
  // The fitted parameters of effect e: the verdict's, or a look-alike's own candidate.
  const std::vector<calibration::Parameter>* ps = &d.verdict.parameters;
  if (e != d.verdict.effect)
    for (const auto& c : d.candidates)
      if (c.effects.size() == 1 && c.effects.front() == e) ps = &c.parameters;
  auto param = [&](const char* name) {
    for (const auto& p : *ps)
      if (p.name == name) return p.value;
    return std::numeric_limits<double>::quiet_NaN();
  };
  const double dmax = largest_grain(base);
  Knob k;
  switch (e) {
    case Effect::kCohesion:
      // SJKR between grains and on the container walls; never on the foot (adhesion would pull the foot down,
      // a force the recording of a real foot does not contain). Measured response of a loose bed of 1.3-3.2 mm
      // spheres: +10 %, +26 %, +74 % mean force for 1e4, 3e4, 1e5 J/m^3 (docs/concealed-dem.md); bounds a
      // decade beyond each end.
      k.name = "SJKR cohesion energy density (grains and walls)";
      k.unit = "J/m^3";
      k.lo = 1e3;
      k.hi = 1e6;
      k.starts = {1e4, 3e4, 1e5};
      k.reuse_bed = true;
      k.set = [](dem::Scenario& s, double v) {
        s.physics.cohesion = dem::CohesionModel::kSjkr;
        s.sand.particle_particle.cohesion_energy_density_J_m3 = v;
        s.sand.particle_wall.cohesion_energy_density_J_m3 = v;
        s.sand.particle_foot.cohesion_energy_density_J_m3 = 0.0;
      };
      k.label = [](double v) { return "SJKR cohesion energy density " + sig(v) + " J/m^3 (grains and walls)"; };
      return k;
    case Effect::kShape: {
      // Grain shape as rolling resistance (the usual DEM stand-in for angularity): x2, x4 SIM's (at least 0.05)
      // first; bounds 0.01-1 (rolling friction of sands and gravels in calibrated DEM, e.g. the paper's Table 3
      // 0.05-0.2, and Wensrich & Katterfeld 2012 for the model's range).
      const double m0 = std::max(0.05, base.sand.particle_particle.rolling_friction);
      k.name = "particle-particle rolling friction";
      k.unit = "-";
      k.lo = 0.01;
      k.hi = 1.0;
      k.starts = {std::min(k.hi, 2.0 * m0), std::min(k.hi, 4.0 * m0)};
      k.reuse_bed = true;
      // SIM's own rolling form; when it had none, the presets' default.
      const dem::RollingModel form =
          base.physics.rolling == dem::RollingModel::kNone ? dem::ContactModels{}.rolling : base.physics.rolling;
      k.set = [form](dem::Scenario& s, double v) {
        s.physics.rolling = form;
        s.sand.particle_particle.rolling_friction = v;
      };
      k.label = [](double v) { return "rolling friction " + sig(v); };
      return k;
    }
    case Effect::kCompaction:
      // Plate compaction of the bed before the test: 1, 3, 10 kPa first; bounds 0.3-30 kPa (a bed's own weight
      // at a few cm to a hand-tamped bed).
      k.name = "bed compaction pressure";
      k.unit = "Pa";
      k.lo = 300.0;
      k.hi = 3e4;
      k.starts = {1e3, 3e3, 1e4};
      k.set = [](dem::Scenario& s, double v) {
        s.bed.compacted = true;
        s.bed.compaction_pressure_Pa = v;
      };
      k.label = [](double v) { return "bed compacted at " + sig(v) + " Pa"; };
      return k;
    case Effect::kFloor: {
      const double H = param("H");
      if (!(H > 0)) return std::nullopt;
      const double settle = settle_ratio(base, raw);
      const double lo = std::max(base.intrusion.max_depth_m + 2.0 * dmax + 1e-4, 3.0 * dmax);
      k.name = "bed depth target";
      k.unit = "m";
      k.log = false;
      k.lo = lo;
      k.hi = std::max(lo * 1.5, 1.5 * H / settle);
      for (double f : {1.0, 0.85, 1.2}) k.starts.push_back(std::clamp(f * H / settle, k.lo, k.hi));
      k.set = [](dem::Scenario& s, double v) { s.bed.bed_depth_m = v; };
      k.label = [settle](double v) {
        return "bed depth " + sig(v * 1e3) + " mm (floor ~" + sig(settle * v * 1e3) + " mm below the surface)";
      };
      return k;
    }
    case Effect::kWall: {
      const double zw = param("z_w");
      const geometry::Foot foot = base.intrusion.solid();
      const double bmax = std::max(foot.extent_x_m(), foot.extent_y_m());
      const double bmin = std::min(foot.extent_x_m(), foot.extent_y_m());
      // Failure-zone reach 4.8 (B/2 + z) for phi ~ 32 deg (docs/physics.md): the width that puts the walls at
      // z_w; when that lies outside SIM's box, narrower boxes than SIM's. Bounds: the DEM's narrowest box for
      // this foot and sand to 1.25 x the widest start.
      const double w0 = bmax + 2.0 * 4.8 * std::max(0.0, 0.5 * bmin + (std::isfinite(zw) ? zw : 0.0));
      const double wmin = bmax + 2.0 * dmax + 1e-3;
      const double wsim = std::min(base.bed.box_x_m, base.bed.box_y_m);
      k.name = "container width";
      k.unit = "m";
      k.log = false;
      if (0.8 * w0 < wsim) {
        for (double f : {1.0, 0.8, 1.25})
          if (f * w0 < wsim) k.starts.push_back(std::max(wmin, f * w0));
      } else {
        for (double f : {0.88, 0.8, 0.72}) k.starts.push_back(std::max(wmin, f * wsim));
      }
      k.lo = wmin;
      k.hi = 1.25 * *std::max_element(k.starts.begin(), k.starts.end());
      k.set = [](dem::Scenario& s, double v) { s.bed.box_x_m = s.bed.box_y_m = v; };
      k.label = [](double v) { return "container " + sig(v * 1e3) + " mm wide"; };
      return k;
    }
    case Effect::kInertia: {
      // REAL's speed is a stated condition, not a parameter to search: one setting.
      const double v = d.speed_m_per_s;
      if (!(v > 0) || !std::isfinite(v)) return std::nullopt;
      k.name = "intrusion speed";
      k.unit = "m/s";
      k.lo = k.hi = v;
      k.starts = {v};
      k.reuse_bed = true;
      k.set = [](dem::Scenario& s, double x) { s.intrusion.speed_m_per_s = x; };
      k.label = [](double x) { return "speed " + sig(x) + " m/s"; };
      return k;
    }
    default: return std::nullopt;
  }
}

// The starting settings that give a valid scenario, each once.
std::vector<double> valid_starts(const Knob& k, const dem::Scenario& base) {
  std::vector<double> out;
  for (double v : k.starts) {
    dem::Scenario s = base;
    k.set(s, v);
    std::string err;
    if (s.IsValid(&err) && std::none_of(out.begin(), out.end(), [&](double u) { return k.label(u) == k.label(v); }))
      out.push_back(v);
  }
  return out;
}

// The parabola chi^2(u) = A (u - vertex)^2 + min through the lowest of the points (u, chi^2) and its two
// neighbours, when the lowest is bracketed (it has a neighbour on each side); `ok` false otherwise or when the
// three are level (A = 0). Divided differences: A = second difference / 2, the vertex from the first ones.
struct BracketParabola {
  bool ok = false;
  double x0 = 0, x1 = 0, x2 = 0;  // the bracket: its two ends and the lowest point
  double A = 0, vertex = 0, min = 0;
};
BracketParabola bracket_parabola(std::vector<std::pair<double, double>> pts) {
  std::sort(pts.begin(), pts.end());
  BracketParabola q;
  std::size_t b = 0;
  for (std::size_t i = 1; i < pts.size(); ++i)
    if (pts[i].second < pts[b].second) b = i;
  if (pts.size() < 3 || b == 0 || b + 1 >= pts.size()) return q;
  q.x0 = pts[b - 1].first, q.x1 = pts[b].first, q.x2 = pts[b + 1].first;
  const double y0 = pts[b - 1].second, y1 = pts[b].second, y2 = pts[b + 1].second;
  const double d01 = (y1 - y0) / (q.x1 - q.x0), d12 = (y2 - y1) / (q.x2 - q.x1);
  q.A = (d12 - d01) / (q.x2 - q.x0);
  q.ok = q.A > 0;
  q.vertex = q.ok ? 0.5 * (q.x0 + q.x1) - d01 / (2.0 * q.A) : 0.5 * (q.x0 + q.x2);
  q.min = q.ok ? y1 - q.A * (q.x1 - q.vertex) * (q.x1 - q.vertex) : y1;
  return q;
}

// The next setting of a bounded 1-D search on chi^2(u) (u = ln value or value), from the points evaluated so
// far, as Brent's minimiser does it: when the best is bracketed, the vertex of the parabola through it and its
// two neighbours, or -- when that vertex falls on a point already run -- the golden-section point of the larger
// side of the bracket; otherwise a step beyond the best end twice the spacing (clamped to the bounds). NaN:
// nothing new to try (the bracket is narrower than tol on both sides).
double next_setting(std::vector<std::pair<double, double>> pts, double ulo, double uhi, double tol) {
  std::sort(pts.begin(), pts.end());
  std::size_t b = 0;
  for (std::size_t i = 1; i < pts.size(); ++i)
    if (pts[i].second < pts[b].second) b = i;
  auto run_already = [&](double u) {
    for (const auto& p : pts)
      if (std::fabs(p.first - u) < tol) return true;
    return false;
  };
  double u = std::numeric_limits<double>::quiet_NaN();
  if (pts.size() >= 3 && b > 0 && b + 1 < pts.size()) {
    const BracketParabola q = bracket_parabola(pts);
    u = std::clamp(q.vertex, q.x0, q.x2);
    if (run_already(u)) {
      constexpr double kGolden = 0.3819660112501051;  // (3 - sqrt 5) / 2
      u = q.x2 - q.x1 > q.x1 - q.x0 ? q.x1 + kGolden * (q.x2 - q.x1) : q.x1 - kGolden * (q.x1 - q.x0);
    }
  } else if (pts.size() >= 2) {
    const double span = pts.back().first - pts.front().first;
    u = b == 0 ? pts.front().first - 2.0 * std::max(span, tol) : pts.back().first + 2.0 * std::max(span, tol);
  } else if (pts.size() == 1) {
    u = pts.front().first + (pts.front().first + tol <= uhi ? tol : -tol);
  }
  u = std::clamp(u, ulo, uhi);
  return run_already(u) ? std::numeric_limits<double>::quiet_NaN() : u;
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
  const Effect e = o.effect.empty() ? d.verdict.effect : effect_from_string(o.effect);
  if (!has_switch(e)) return out;
  dem::Scenario base = dem::scenario_from_json_text(scenario_json, "SIM scenario");
  nlohmann::json raw;
  try {
    raw = nlohmann::json::parse(scenario_json);
  } catch (const nlohmann::json::exception&) {
  }
  std::vector<std::string> notes;
  base = as_tested(d, base, raw, notes);
  const std::optional<Knob> k = make_knob(d, e, base, raw);
  if (!k) return out;
  for (double v : valid_starts(*k, base)) {
    if (static_cast<int>(out.size()) >= o.max_runs) break;
    dem::Scenario s = base;
    k->set(s, v);
    out.emplace_back(k->label(v), dem::scenario_to_json_text(s));
  }
  return out;
#else
  (void)d;
  (void)scenario_json;
  (void)o;
  throw InputError("confirm: this build has no DEM module");
#endif
}

ConfirmResult confirm_in_dem(const Diagnosis& d, const Curve& real, const ConfirmOptions& o) {
  std::string err;
  if (!o.IsValid(&err)) throw InputError("confirm options: " + err);
  ConfirmResult out;
  const Effect e = o.effect.empty() ? d.verdict.effect : effect_from_string(o.effect);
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
  dem::Scenario base = dem::scenario_from_json_text(text, o.scenario_path);
  nlohmann::json raw = nlohmann::json::parse(text);
  base = as_tested(d, base, raw, out.conditions);
  const std::optional<Knob> knob = make_knob(d, e, base, raw);
  const std::vector<double> starts = knob ? valid_starts(*knob, base) : std::vector<double>{};
  if (starts.empty()) {
    out.note = "the DEM has no switch for '" + out.effect + "' (or the needed metadata is missing)";
    return out;
  }
  const Knob& k = *knob;
  // Bed seeds: run.replicate_bed_seeds (SIM's replicates) or the scenario's own.
  std::vector<std::uint64_t> seeds;
  if (raw.contains("run") && raw["run"].contains("replicate_bed_seeds") && raw["run"]["replicate_bed_seeds"].is_array())
    for (const auto& v : raw["run"]["replicate_bed_seeds"])
      if (v.is_number_unsigned() || v.is_number_integer()) seeds.push_back(v.get<std::uint64_t>());
  if (seeds.empty()) seeds.push_back(base.bed.seed);
  if (static_cast<int>(seeds.size()) > o.replicates) seeds.resize(static_cast<std::size_t>(o.replicates));
  const double level_var = level_variance(real.n_replicates, static_cast<int>(seeds.size()));
  {
    Curve sim_on_grid;  // SIM on the same scale (its replicates are the same bed seeds)
    sim_on_grid.depth_m = d.grid.z_m;
    sim_on_grid.force_N = d.grid.sim_N;
    out.chi2_sim = chi2_against(d, sim_on_grid, level_var).first;
  }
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
  out.parameter = k.name;
  out.unit = k.unit;
  // One setting: the same bed seeds for every setting (common random numbers: chi^2 is smooth in the setting).
  std::vector<std::pair<double, double>> pts;  // (u, chi^2)
  std::vector<double> values;
  std::size_t n_used = 0;
  auto run_at = [&](double v) {
    const auto t0 = std::chrono::steady_clock::now();
    dem::Scenario st = base;
    k.set(st, v);
    std::vector<Curve> cs;
    for (std::uint64_t seed : seeds) {
      dem::Scenario s = st;
      s.numerics.threads = o.threads;
      s.output = dem::OutputOptions{};
      s.bed.seed = seed;
      s.bed_file = k.reuse_bed ? bed_for(seed) : std::string();
      cs.push_back(dem::run_intrusion(s));
    }
    Curve c = mean_curve(cs);
    ConfirmRun r;
    r.setting = k.label(v);
    r.value = v;
    r.rmse_N = rmse_against(d, c);
    std::tie(r.chi2, n_used) = chi2_against(d, c, level_var);
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    r.seeds = static_cast<int>(seeds.size());
    if (out.best < 0 || r.chi2 < out.runs[static_cast<std::size_t>(out.best)].chi2) {
      out.best = static_cast<int>(out.runs.size());
      out.best_curve = std::move(c);
    }
    out.runs.push_back(r);
    pts.emplace_back(k.log ? std::log(v) : v, r.chi2);
  };
  for (double v : starts)
    if (static_cast<int>(out.runs.size()) < o.max_runs) run_at(v);
  // The search: bounded, on chi^2(u), until max_runs or until the next setting is one already run (within 2 % of
  // the search range in u).
  const double ulo = k.log ? std::log(k.lo) : k.lo, uhi = k.log ? std::log(k.hi) : k.hi;
  const double tol = 0.02 * (uhi - ulo);
  while (static_cast<int>(out.runs.size()) < o.max_runs && uhi > ulo) {
    const double u = next_setting(pts, ulo, uhi, tol);
    if (std::isnan(u)) break;
    run_at(k.log ? std::exp(u) : u);
  }
  const ConfirmRun& best = out.runs[static_cast<std::size_t>(out.best)];
  // The calibrated value and its 95 % interval: the parabola through the best run and its neighbours in u,
  // chi^2(u) = A (u - u*)^2 + C, and {u : A (u - u*)^2 <= 3.84 s^2} (Delta chi^2 of one parameter), s^2 =
  // max(1, chi^2_min / dof) (the interval widened when the best run does not match REAL within its noise, as a
  // least-squares fit with an estimated variance).
  const double tau = std::max(1.0, d.noise.tau());
  const double dof = std::max(1.0, static_cast<double>(n_used) / tau - 1.0);
  out.lack_of_fit_p = pipeline::chi2_upper_tail(best.chi2, dof);
  out.within_noise = out.lack_of_fit_p >= pipeline::kLackOfFitAlpha;
  out.value = best.value;
  if (const BracketParabola q = bracket_parabola(pts); q.ok) {
    const double s2 = std::max(1.0, std::max(q.min, 0.0) / dof);
    const double half = std::sqrt(3.84 * s2 / q.A);
    auto back = [&](double u) { return k.log ? std::exp(u) : u; };
    out.bracketed = true;
    out.value = back(std::clamp(q.vertex, ulo, uhi));
    out.ci95_low = back(std::max(ulo, q.vertex - half));
    out.ci95_high = back(std::min(uhi, q.vertex + half));
  }
  std::string where = out.conditions.empty() ? std::string() : " at REAL's stated conditions (";
  for (std::size_t i = 0; i < out.conditions.size(); ++i) where += (i ? ", " : "") + out.conditions[i];
  if (!out.conditions.empty()) where += ")";
  out.note = "re-simulated " + std::to_string(out.runs.size()) + (out.runs.size() == 1 ? " setting" : " settings") +
             " on " + std::to_string(seeds.size()) + (seeds.size() == 1 ? " bed" : " beds") + where + "; best " +
             best.setting + ": RMSE against REAL " + io::number::significant(out.rmse_sim_N, 3) + " N -> " +
             io::number::significant(best.rmse_N, 3) + " N";
  // Usable only when bracketed and when the best re-simulation matches REAL better than SIM itself does: a
  // re-simulation worse than SIM at every setting does not reproduce SIM (its scenario does not carry how its
  // curves were made), and its calibrated value would look like a result without being one.
  if (!out.bracketed)
    out.unusable_reason = out.runs.size() > 1 ? "the best setting is at the end of those run (not bracketed: no interval)"
                                              : "one setting run: nothing calibrated";
  else if (std::isfinite(out.chi2_sim) && !(best.chi2 < out.chi2_sim))
    out.unusable_reason = "every re-simulation matches REAL worse than SIM itself (chi^2 " + sig(best.chi2) + " >= " +
                          sig(out.chi2_sim) + "): the re-simulated beds are not SIM's";
  out.usable = out.unusable_reason.empty();
  if (out.usable) {
    out.note += "; calibrated " + k.name + " = " + sig(out.value) + " " + k.unit + " [95 %: " + sig(out.ci95_low) +
                "-" + sig(out.ci95_high) + "]";
  } else {
    out.note += "; calibration not usable: " + out.unusable_reason;
    out.value = out.ci95_low = out.ci95_high = std::numeric_limits<double>::quiet_NaN();
  }
  out.note += out.within_noise ? "; the residual is within the noise (p = " + sig(out.lack_of_fit_p) + ")"
                               : "; the residual exceeds the noise (p = " + sig(out.lack_of_fit_p) + ")";
  return out;
#else
  out.note = "this build has no DEM module: confirmation unavailable";
  return out;
#endif
}

}  // namespace terrafit::diagnosis
