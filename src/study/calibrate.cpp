// Calibration of particle-particle static and rolling friction against the angle of stability and the bulk
// density by a response surface (include/terrafit/study/calibrate.h; docs/dem-calibration.md).
#include "terrafit/study/calibrate.h"
#include "terrafit/study/study.h"

#include <gsl/gsl_cdf.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "sample.h"
#include "terrafit/error.h"
#include "terrafit/io/csv.h"
#include "terrafit/io/number_format.h"

namespace terrafit::study {
namespace fs = std::filesystem;

namespace {

constexpr double kChi2OneDof95 = 3.841458820694124;  // chi^2_{1, 0.95}: the angle matches the target at 95 %
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string sig(double v, int n = 4) { return io::number::significant(v, n); }

std::array<double, 6> basis(double u, double v) { return {1.0, u, v, u * u, v * v, u * v}; }

// Coded variable of x on [lo, hi] -> [-1, 1], and back.
double coded(double x, double lo, double hi) { return hi > lo ? (2.0 * x - (lo + hi)) / (hi - lo) : 0.0; }
double decoded(double u, double lo, double hi) { return lo + 0.5 * (u + 1.0) * (hi - lo); }

// Roots in [-1, 1] of a w^2 + b w + c = 0 (one root of a linear equation when a vanishes).
std::vector<double> roots_in_unit(double a, double b, double c) {
  std::vector<double> r;
  if (std::abs(a) < 1e-14 * (std::abs(b) + std::abs(c) + 1e-300)) {
    if (b != 0.0) r.push_back(-c / b);
  } else {
    const double disc = b * b - 4.0 * a * c;
    if (disc >= 0.0) {
      const double q = -0.5 * (b + std::copysign(std::sqrt(disc), b));  // the stable pair (Numerical Recipes 5.6)
      if (q != 0.0) r.push_back(c / q);
      r.push_back(q / a);
    }
  }
  std::vector<double> in;
  for (double w : r)
    if (w >= -1.0 - 1e-12 && w <= 1.0 + 1e-12) in.push_back(std::clamp(w, -1.0, 1.0));
  return in;
}

// The contour s(u, v) = target along one coded variable with the other held: the roots in [-1, 1] of the
// quadratic in u at v (b3 u^2 + (b1 + b5 v) u + b0 + b2 v + b4 v^2 - target), and likewise in v at u.
std::vector<double> contour_u_at(const QuadraticSurface& s, double v, double target) {
  const auto& b = s.b;
  return roots_in_unit(b[3], b[1] + b[5] * v, b[0] + b[2] * v + b[4] * v * v - target);
}
std::vector<double> contour_v_at(const QuadraticSurface& s, double u, double target) {
  const auto& b = s.b;
  return roots_in_unit(b[4], b[2] + b[5] * u, b[0] + b[1] * u + b[3] * u * u - target);
}

// Points (u, v) of [-1, 1]^2 on the contour s(u, v) = target: for each of `samples` values of v the roots in u,
// and for each u the roots in v (so that steep and flat stretches are both sampled).
std::vector<std::array<double, 2>> contour_points(const QuadraticSurface& s, double target, int samples) {
  std::vector<std::array<double, 2>> pts;
  for (int i = 0; i < samples; ++i) {
    const double w = -1.0 + 2.0 * i / (samples - 1);
    for (double u : contour_u_at(s, w, target)) pts.push_back({u, w});
    for (double v : contour_v_at(s, w, target)) pts.push_back({w, v});
  }
  return pts;
}

// One measured quantity's term of the choice's chi^2 at (u, v): (s(u, v) - target)^2 / (se(u, v)^2 + sd^2), the
// surface's standard error of the fitted mean and the target's measured SD in quadrature.
double chi2_term(const QuadraticSurface& s, double u, double v, double target, double sd) {
  const double d = s.value(u, v) - target, se = s.se(u, v);
  return d * d / std::max(se * se + sd * sd, 1e-300);
}

nlohmann::json num(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

nlohmann::json test_json(const dem::BulkTestOptions& t) {
  return {{"plate_box_x_m", t.plate_box_x_m},       {"plate_box_y_m", t.plate_box_y_m},
          {"plate_fill_height_m", t.plate_fill_height_m}, {"plate_speed_m_per_s", t.plate_speed_m_per_s},
          {"base_radius_m", t.base_radius_m},       {"orifice_radius_m", t.orifice_radius_m},
          {"orifice_height_m", t.orifice_height_m}, {"pour_excess", t.pour_excess},
          {"pour_time_s", t.pour_time_s},           {"density_box_x_m", t.density_box_x_m},
          {"density_box_y_m", t.density_box_y_m},   {"density_fill_height_m", t.density_fill_height_m},
          {"bin_dmean", t.bin_dmean},               {"wall_margin_dmean", t.wall_margin_dmean},
          {"toe_margin_dmean", t.toe_margin_dmean}, {"min_top_dmean", t.min_top_dmean}};
}

// What a cached run must agree on to be reused: the scenario with the run's frictions, the test and the seed.
nlohmann::json run_inputs(const dem::Scenario& base, const dem::BulkTestOptions& test, double mu_s, double mu_r,
                          std::uint64_t seed) {
  dem::Scenario s = base;
  s.sand.particle_particle.friction = mu_s;
  s.sand.particle_particle.rolling_friction = mu_r;
  nlohmann::json sc = nlohmann::json::parse(dem::scenario_to_json_text(s));
  sc.erase("run");
  sc.erase("version");
  if (sc.contains("numerics") && sc["numerics"].is_object()) sc["numerics"].erase("threads");  // not a result
  // The angle estimator's revision: a run cached under an earlier one is run again (3: runout_problem at half
  // the bed's height).
  return {{"scenario", sc}, {"method", std::string(dem::to_string(test.method))}, {"test", test_json(test)},
          {"seed", seed}, {"estimator", 3}};
}

nlohmann::json outcome_json(const BulkOutcome& o) {
  return {{"angle_deg", num(o.angle_deg)}, {"density_kg_m3", num(o.density_kg_m3)}, {"problem", o.problem},
          {"cpu_seconds", o.cpu_seconds}};
}

BulkOutcome outcome_from(const nlohmann::json& j) {
  BulkOutcome o;
  auto get = [&](const char* k) { return j.at(k).is_null() ? kNaN : j.at(k).get<double>(); };
  o.angle_deg = get("angle_deg");
  o.density_kg_m3 = get("density_kg_m3");
  o.problem = j.at("problem").get<std::string>();
  o.cpu_seconds = j.at("cpu_seconds").get<double>();
  return o;
}

// One run, from the cache when its inputs agree, else evaluated and cached (written atomically).
CalibrationRun cached_run(const fs::path& runs_dir, const std::string& key, const nlohmann::json& inputs, double mu_s,
                          double mu_r, std::uint64_t seed, const BulkEvaluator& evaluate) {
  CalibrationRun r{key, mu_s, mu_r, seed, {}, false};
  const fs::path file = runs_dir / (key + ".json");
  if (fs::exists(file)) {
    try {
      const nlohmann::json j = nlohmann::json::parse(io::read_file(file.string()));
      if (j.at("inputs") == inputs) {
        r.outcome = outcome_from(j.at("outcome"));
        r.cached = true;
        return r;
      }
    } catch (const std::exception&) {
      // unreadable or from another version: run again
    }
  }
  r.outcome = evaluate(mu_s, mu_r, seed);
  io::write_file_atomic(file.string(), nlohmann::json{{"inputs", inputs}, {"outcome", outcome_json(r.outcome)}}.dump(1));
  return r;
}

// The surface drawn from N(b, cov) (Cholesky of the covariance; a semi-definite one is jittered by 1e-12 of its
// largest diagonal entry).
QuadraticSurface drawn(const QuadraticSurface& s, std::mt19937_64& rng) {
  Eigen::Matrix<double, 6, 6> C;
  double dmax = 0;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) C(i, j) = s.cov[i][j];
  for (int i = 0; i < 6; ++i) dmax = std::max(dmax, C(i, i));
  Eigen::LLT<Eigen::Matrix<double, 6, 6>> llt(C + 1e-12 * std::max(dmax, 1e-300) * Eigen::Matrix<double, 6, 6>::Identity());
  std::normal_distribution<double> z;
  Eigen::Matrix<double, 6, 1> e;
  for (int i = 0; i < 6; ++i) e(i) = z(rng);
  const Eigen::Matrix<double, 6, 1> d = llt.matrixL() * e;
  QuadraticSurface out = s;
  for (int i = 0; i < 6; ++i) out.b[i] += d(i);
  return out;
}

}  // namespace

bool CalibrationOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error) *error = what;
    return false;
  };
  if (method == dem::BulkMethod::kDensity) return fail("method: expected drawing-plate or funnel (density gives no angle)");
  if (!(static_lo >= 0 && static_hi > static_lo && std::isfinite(static_hi)))
    return fail("static friction range: expected 0 <= lo < hi, found " + sig(static_lo) + ", " + sig(static_hi));
  if (!(rolling_lo >= 0 && rolling_hi > rolling_lo && std::isfinite(rolling_hi)))
    return fail("rolling friction range: expected 0 <= lo < hi, found " + sig(rolling_lo) + ", " + sig(rolling_hi));
  if (replicates < 2 || replicates > 20)
    return fail("replicates: expected 2..20 (the lack-of-fit test needs pure error), found " + std::to_string(replicates));
  if (verify_replicates < 0 || verify_replicates > 20)
    return fail("verify replicates: expected 0..20, found " + std::to_string(verify_replicates));
  if (draws < 10 || draws > 100000) return fail("draws: expected 10..100000, found " + std::to_string(draws));
  for (double t : {target_angle_deg, target_angle_sd_deg, target_density_kg_m3, target_density_sd})
    if (!std::isnan(t) && !(std::isfinite(t) && t >= 0)) return fail("targets: expected finite values >= 0, found " + sig(t));
  if (!std::isnan(target_angle_deg) && !(target_angle_deg > 0 && target_angle_deg < 90))
    return fail("target angle: expected 0 < angle < 90 deg, found " + sig(target_angle_deg));
  return test.IsValid(error);
}

