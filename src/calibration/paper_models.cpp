// The seed paper's models (Han et al., Energies 2020, 13, 1867) and Bekker's, as fits on the generic engine.
// Equations, units and decisions: docs/models.md. Every model function here has an analytic gradient.
#include <algorithm>
#include <atomic>
#include <cassert>
#include <cmath>
#include <exception>
#include <set>
#include <thread>

#include "calibration/internal.h"
#include "terrafit/error.h"
#include "terrafit/geometry/foot_json.h"
#include "terrafit/io/number_format.h"

namespace terrafit::calibration {

using nlohmann::json;

namespace {

json curve_context(const Curve& c, const geometry::Foot& foot) {
  json j = {{"foot", geometry::foot_to_json(foot)}, {"medium", c.meta.medium}, {"source", c.meta.source},
            {"curve_foot", c.meta.foot}, {"n_replicates", c.n_replicates}};
  // The bed's depth bounds every prediction from this fit (docs/predict.md); kept when the file states it.
  if (c.meta.bed_depth_m > 0) j["bed_depth_m"] = c.meta.bed_depth_m;
  return j;
}

Parameter make_param(const std::string& name, double value, const std::string& unit, double lo = -kInf,
                     double hi = kInf, bool vary = true) {
  Parameter p;
  p.name = name;
  p.value = value;
  p.unit = unit;
  p.min = lo;
  p.max = hi;
  p.vary = vary;
  return p;
}

bool wants_sd(const ModelOptions& o) { return o.fit.weights == WeightKind::kSd; }

// --- Model functions: the registry's equations (include/terrafit/models/), with the hand gradients of the fast
// path below (checked against the registry's autodiff gradients, tests/calibration/test_autodiff_gradients.cpp).

const models::ModelDefinition& kPressureSinkageDef = models::definition(models::ModelKind::kPressureSinkage);

// d/dp of P = K z^n ; p = {K, n} (also the area law's a z^b)
void power_grad(double z, const double* p, const models::PointInputs&, double* g) {
  if (!(z > 0)) {
    g[0] = g[1] = 0;
    return;
  }
  const double lz = std::log(z), zn = std::exp(p[1] * lz);
  g[0] = zn;
  g[1] = p[0] * zn * lz;
}

// d/dp of F = A K z^n for an area A (a flat foot's constant one, or a joint feet fit's A_g(z)) ; p = {K, n}
void area_force_grad(double z, const double* p, const models::PointInputs& in, double* g) {
  power_grad(z, p, in, g);
  g[0] *= in.area_m2;
  g[1] *= in.area_m2;
}

// d/dp of the revised model (curved feet) ; p = {K, n, a, b, Z_t}
void revised_grad(double z, const double* p, const models::PointInputs&, double* g) {
  for (int k = 0; k < 5; ++k) g[k] = 0;
  if (!(z > 0)) return;
  const double K = p[0], n = p[1], a = p[2], b = p[3], zt = p[4], lz = std::log(z);
  if (z <= zt) {
    const double zb = std::exp((n + b) * lz), f = a * K * zb;
    g[0] = a * zb;
    g[1] = f * lz;
    g[2] = K * zb;
    g[3] = f * lz;
  } else {
    const double ztb = std::exp(b * std::log(zt)), zn = std::exp(n * lz), f = a * ztb * K * zn;
    g[0] = a * ztb * zn;
    g[1] = f * lz;
    g[2] = ztb * K * zn;
    g[3] = f * std::log(zt);
    g[4] = f * b / zt;
  }
}

// d/dp of Bekker's p = (k_c / b + k_phi) z^n ; p = {k_c, k_phi, n}, b = in.width_m
void bekker_grad(double z, const double* p, const models::PointInputs& in, double* d) {
  d[0] = d[1] = d[2] = 0;
  if (!(z > 0)) return;
  const double b = in.width_m, lz = std::log(z), zn = std::exp(p[2] * lz);
  d[0] = zn / b;
  d[1] = zn;
  d[2] = (p[0] / b + p[1]) * zn * lz;
}

// A registry model as the engine's value and gradient, with each point's inputs from inputs(z, group): the
// equation once (ModelDefinition::value), the hand gradient where there is one, else the autodiff one.
struct ModelFns {
  ModelValue value;
  ModelGradient gradient;
};
template <typename Inputs>
ModelFns functions(const models::ModelDefinition& def, Inputs inputs) {
  const auto value = def.value;
  const detail::HandGradient hand = detail::hand_gradient(def);
  const auto gradient = hand ? hand : def.gradient;
  return {[value, inputs](double z, int g, const double* p) { return value(z, p, inputs(z, g)); },
          [gradient, inputs](double z, int g, const double* p, double* d) { gradient(z, p, inputs(z, g), d); }};
}
// Models whose points need no inputs.
ModelFns functions(const models::ModelDefinition& def) {
  return functions(def, [](double, int) { return models::PointInputs{}; });
}
// A constant area A for every point (the revised model on a flat foot).
ModelFns constant_area_functions(double area) {
  const auto& def = *models::find_model(models::RevisedConstantArea::kName, models::RevisedConstantArea::kVariant);
  return functions(def, [area](double, int) {
    models::PointInputs in;
    in.area_m2 = area;
    return in;
  });
}
// Bekker: the plate width of each point's group.
ModelFns bekker_functions(std::vector<double> widths) {
  return functions(models::definition(models::ModelKind::kBekker), [widths](double, int g) {
    models::PointInputs in;
    in.width_m = widths.at(static_cast<std::size_t>(g));
    return in;
  });
}
// Several feet: the exact A_g(z) of each point's foot.
ModelFns feet_functions(std::vector<geometry::Foot> feet) {
  return functions(*models::find_model(models::FeetJoint::kName), [feet](double z, int g) {
    models::PointInputs in;
    in.area_m2 = feet.at(static_cast<std::size_t>(g)).cross_section_m2(z);
    return in;
  });
}

// A parameter of a model at its start value: name, unit, bounds and whether it varies from the definition.
Parameter param_of(const models::ModelDefinition& def, std::string_view name, double value) {
  const int i = def.parameter_index(name);
  assert(i >= 0 && "a parameter the model defines");
  const models::ParameterSpec& s = def.parameters[static_cast<std::size_t>(i)];
  return make_param(std::string(s.name), value, std::string(s.unit), s.min, s.max, s.vary);
}

// One node of the revised model's Z_t profile without the general engine: Z_t, a, b fixed, so
// F_i = K c_i Z_i^n with c_i = a Z_i^b (Z_i <= Z_t) or a Z_t^b, a two-parameter least-squares problem in
// (K, n) solved by Levenberg-Marquardt on its analytic 2 x 2 normal equations (d/dK = c Z^n,
// d/dn = F ln Z), one pass of exp per trial point. Unweighted and without robust loss only (the caller
// checks). Converged when the undamped Gauss-Newton step delta from the current point is <= 1e-10 relative
// in K and in n (the fast path's certificate rule, power_fit.cpp), or when the decrease of chi^2 it
// predicts, delta^T J^T r, is
// <= cost_tolerance chi^2: chi^2 is then at its minimum to that relative precision, the rule by which the
// general engine stops a node (its function_tolerance, 1e-12 for the nodes). The second rule is needed:
// K and n of the revised model are strongly correlated, and near the optimum the rounding of J^T r alone
// keeps the step above 1e-10 while no step lowers chi^2 any more. False (the caller then runs fit_generic
// for the node) if K leaves (0, inf), a value is not finite, or `max_iterations` pass first.
// lz[i] = ln x[i], zb[i] = x[i]^b.
struct RevisedNode {
  double K = kNaN, n = kNaN, chi2 = kNaN;
  int iterations = 0;
};
bool revised_profile_node(const DataSet& d, const std::vector<double>& lz, const std::vector<double>& zb,
                          double a, double b, double zt, double K0, double n0, int max_iterations,
                          double cost_tolerance, RevisedNode* out) {
  const std::size_t m = d.y.size();
  thread_local std::vector<double> c, zn, zn_trial;
  c.resize(m);
  zn.resize(m);
  zn_trial.resize(m);
  const double ztb = std::exp(b * std::log(zt));
  for (std::size_t i = 0; i < m; ++i) c[i] = d.x[i] <= zt ? a * zb[i] : a * ztb;
  auto powers = [&](double e, std::vector<double>& v) {
    for (std::size_t i = 0; i < m; ++i) v[i] = std::exp(e * lz[i]);
  };
  auto chi2_at = [&](double k, const std::vector<double>& v) {
    double s = 0.0;
    for (std::size_t i = 0; i < m; ++i) {
      const double r = d.y[i] - k * c[i] * v[i];
      s += r * r;
    }
    return s;
  };
  double K = K0, n = n0;
  if (!(K > 0) || !std::isfinite(n)) return false;
  powers(n, zn);
  double cost = chi2_at(K, zn);
  // LM damping, relative to diag(J^T J) (Marquardt's scaling). Its start only sets how cautious the first
  // step is: from a good start (the previous node) 1e-3 makes it a Gauss-Newton step to 0.1 %.
  double mu = 1e-3;
  for (int it = 0; it < max_iterations; ++it) {
    if (!std::isfinite(cost)) return false;
    double a00 = 0, a01 = 0, a11 = 0, b0 = 0, b1 = 0;
    for (std::size_t i = 0; i < m; ++i) {
      const double g0 = c[i] * zn[i], f = K * g0, g1 = f * lz[i], r = d.y[i] - f;
      a00 += g0 * g0;
      a01 += g0 * g1;
      a11 += g1 * g1;
      b0 += g0 * r;
      b1 += g1 * r;
    }
    const double det = a00 * a11 - a01 * a01;
    if (!(a00 > 0) || !(a11 > 0) || !(det > 0) || !std::isfinite(det)) return false;
    const double gK = (a11 * b0 - a01 * b1) / det, gn = (a00 * b1 - a01 * b0) / det;
    const bool small_step = std::fabs(gK) <= 1e-10 * K && std::fabs(gn) <= 1e-10 * std::fabs(n);
    if (small_step || gK * b0 + gn * b1 <= cost_tolerance * cost) {
      out->K = K;
      out->n = n;
      out->chi2 = cost;
      out->iterations = it;
      return true;
    }
    // Damped steps until one lowers chi^2 (then relax the damping, as LM does).
    bool accepted = false;
    while (!accepted) {
      const double d00 = a00 * (1.0 + mu), d11 = a11 * (1.0 + mu), dd = d00 * d11 - a01 * a01;
      const double dK = (d11 * b0 - a01 * b1) / dd, dn = (d00 * b1 - a01 * b0) / dd;
      const double Kt = K + dK, nt = n + dn;
      if (Kt > 0 && std::isfinite(nt)) {
        powers(nt, zn_trial);
        const double ct = chi2_at(Kt, zn_trial);
        if (ct <= cost) {
          K = Kt;
          n = nt;
          cost = ct;
          zn.swap(zn_trial);
          mu = std::max(mu / 3.0, 1e-15);
          accepted = true;
          break;
        }
      }
      mu *= 4.0;
      // Damping this large (steps ~1e-16 of Gauss-Newton's) means that no step lowers chi^2 although
      // neither rule above holds: not certifiable here.
      if (mu > 1e16) return false;
    }
  }
  return false;
}

// Pressure points of one curve: P = pressure_Pa, or F / A(z) where A(z) > 0. Appends to `d` with group `g`
// (g < 0: a single-curve fit, no group recorded).
int append_pressure_points(const Curve& c, const geometry::Foot& foot, bool sd, int g, DataSet& d,
                           const std::string& what) {
  c.validate(what);
  if (!c.has_pressure() && !c.has_force()) throw InputError(what + ": needs a force or a pressure column");
  if (sd && !(c.has_pressure() ? !c.sd_Pa.empty() : c.has_sd()))
    throw InputError(what + ": weights 'sd' need an SD column (sd_N or sd_kPa/sd_Pa)");
  int skipped = 0;
  d.x.reserve(d.x.size() + c.size());
  d.y.reserve(d.y.size() + c.size());
  if (g >= 0) d.group.reserve(d.group.size() + c.size());
  for (std::size_t i = 0; i < c.size(); ++i) {
    const double z = c.depth_m[i];
    double area = 1.0;
    if (!c.has_pressure()) area = foot.cross_section_m2(z);
    if (!(z > 0) || !(area > 0)) {
      ++skipped;
      continue;
    }
    d.x.push_back(z);
    d.y.push_back(c.has_pressure() ? c.pressure_Pa[i] : c.force_N[i] / area);
    if (sd) d.sigma.push_back(c.has_pressure() ? c.sd_Pa[i] : c.sd_N[i] / area);
    if (g >= 0) d.group.push_back(g);
  }
  return skipped;
}

void power_guess(const DataSet& d, double* K, double* n) {
  double c0, c1;
  if (detail::loglog_fit(d.x, d.y, &c0, &c1)) {
    *K = std::exp(c0);
    *n = c1;
  } else {
    double sy = 0, sx = 0;
    for (std::size_t i = 0; i < d.x.size(); ++i) {
      sy += d.y[i];
      sx += d.x[i];
    }
    *K = sx > 0 ? std::max(sy / sx, 1e-12) : 1.0;
    *n = 1.0;
  }
  if (!std::isfinite(*K) || *K <= 0) *K = 1.0;
  if (!std::isfinite(*n)) *n = 1.0;
}

void require_points(const DataSet& d, std::size_t k, const std::string& what) {
  if (d.x.size() <= k)
    throw InputError(what + ": " + std::to_string(d.x.size()) + " usable points (Z > 0, A(Z) > 0) for " +
                     std::to_string(k) + " parameters; need more points than parameters");
}

void depth_context(FitResult& r, int skipped) {
  if (!r.x.empty()) {
    const auto [lo, hi] = std::minmax_element(r.x.begin(), r.x.end());
    r.context["depth_range_m"] = json::array({*lo, *hi});
  }
  r.context["skipped_points"] = skipped;
}

// Area law A = a z^b on given points.
FitResult fit_area_points(DataSet d, const ModelOptions& options, const std::string& what) {
  require_points(d, 2, what);
  const models::ModelDefinition& def = models::definition(models::ModelKind::kArea);
  std::vector<Parameter> ps = {param_of(def, "a", 1.0), param_of(def, "b", 1.0)};
  // A = a Z^b is the power law of the fast path (pressure-sinkage's, docs/statistics.md "Fast path"), with the
  // same bounds; what it cannot certify (a flat foot's constant area: chi^2 = 0) goes the general way.
  FitResult r;
  if (!detail::fit_power_law_full(std::string(def.name), ps, d, options.fit, &r)) {
    power_guess(d, &ps[0].value, &ps[1].value);
    const ModelFns f = functions(def);
    r = fit_generic(std::string(def.name), ps, d, f.value, f.gradient, options.fit);
  }
  r.target = "area_m2";
  return r;
}

}  // namespace

std::pair<double, double> guess_power_law(const std::vector<double>& x, const std::vector<double>& y) {
  DataSet d;
  d.x = x;
  d.y = y;
  double c, e;
  power_guess(d, &c, &e);
  return {c, e};
}

FitResult fit_pressure_sinkage(const Curve& curve, const geometry::Foot& foot, const ModelOptions& options) {
  foot.validate();
  DataSet d;
  const int skipped = append_pressure_points(curve, foot, wants_sd(options), -1, d, "pressure-sinkage fit");
  require_points(d, 2, "pressure-sinkage fit");
  // The power-law fast path when its conditions hold and it certifies its estimate (docs/statistics.md,
  // "Fast path"; it makes its own start, so the start values below are only computed for the general path);
  // otherwise, and always for weights, robust losses and bounds, the general Ceres path.
  const models::ModelDefinition& def = kPressureSinkageDef;
  std::vector<Parameter> ps = {param_of(def, "K", 1.0), param_of(def, "n", 1.0)};
  const std::string name(def.name);
  FitResult r;
  if (!detail::fit_power_law_full(name, ps, d, options.fit, &r)) {
    power_guess(d, &ps[0].value, &ps[1].value);
    const ModelFns f = functions(def);
    r = fit_generic(name, ps, d, f.value, f.gradient, options.fit);
  }
  r.target = std::string(def.target);
  r.context = curve_context(curve, foot);
  r.context["pressure_from"] = curve.has_pressure() ? "pressure column" : "force / exact A(Z) of the foot";
  depth_context(r, skipped);
  return r;
}

std::vector<FitResult> fit_pressure_sinkage_batch(const std::vector<Curve>& curves, const geometry::Foot& foot,
                                                  const ModelOptions& options, int threads) {
  if (threads < 1) throw InputError("pressure-sinkage batch: threads must be >= 1");
  foot.validate();
  std::vector<FitResult> out(curves.size());
  const std::size_t t = std::min<std::size_t>(static_cast<std::size_t>(threads), std::max<std::size_t>(1, curves.size()));
  std::vector<std::exception_ptr> errors(t);
  std::vector<std::size_t> failed_at(t, curves.size());  // index of the curve whose fit threw, per thread
  // Blocks of kBlock consecutive curves handed out by one atomic counter: a thread the OS deschedules (the
  // machine is shared) no longer holds a fixed half of the work hostage, and consecutive curves keep each
  // thread's reads and writes sequential. 16 fits (~0.4 ms) per fetch_add make the counter's cost nil.
  constexpr std::size_t kBlock = 16;
  std::atomic<std::size_t> next{0};
  // After a throw no new block is handed out; blocks before the failing curve's were handed out earlier and
  // are finished, so the error rethrown below is always that of the first failing curve in input order.
  auto work = [&](std::size_t k) {
    std::size_t i = 0;
    try {
      for (;;) {
        const std::size_t begin = next.fetch_add(kBlock, std::memory_order_relaxed);
        if (begin >= curves.size()) break;
        const std::size_t end = std::min(curves.size(), begin + kBlock);
        for (i = begin; i < end; ++i) out[i] = fit_pressure_sinkage(curves[i], foot, options);
      }
    } catch (...) {
      errors[k] = std::current_exception();
      failed_at[k] = i;
      next.store(curves.size(), std::memory_order_relaxed);
    }
  };
  std::vector<std::thread> pool;
  for (std::size_t k = 1; k < t; ++k) pool.emplace_back(work, k);
  work(0);
  for (auto& th : pool) th.join();
  std::size_t first = t;
  for (std::size_t k = 0; k < t; ++k)
    if (errors[k] && (first == t || failed_at[k] < failed_at[first])) first = k;
  if (first < t) std::rethrow_exception(errors[first]);
  return out;
}

FitResult fit_area_law(const geometry::Foot& foot, int n_points, const ModelOptions& options) {
  foot.validate();
  if (n_points < 3) throw InputError("area-law fit: n_points must be >= 3");
  double zt = std::isfinite(options.zt_m) ? options.zt_m : foot.transition_depth_m();
  if (!(zt > 0)) zt = foot.thickness_m;
  if (!(zt > 0)) throw InputError("area-law fit: the fit range Z_t must be positive");
  DataSet d;
  for (int i = 1; i <= n_points; ++i) {
    const double z = zt * i / n_points;
    d.x.push_back(z);
    d.y.push_back(foot.cross_section_m2(z));
  }
  ModelOptions o = options;
  o.fit.weights = WeightKind::kNone;
  o.fit.absolute_sigma = false;
  FitResult r = fit_area_points(d, o, "area-law fit");
  r.context = {{"foot", geometry::foot_to_json(foot)}, {"source", "exact cross-section A(Z) of the foot"},
               {"zt_m", zt}, {"n_samples", n_points}};
  depth_context(r, 0);
  return r;
}

FitResult fit_area_law(const std::vector<double>& depth_m, const std::vector<double>& area_m2,
                       const ModelOptions& options) {
  if (depth_m.size() != area_m2.size()) throw InputError("area-law fit: depth and area differ in length");
  DataSet d;
  int skipped = 0;
  for (std::size_t i = 0; i < depth_m.size(); ++i) {
    if (!std::isfinite(depth_m[i]) || !std::isfinite(area_m2[i]))
      throw InputError("area-law fit: point " + std::to_string(i) + " is not finite");
    if (std::isfinite(options.zt_m) && depth_m[i] > options.zt_m) {
      ++skipped;
      continue;
    }
    if (!(depth_m[i] > 0) || !(area_m2[i] > 0)) {
      ++skipped;
      continue;
    }
    d.x.push_back(depth_m[i]);
    d.y.push_back(area_m2[i]);
  }
  ModelOptions o = options;
  o.fit.weights = WeightKind::kNone;
  o.fit.absolute_sigma = false;
  FitResult r = fit_area_points(d, o, "area-law fit");
  r.context = {{"source", "given areas"}};
  if (std::isfinite(options.zt_m)) r.context["zt_m"] = options.zt_m;
  depth_context(r, skipped);
  return r;
}

FitResult fit_revised(const Curve& curve, const geometry::Foot& foot, const ModelOptions& options) {
  foot.validate();
  curve.validate("revised-model fit");
  if (!curve.has_force()) throw InputError("revised-model fit: needs a force column (force_N)");
  const bool sd = wants_sd(options);
  if (sd && !curve.has_sd()) throw InputError("revised-model fit: weights 'sd' need an sd_N column");
  DataSet d;
  int skipped = 0;
  for (std::size_t i = 0; i < curve.size(); ++i) {
    if (!(curve.depth_m[i] > 0)) {
      ++skipped;
      continue;
    }
    d.x.push_back(curve.depth_m[i]);
    d.y.push_back(curve.force_N[i]);
    if (sd) d.sigma.push_back(curve.sd_N[i]);
  }
  // Start values from the pressure on the exact area (log-log line).
  DataSet pd;
  for (std::size_t i = 0; i < d.x.size(); ++i) {
    const double a = foot.cross_section_m2(d.x[i]);
    if (a > 0) {
      pd.x.push_back(d.x[i]);
      pd.y.push_back(d.y[i] / a);
    }
  }
  double K, n;
  power_guess(pd, &K, &n);
  const std::string name(models::to_string(models::ModelKind::kRevised));
  json ctx = curve_context(curve, foot);
  if (!foot.variable_area()) {
    // Constant cross-section: F = K A Z^n (Table 6, second row).
    require_points(d, 2, "revised-model fit");
    const double area = foot.full_area_m2();
    const models::ModelDefinition& flat = *models::find_model(name, models::RevisedConstantArea::kVariant);
    std::vector<Parameter> ps = {param_of(flat, "K", K), param_of(flat, "n", n)};
    const ModelFns f = constant_area_functions(area);
    FitResult r = fit_generic(name, ps, d, f.value, f.gradient, options.fit);
    r.target = "force_N";
    r.context = ctx;
    r.context["variant"] = "constant cross-section: F = K A Z^n";
    r.context["area_m2"] = area;
    r.context["zt_mode"] = "none";
    depth_context(r, skipped);
    return r;
  }
  // Variable cross-section: area law from the foot's exact A(Z) (or as given), then K, n on the force.
  double a = options.area_a, b = options.area_b;
  std::string area_source = "given";
  if (!(std::isfinite(a) && std::isfinite(b))) {
    ModelOptions ao;
    ao.zt_m = foot.transition_depth_m();
    const FitResult af = fit_area_law(foot, 200, ao);
    a = af.value("a");
    b = af.value("b");
    area_source = "fitted to the exact A(Z) on (0, thickness]";
  }
  const bool auto_zt = options.zt_mode == ZtMode::kAuto;
  double zt = std::isfinite(options.zt_m) ? options.zt_m : foot.transition_depth_m();
  if (!(zt > 0)) throw InputError("revised-model fit: Z_t must be positive");
  require_points(d, auto_zt ? 3 : 2, "revised-model fit");
  const models::ModelDefinition& curved = models::definition(models::ModelKind::kRevised);
  const ModelFns rf = functions(curved);
  auto params_at = [&](double K0, double n0, double zt0, bool vary_zt, double lo, double hi) {
    std::vector<Parameter> ps{param_of(curved, "K", K0), param_of(curved, "n", n0), param_of(curved, "a", a),
                              param_of(curved, "b", b), param_of(curved, "Z_t", zt0)};
    ps[4].min = lo;
    ps[4].max = hi;
    ps[4].vary = vary_zt;
    return ps;
  };
  FitResult r;
  if (!auto_zt) {
    r = fit_generic(name, params_at(K, n, zt, false, -kInf, kInf), d, rf.value, rf.gradient, options.fit);
  } else {
    // Profile of chi^2 over a Z_t grid (K, n refitted at each node), then a refinement with Z_t free.
    std::vector<double> zs = d.x;
    std::sort(zs.begin(), zs.end());
    const double t = foot.transition_depth_m();
    const double lo = std::max(0.5 * t, zs[std::min<std::size_t>(3, zs.size() - 1)]);
    const double hi = std::min(1.5 * t, zs[zs.size() - std::min<std::size_t>(4, zs.size())]);
    if (!(hi > lo))
      throw InputError(
          "revised-model fit: --zt auto needs data on both sides of the breakpoint (depth range " +
          io::number::significant_unsigned_nan(zs.front(), 6) + " .. " +
          io::number::significant_unsigned_nan(zs.back(), 6) + " m)");
    const int nodes = 41;
    json prof_z = json::array(), prof_c = json::array();
    double best = kInf, best_zt = zt, bK = K, bn = n;
    // The nodes only rank chi^2: a relative cost change of 1e-12 is ample for that (the refinement below runs
    // with the caller's tolerances), and it saves about a third of the profile's time.
    FitOptions node_options = options.fit;
    node_options.function_tolerance = std::max(node_options.function_tolerance, 1e-12);
    // Unweighted least squares: each node is a two-parameter problem solved in closed-form passes
    // (revised_profile_node), warm-started from the previous node; a node it cannot certify, and every node
    // of a weighted or robust fit, goes through the general engine as before.
    const bool fast_nodes =
        options.fit.allow_fast_path && d.sigma.empty() && options.fit.loss == LossKind::kNone;
    std::vector<double> lz, zb;
    if (fast_nodes) {
      lz.resize(d.x.size());
      zb.resize(d.x.size());
      for (std::size_t i = 0; i < d.x.size(); ++i) {
        lz[i] = std::log(d.x[i]);
        zb[i] = std::exp(b * lz[i]);
      }
    }
    double wK = K, wn = n;  // warm start: the previous node's estimate
    for (int i = 0; i < nodes; ++i) {
      const double zi = lo + (hi - lo) * i / (nodes - 1);
      RevisedNode node;
      if (fast_nodes && revised_profile_node(d, lz, zb, a, b, zi, wK, wn, node_options.max_iterations,
                                             node_options.function_tolerance, &node)) {
        wK = node.K;
        wn = node.n;
      } else {
        FitResult pf =
            fit_generic(name, params_at(K, n, zi, false, -kInf, kInf), d, rf.value, rf.gradient, node_options);
        node.chi2 = pf.statistics.chi2;
        if (pf.statistics.converged) {  // else not a candidate (node.K stays NaN)
          node.K = pf.value("K");
          node.n = pf.value("n");
        }
      }
      prof_z.push_back(zi);
      prof_c.push_back(node.chi2);
      if (std::isfinite(node.K) && node.chi2 < best) {
        best = node.chi2;
        best_zt = zi;
        bK = node.K;
        bn = node.n;
      }
    }
    r = fit_generic(name, params_at(bK, bn, best_zt, true, lo, hi), d, rf.value, rf.gradient, options.fit);
    if (r.statistics.chi2 > best * (1 + 1e-9))
      r.warnings.push_back("refinement of Z_t did not improve on the profile minimum (chi2 " +
                           io::number::significant_unsigned_nan(r.statistics.chi2, 6) + " vs " +
                           io::number::significant_unsigned_nan(best, 6) + ")");
    ctx["zt_profile"] = {{"zt_m", prof_z}, {"chi2", prof_c}, {"best_zt_m", best_zt}, {"range_m", {lo, hi}}};
  }
  r.target = "force_N";
  r.context.update(ctx);
  r.context["variant"] = "variable cross-section: F = a K Z^(n+b) (Z <= Z_t), a Z_t^b K Z^n (Z > Z_t)";
  r.context["zt_mode"] = auto_zt ? "auto" : "fixed";
  r.context["area_law"] = {{"a", a}, {"b", b}, {"source", area_source}};
  depth_context(r, skipped);
  return r;
}

FitResult fit_bekker(const std::vector<Curve>& curves, const std::vector<double>& widths_m,
                     const ModelOptions& options) {
  if (curves.size() != widths_m.size()) throw InputError("Bekker fit: one plate width per curve is needed");
  std::set<double> distinct;
  for (double b : widths_m) {
    if (!(b > 0) || !std::isfinite(b)) throw InputError("Bekker fit: plate widths must be positive and finite");
    distinct.insert(b);
  }
  if (distinct.size() < 2)
    throw InputError("Bekker fit: k_c and k_phi are only separable with plates of at least two widths (found " +
                     std::to_string(distinct.size()) + ")");
  const bool sd = wants_sd(options);
  DataSet d;
  int skipped = 0;
  for (std::size_t c = 0; c < curves.size(); ++c) {
    const Curve& cv = curves[c];
    const std::string what = "Bekker fit, curve " + std::to_string(c) + (cv.replicate.empty() ? "" : " (" + cv.replicate + ")");
    cv.validate(what);
    if (!cv.has_pressure()) throw InputError(what + ": needs a pressure column (pressure_Pa/kPa/MPa)");
    if (sd && cv.sd_Pa.empty()) throw InputError(what + ": weights 'sd' need a pressure SD column");
    for (std::size_t i = 0; i < cv.size(); ++i) {
      if (!(cv.depth_m[i] > 0)) {
        ++skipped;
        continue;
      }
      d.x.push_back(cv.depth_m[i]);
      d.y.push_back(cv.pressure_Pa[i]);
      if (sd) d.sigma.push_back(cv.sd_Pa[i]);
      d.group.push_back(static_cast<int>(c));
    }
    d.group_names.push_back(cv.replicate.empty() ? "plate " + std::to_string(c) : cv.replicate);
  }
  require_points(d, 3, "Bekker fit");
  // Start: n from the pooled log-log line, then k_c, k_phi by linear least squares at that n.
  double K0, n0;
  power_guess(d, &K0, &n0);
  Eigen::Matrix2d m = Eigen::Matrix2d::Zero();
  Eigen::Vector2d rhs = Eigen::Vector2d::Zero();
  for (std::size_t i = 0; i < d.x.size(); ++i) {
    const double zn = std::exp(n0 * std::log(d.x[i]));
    const Eigen::Vector2d u(zn / widths_m[static_cast<std::size_t>(d.group[i])], zn);
    m += u * u.transpose();
    rhs += u * d.y[i];
  }
  Eigen::Vector2d k = m.fullPivLu().solve(rhs);
  if (!k.allFinite()) k = Eigen::Vector2d(0.0, K0);
  const models::ModelDefinition& def = models::definition(models::ModelKind::kBekker);
  std::vector<Parameter> ps = {param_of(def, "k_c", k[0]), param_of(def, "k_phi", k[1]), param_of(def, "n", n0)};
  const ModelFns f = bekker_functions(widths_m);
  FitResult r = fit_generic(std::string(def.name), ps, d, f.value, f.gradient, options.fit);
  r.target = "pressure_Pa";
  r.context = {{"plate_widths_m", widths_m},
               {"width_convention", "b = smaller plate dimension; radius for a circular plate (Bekker)"},
               {"medium", curves[0].meta.medium}, {"source", curves[0].meta.source}};
  for (const char* nm : {"k_c", "k_phi"})
    if (r.value(nm) < 0)
      r.warnings.push_back(
          std::string(nm) + " = " + io::number::significant_unsigned_nan(r.value(nm), 6) + " " +
          r.param(nm).unit +
          " is negative: physically odd for Bekker's moduli; reported as fitted, not clamped");
  depth_context(r, skipped);
  return r;
}

FitResult fit_replicates_joint(const std::vector<Curve>& replicates, const geometry::Foot& foot,
                               const ModelOptions& options) {
  foot.validate();
  if (replicates.empty()) throw InputError("joint replicate fit: no replicates");
  DataSet d;
  int skipped = 0;
  for (std::size_t c = 0; c < replicates.size(); ++c) {
    skipped += append_pressure_points(replicates[c], foot, wants_sd(options), static_cast<int>(c), d,
                                      "joint replicate fit, replicate " + std::to_string(c));
    d.group_names.push_back(replicates[c].replicate.empty() ? std::to_string(c) : replicates[c].replicate);
  }
  require_points(d, 2, "joint replicate fit");
  double K, n;
  power_guess(d, &K, &n);
  std::vector<Parameter> ps = {param_of(kPressureSinkageDef, "K", K), param_of(kPressureSinkageDef, "n", n)};
  const ModelFns f = functions(kPressureSinkageDef);
  FitResult r = fit_generic(std::string(kPressureSinkageDef.name), ps, d, f.value, f.gradient, options.fit);
  r.target = "pressure_Pa";
  r.context = curve_context(replicates[0], foot);
  r.context["joint"] = "replicates sharing K and n";
  depth_context(r, skipped);
  return r;
}

FitResult fit_feet_joint(const std::vector<Curve>& curves, const std::vector<geometry::Foot>& feet,
                         const ModelOptions& options) {
  if (curves.size() != feet.size() || curves.empty())
    throw InputError("joint feet fit: one foot per curve is needed");
  const bool sd = wants_sd(options);
  DataSet d;
  int skipped = 0;
  json feet_j = json::array();
  for (std::size_t c = 0; c < curves.size(); ++c) {
    feet[c].validate();
    const Curve& cv = curves[c];
    const std::string what = "joint feet fit, curve " + std::to_string(c);
    cv.validate(what);
    if (!cv.has_force()) throw InputError(what + ": needs a force column");
    if (sd && !cv.has_sd()) throw InputError(what + ": weights 'sd' need an sd_N column");
    for (std::size_t i = 0; i < cv.size(); ++i) {
      const double z = cv.depth_m[i];
      if (!(z > 0) || !(feet[c].cross_section_m2(z) > 0)) {
        ++skipped;
        continue;
      }
      d.x.push_back(z);
      d.y.push_back(cv.force_N[i]);
      if (sd) d.sigma.push_back(cv.sd_N[i]);
      d.group.push_back(static_cast<int>(c));
    }
    d.group_names.push_back(feet[c].name());
    feet_j.push_back(geometry::foot_to_json(feet[c]));
  }
  require_points(d, 2, "joint feet fit");
  DataSet pd = d;
  for (std::size_t i = 0; i < pd.x.size(); ++i)
    pd.y[i] /= feet[static_cast<std::size_t>(pd.group[i])].cross_section_m2(pd.x[i]);
  double K, n;
  power_guess(pd, &K, &n);
  const models::ModelDefinition& def = *models::find_model(models::FeetJoint::kName);
  std::vector<Parameter> ps = {param_of(def, "K", K), param_of(def, "n", n)};
  const ModelFns f = feet_functions(feet);
  FitResult r = fit_generic(std::string(def.name), ps, d, f.value, f.gradient, options.fit);
  r.target = "force_N";
  r.context = {{"feet", feet_j}, {"medium", curves[0].meta.medium}, {"source", curves[0].meta.source},
               {"joint", "feet sharing the soil's K and n, each with its exact A(Z)"}};
  depth_context(r, skipped);
  return r;
}

FitResult fit_model(models::ModelKind kind, const Curve& curve, const geometry::Foot& foot,
                    const ModelOptions& options) {
  switch (kind) {
    case models::ModelKind::kPressureSinkage: return fit_pressure_sinkage(curve, foot, options);
    case models::ModelKind::kRevised: return fit_revised(curve, foot, options);
    case models::ModelKind::kArea: {
      if (curve.has_force() && curve.has_pressure()) {
        // Measured areas A = F / P where both are recorded.
        std::vector<double> z, a;
        for (std::size_t i = 0; i < curve.size(); ++i)
          if (curve.pressure_Pa[i] > 0) {
            z.push_back(curve.depth_m[i]);
            a.push_back(curve.force_N[i] / curve.pressure_Pa[i]);
          }
        ModelOptions o = options;
        if (!std::isfinite(o.zt_m)) o.zt_m = foot.variable_area() ? foot.transition_depth_m() : kNaN;
        FitResult r = fit_area_law(z, a, o);
        r.context["foot"] = geometry::foot_to_json(foot);
        r.context["source"] = "A = force / pressure of the curve";
        return r;
      }
      return fit_area_law(foot, 200, options);
    }
    case models::ModelKind::kBekker:
      throw InputError("the Bekker model needs plates of several widths: use fit_bekker (CLI: --plate-column)");
  }
  throw InputError("unknown model kind");
}

// ---- Evaluation of a stored paper-model fit --------------------------------------------------------------
namespace {

// The functions of a stored fit: its model's registry definition (the revised model's form by its number of
// parameters), each point's inputs from the fit's context.
ModelFns functions_of(const FitResult& fit) {
  const json& ctx = fit.context;
  const models::ModelDefinition* def =
      fit.model == models::Revised::kName && fit.parameters.size() != models::Revised::kParameters.size()
          ? models::find_model(fit.model, models::RevisedConstantArea::kVariant)
          : models::find_model(fit.model);
  if (!def) {
    std::vector<std::string_view> names;
    for (const models::ModelDefinition& m : models::all_models())
      if (std::find(names.begin(), names.end(), m.name) == names.end()) names.push_back(m.name);
    std::string list;
    for (std::size_t i = 0; i < names.size(); ++i)
      list += (i == 0 ? "" : i + 1 == names.size() ? " or " : ", ") + std::string(names[i]);
    throw InputError("cannot evaluate model '" + fit.model + "': expected " + list);
  }
  if (def->variant == models::RevisedConstantArea::kVariant) {
    if (!ctx.contains("area_m2")) throw InputError("revised fit result: context.area_m2 is missing");
    return constant_area_functions(ctx.at("area_m2").get<double>());
  }
  if (def->kind == models::ModelKind::kBekker) {
    if (!ctx.contains("plate_widths_m")) throw InputError("bekker fit result: context.plate_widths_m is missing");
    return bekker_functions(ctx.at("plate_widths_m").get<std::vector<double>>());
  }
  if (def->name == models::FeetJoint::kName) {
    std::vector<geometry::Foot> feet;
    for (const auto& f : ctx.at("feet")) feet.push_back(geometry::foot_from_json(f, "fit result: context.feet[]"));
    return feet_functions(feet);
  }
  return functions(*def);
}

void check_group(const FitResult& fit, int group) {
  int n = 1;
  if (fit.model == models::Bekker::kName) n = static_cast<int>(fit.context.at("plate_widths_m").size());
  if (fit.model == models::FeetJoint::kName) n = static_cast<int>(fit.context.at("feet").size());
  if (group < 0 || group >= n)
    throw InputError("fit result of model '" + fit.model + "' has " + std::to_string(n) + " group(s); group " +
                     std::to_string(group) + " requested");
}

}  // namespace

double evaluate(const FitResult& fit, double z_m, int group) {
  try {
    const ModelFns f = functions_of(fit);
    check_group(fit, group);
    std::vector<double> p;
    for (const auto& q : fit.parameters) p.push_back(q.value);
    return f.value(z_m, group, p.data());
  } catch (const nlohmann::json::exception& e) {
    throw InputError("fit result context: " + std::string(e.what()));
  }
}
double evaluate(const FitResult& fit, double z_m) { return evaluate(fit, z_m, 0); }

Band confidence_band(const FitResult& fit, const std::vector<double>& z_m, int group) {
  try {
    const ModelFns f = functions_of(fit);
    check_group(fit, group);
    return confidence_band(fit, z_m, f.value, f.gradient, group);
  } catch (const nlohmann::json::exception& e) {
    throw InputError("fit result context: " + std::string(e.what()));
  }
}
Band confidence_band(const FitResult& fit, const std::vector<double>& z_m) { return confidence_band(fit, z_m, 0); }

namespace detail {
HandGradient hand_gradient(const models::ModelDefinition& model) {
  if (model.kind == models::ModelKind::kPressureSinkage || model.kind == models::ModelKind::kArea)
    return power_grad;
  if (model.kind == models::ModelKind::kBekker) return bekker_grad;
  if (model.name == models::FeetJoint::kName || model.variant == models::RevisedConstantArea::kVariant)
    return area_force_grad;
  if (model.kind == models::ModelKind::kRevised) return revised_grad;
  return nullptr;
}
}  // namespace detail

}  // namespace terrafit::calibration