double QuadraticSurface::value(double u, double v) const {
  const auto x = basis(u, v);
  double y = 0;
  for (int i = 0; i < 6; ++i) y += b[i] * x[i];
  return y;
}

double QuadraticSurface::se(double u, double v) const {
  const auto x = basis(u, v);
  double s = 0;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) s += x[i] * cov[i][j] * x[j];
  return std::sqrt(std::max(0.0, s));
}

QuadraticSurface fit_quadratic_surface(const std::vector<double>& u, const std::vector<double>& v,
                                       const std::vector<double>& y) {
  const std::size_t n = y.size();
  if (u.size() != n || v.size() != n) throw InputError("response surface: u, v and y differ in length");
  std::map<std::pair<double, double>, std::vector<double>> groups;
  for (std::size_t i = 0; i < n; ++i) groups[{u[i], v[i]}].push_back(y[i]);
  if (n < 7 || groups.size() < 6)
    throw SolverError("response surface: expected at least 7 values at 6 or more design points, found " +
                      std::to_string(n) + " at " + std::to_string(groups.size()));
  Eigen::MatrixXd X(n, 6);
  Eigen::VectorXd Y(n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto x = basis(u[i], v[i]);
    for (int k = 0; k < 6; ++k) X(static_cast<Eigen::Index>(i), k) = x[k];
    Y(static_cast<Eigen::Index>(i)) = y[i];
  }
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(X);
  if (qr.rank() < 6) throw SolverError("response surface: the design points do not identify a quadratic (rank " +
                                       std::to_string(qr.rank()) + " of 6)");
  const Eigen::VectorXd beta = qr.solve(Y);
  const Eigen::VectorXd res = Y - X * beta;
  QuadraticSurface s;
  s.n = static_cast<int>(n);
  s.points = static_cast<int>(groups.size());
  const double sse = res.squaredNorm(), dof = static_cast<double>(n) - 6.0;
  s.residual_sd = std::sqrt(sse / dof);
  const double ybar = Y.mean();
  const double sst = (Y.array() - ybar).square().sum();
  s.r2 = sst > 0 ? 1.0 - sse / sst : 1.0;
  const Eigen::Matrix<double, 6, 6> inv = (X.transpose() * X).inverse();
  for (int i = 0; i < 6; ++i) {
    s.b[i] = beta(i);
    for (int j = 0; j < 6; ++j) s.cov[i][j] = sse / dof * inv(i, j);
  }
  double sspe = 0;
  for (const auto& [xy, g] : groups) sspe += detail::ss_of(g);
  const double df_pe = static_cast<double>(n - groups.size()), df_lof = static_cast<double>(groups.size()) - 6.0;
  s.lof_F = kNaN;
  if (df_pe > 0 && df_lof > 0 && sspe > 0) {
    s.lof_F = std::max(0.0, sse - sspe) / df_lof / (sspe / df_pe);
    s.lof_p = gsl_cdf_fdist_Q(s.lof_F, df_lof, df_pe);
  }
  return s;
}

SurfaceChoice choose_on_surfaces(const QuadraticSurface& angle, double angle_target, double angle_sd,
                                 const QuadraticSurface* density, double density_target, double density_sd,
                                 std::array<double, 2> prior_uv, int grid) {
  grid = std::max(grid, 3);
  auto chi_angle = [&](double u, double v) { return chi2_term(angle, u, v, angle_target, angle_sd); };
  SurfaceChoice best{0, 0, INFINITY};
  if (!density) {  // the contour angle = target nearest the prior; else the grid point nearest the target
    double dbest = INFINITY;
    for (const auto& p : contour_points(angle, angle_target, grid)) {
      const double d = std::hypot(p[0] - prior_uv[0], p[1] - prior_uv[1]);
      if (d < dbest) {
        dbest = d;
        best = {p[0], p[1], chi_angle(p[0], p[1])};
      }
    }
    if (std::isfinite(dbest)) return best;
  }
  for (int i = 0; i < grid; ++i)
    for (int j = 0; j < grid; ++j) {
      const double u = -1.0 + 2.0 * i / (grid - 1), v = -1.0 + 2.0 * j / (grid - 1);
      double c = chi_angle(u, v);
      if (density) c += chi2_term(*density, u, v, density_target, density_sd);
      if (c < best.chi2) best = {u, v, c};
    }
  return best;
}

BulkEvaluator dem_bulk_evaluator(const dem::Scenario& base, const dem::BulkTestOptions& test) {
  return [base, test](double mu_s, double mu_r, std::uint64_t seed) {
    dem::Scenario s = base;
    s.sand.particle_particle.friction = mu_s;
    s.sand.particle_particle.rolling_friction = mu_r;
    const std::clock_t c0 = std::clock();
    const dem::BulkTestResult r = dem::run_bulk_test(s, test, seed);
    BulkOutcome o;
    o.cpu_seconds = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
    o.problem = r.heap_problem;
    if (r.heap_problem.empty() && r.fit.n > 0) o.angle_deg = r.fit.angle_deg;
    if (r.bulk_density_kg_m3 > 0) o.density_kg_m3 = r.bulk_density_kg_m3;
    return o;
  };
}

CalibrationResult run_calibration(const dem::Scenario& base, const CalibrationOptions& options, const std::string& dir,
                                  const CalibrationProgressFn& progress, BulkEvaluator evaluate) {
  std::string err;
  if (!options.IsValid(&err)) throw InputError("calibrate-dem: " + err);
  if (!base.IsValid(&err)) throw InputError("calibrate-dem: scenario: " + err);
  CalibrationOptions o = options;
  o.test.method = o.method;
  CalibrationResult r;
  r.sand = base.sand.name;
  r.method = std::string(dem::to_string(o.method));
  r.shape = std::string(dem::to_string(base.shape));
  r.size_scale = base.sand.size_scale;
  const dem::MeasuredBulk m = dem::measured_bulk(dem::base_sand_name(base.sand.name));  // a calibrated preset: its base sand
  const bool plate = o.method == dem::BulkMethod::kDrawingPlate;
  auto or_table = [&](double given, double table, const char* what) {
    if (!std::isnan(given)) return given;
    if (!m.found) throw InputError(std::string("calibrate-dem: sand '") + base.sand.name + "' is not in Table 2: give " + what);
    return table;
  };
  r.target_angle_deg = or_table(o.target_angle_deg, plate ? m.plate_deg : m.funnel_deg, "--target-angle");
  r.target_angle_sd_deg = or_table(o.target_angle_sd_deg, plate ? m.plate_sd : m.funnel_sd, "--target-angle-sd");
  r.density_used = plate && o.use_density;
  if (r.density_used) {
    r.target_density_kg_m3 = or_table(o.target_density_kg_m3, m.density_kg_m3, "--target-density");
    r.target_density_sd = or_table(o.target_density_sd, m.density_sd, "--target-density-sd");
  }
  r.box = {o.static_lo, o.static_hi, o.rolling_lo, o.rolling_hi};
  r.table3_static = base.sand.particle_particle.friction;
  r.table3_rolling = base.sand.particle_particle.rolling_friction;
  r.table3_restitution = base.sand.particle_particle.restitution;
  if (!evaluate) evaluate = dem_bulk_evaluator(base, o.test);

  const fs::path runs_dir = fs::path(dir) / "runs";
  fs::create_directories(runs_dir);
  const int total = 9 * o.replicates + o.verify_replicates;
  int done = 0;
  auto one = [&](const std::string& key, double mu_s, double mu_r, std::uint64_t seed) {
    CalibrationRun run = cached_run(runs_dir, key, run_inputs(base, o.test, mu_s, mu_r, seed), mu_s, mu_r, seed, evaluate);
    run.cached ? ++r.runs_cached : ++r.runs_made;
    if (!run.cached) r.cpu_seconds += run.outcome.cpu_seconds;
    if (progress) progress(++done, total, run);
    return run;
  };
  // The 3 x 3 design (coded -1, 0, 1 in each friction), replicate k on bed seed seed + k at every point.
  std::vector<double> u, v, ya, ud, vd, yd;
  for (int p = 0; p < 9; ++p) {
    const double cu = p / 3 - 1.0, cv = p % 3 - 1.0;
    for (int k = 0; k < o.replicates; ++k) {
      CalibrationRun run = one("p" + std::to_string(p) + "_r" + std::to_string(k + 1), decoded(cu, o.static_lo, o.static_hi),
                               decoded(cv, o.rolling_lo, o.rolling_hi), o.seed + static_cast<std::uint64_t>(k));
      if (std::isfinite(run.outcome.angle_deg)) {
        u.push_back(cu), v.push_back(cv), ya.push_back(run.outcome.angle_deg);
      }
      if (std::isfinite(run.outcome.density_kg_m3)) {
        ud.push_back(cu), vd.push_back(cv), yd.push_back(run.outcome.density_kg_m3);
      }
      r.design.push_back(std::move(run));
    }
  }
  r.angle = fit_quadratic_surface(u, v, ya);
  if (r.density_used) {
    if (yd.size() < 7) throw SolverError("calibrate-dem: too few runs measured a bulk density to fit its surface");
    r.density = fit_quadratic_surface(ud, vd, yd);
  }
  const std::array<double, 2> prior = {std::clamp(coded(r.table3_static, o.static_lo, o.static_hi), -1.0, 1.0),
                                       std::clamp(coded(r.table3_rolling, o.rolling_lo, o.rolling_hi), -1.0, 1.0)};
  const QuadraticSurface* dens = r.density_used ? &r.density : nullptr;
  const SurfaceChoice c = choose_on_surfaces(r.angle, r.target_angle_deg, r.target_angle_sd_deg, dens,
                                             r.target_density_kg_m3, r.target_density_sd, prior);
  r.static_friction = decoded(c.u, o.static_lo, o.static_hi);
  r.rolling_friction = decoded(c.v, o.rolling_lo, o.rolling_hi);
  r.predicted_angle_deg = r.angle.value(c.u, c.v);
  r.predicted_density_kg_m3 = r.density_used ? r.density.value(c.u, c.v) : kNaN;

  // The choice's interval: the same choice on surfaces drawn from the coefficients' sampling distribution (the
  // two surfaces drawn independently: their residuals' correlation is not modelled).
  std::mt19937_64 rng(o.seed);
  std::vector<double> su, sv;
  for (int d = 0; d < o.draws; ++d) {
    const QuadraticSurface a = drawn(r.angle, rng);
    const QuadraticSurface dn = r.density_used ? drawn(r.density, rng) : QuadraticSurface{};
    const SurfaceChoice cd = choose_on_surfaces(a, r.target_angle_deg, r.target_angle_sd_deg, r.density_used ? &dn : nullptr,
                                                r.target_density_kg_m3, r.target_density_sd, prior, 101);
    su.push_back(decoded(cd.u, o.static_lo, o.static_hi));
    sv.push_back(decoded(cd.v, o.rolling_lo, o.rolling_hi));
  }
  auto pct = [](std::vector<double> x, double q) {
    std::sort(x.begin(), x.end());
    const double pos = q * static_cast<double>(x.size() - 1);
    const auto i = static_cast<std::size_t>(pos);
    return i + 1 < x.size() ? x[i] + (pos - static_cast<double>(i)) * (x[i + 1] - x[i]) : x.back();
  };
  r.static_lo95 = pct(su, 0.025), r.static_hi95 = pct(su, 0.975);
  r.rolling_lo95 = pct(sv, 0.025), r.rolling_hi95 = pct(sv, 0.975);

  // Non-uniqueness: every grid set whose angle matches at 95 %, and the contour angle = target.
  const int g = 201;
  int matched = 0;
  r.match_static_min = r.match_rolling_min = INFINITY;
  r.match_static_max = r.match_rolling_max = -INFINITY;
  for (int i = 0; i < g; ++i)
    for (int j = 0; j < g; ++j) {
      const double cu = -1.0 + 2.0 * i / (g - 1), cv = -1.0 + 2.0 * j / (g - 1);
      if (chi2_term(r.angle, cu, cv, r.target_angle_deg, r.target_angle_sd_deg) > kChi2OneDof95) continue;
      ++matched;
      const double ms = decoded(cu, o.static_lo, o.static_hi), mr = decoded(cv, o.rolling_lo, o.rolling_hi);
      r.match_static_min = std::min(r.match_static_min, ms), r.match_static_max = std::max(r.match_static_max, ms);
      r.match_rolling_min = std::min(r.match_rolling_min, mr), r.match_rolling_max = std::max(r.match_rolling_max, mr);
    }
  r.match_share = static_cast<double>(matched) / (g * g);
  if (matched == 0) r.match_static_min = r.match_static_max = r.match_rolling_min = r.match_rolling_max = kNaN;
  for (int i = 0; i < 21; ++i) {  // static for each of 21 rolling values
    const double cv = -1.0 + 2.0 * i / 20.0;
    for (double cu : contour_u_at(r.angle, cv, r.target_angle_deg))
      r.contour.push_back({decoded(cu, o.static_lo, o.static_hi), decoded(cv, o.rolling_lo, o.rolling_hi)});
  }

  // Confirmation on beds the surfaces never saw.
  std::vector<double> va, vdn;
  for (int k = 0; k < o.verify_replicates; ++k) {
    CalibrationRun run = one("verify_r" + std::to_string(k + 1), r.static_friction, r.rolling_friction,
                             o.seed + 1000 + static_cast<std::uint64_t>(k));
    va.push_back(run.outcome.angle_deg);
    vdn.push_back(run.outcome.density_kg_m3);
    r.verification.push_back(std::move(run));
  }
  const MeanInterval ia = mean_t_interval(va), id = mean_t_interval(vdn);
  if (o.verify_replicates > 0 && ia.n == 0)
    throw SolverError("calibrate-dem: no confirmation run at static " + sig(r.static_friction) + ", rolling " +
                      sig(r.rolling_friction) + " gave an angle of stability");
  r.verify_angle_mean = ia.mean, r.verify_angle_lo = ia.lo, r.verify_angle_hi = ia.hi;
  r.verify_density_mean = id.mean, r.verify_density_lo = id.lo, r.verify_density_hi = id.hi;
  return r;
}

bool CalibrationResult::angle_resolved() const {
  return std::isfinite(verify_angle_lo) && std::isfinite(verify_angle_hi) && verify_angle_lo <= target_angle_deg &&
         target_angle_deg <= verify_angle_hi && verify_angle_hi - verify_angle_mean <= kAngleResolvedHalfWidthDeg &&
         verify_angle_mean - verify_angle_lo <= kAngleResolvedHalfWidthDeg;
}

nlohmann::json CalibrationResult::to_json() const {
  auto surface = [](const QuadraticSurface& s) {
    nlohmann::json cov = nlohmann::json::array();
    for (const auto& row : s.cov) cov.push_back(row);
    return nlohmann::json{{"coefficients", s.b}, {"terms", {"1", "u", "v", "u^2", "v^2", "u v"}},
                          {"covariance", cov},   {"residual_sd", s.residual_sd},
                          {"r2", s.r2},          {"n", s.n},
                          {"points", s.points},  {"lack_of_fit_F", num(s.lof_F)},
                          {"lack_of_fit_p", s.lof_p}};
  };
  auto runs = [](const std::vector<CalibrationRun>& v) {
    nlohmann::json a = nlohmann::json::array();
    for (const auto& x : v)
      a.push_back({{"key", x.key},
                   {"static_friction", x.static_friction},
                   {"rolling_friction", x.rolling_friction},
                   {"seed", x.seed},
                   {"outcome", outcome_json(x.outcome)},
                   {"cached", x.cached}});
    return a;
  };
  nlohmann::json contour_j = nlohmann::json::array();
  for (const auto& p : contour) contour_j.push_back({{"static_friction", p[0]}, {"rolling_friction", p[1]}});
  nlohmann::json j = {
      {"sand", sand},
      {"method", method},
      {"shape", shape},
      {"size_scale", size_scale},
      {"coded_variables", "u = (2 static - (lo + hi)) / (hi - lo), v likewise for rolling"},
      {"box", {{"static", {box[0], box[1]}}, {"rolling", {box[2], box[3]}}}},
      {"targets",
       {{"angle_deg", target_angle_deg}, {"angle_sd_deg", target_angle_sd_deg},
        {"density_kg_m3", density_used ? num(target_density_kg_m3) : nlohmann::json(nullptr)},
        {"density_sd", density_used ? num(target_density_sd) : nlohmann::json(nullptr)},
        {"density_used", density_used}}},
      {"surfaces", {{"angle_deg", surface(angle)}}},
      {"calibrated",
       {{"static_friction", static_friction},
        {"static_friction_95", {static_lo95, static_hi95}},
        {"rolling_friction", rolling_friction},
        {"rolling_friction_95", {rolling_lo95, rolling_hi95}},
        {"restitution", table3_restitution},
        {"predicted_angle_deg", predicted_angle_deg},
        {"predicted_density_kg_m3", num(predicted_density_kg_m3)}}},
      {"non_uniqueness",
       {{"share_of_box_matching_angle", match_share},
        {"static_range", {num(match_static_min), num(match_static_max)}},
        {"rolling_range", {num(match_rolling_min), num(match_rolling_max)}},
        {"contour", contour_j}}},
      {"confirmation",
       {{"angle_deg", num(verify_angle_mean)},
        {"angle_95", {num(verify_angle_lo), num(verify_angle_hi)}},
        {"angle_error_deg", num(verify_angle_mean - target_angle_deg)},
        {"density_kg_m3", num(verify_density_mean)},
        {"density_95", {num(verify_density_lo), num(verify_density_hi)}},
        {"angle_resolved", angle_resolved()},
        {"runs", runs(verification)}}},
      {"table3", {{"static_friction", table3_static}, {"rolling_friction", table3_rolling}, {"restitution", table3_restitution}}},
      {"design", runs(design)},
      {"dem_runs", {{"total", static_cast<int>(design.size() + verification.size())}, {"made", runs_made}, {"cached", runs_cached}}},
      {"cpu_seconds", cpu_seconds}};
  if (density_used) j["surfaces"]["density_kg_m3"] = surface(density);
  return j;
}

}  // namespace terrafit::study
