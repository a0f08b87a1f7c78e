// FitResult: look-ups, the lmfit-style text reports and the JSON form (schema in docs/statistics.md).
#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

#include "calibration/internal.h"
#include "terrafit/error.h"
#include "terrafit/io/number_format.h"

namespace terrafit::calibration {

using nlohmann::json;

const Parameter& FitResult::param(std::string_view name) const {
  for (const auto& p : parameters)
    if (p.name == name) return p;
  throw InputError("fit result of model '" + model + "' has no parameter '" + std::string(name) + "'");
}

std::vector<std::string> FitResult::unusable_reasons() const {
  std::vector<std::string> why;
  const FitStatistics& s = statistics;
  if (!s.converged) why.push_back("the solver did not converge (" + s.message + ")");
  if (!s.covariance_ok) why.push_back("the parameter covariance is not estimable");
  for (const auto& p : parameters) {
    if (!p.vary) continue;
    if (!std::isfinite(p.value)) why.push_back("parameter '" + p.name + "' is not finite");
    else if (p.at_bound)
      why.push_back("parameter '" + p.name + "' = " + io::number::significant_unsigned_nan(p.value, 6) +
                    " is at a bound");
  }
  // The mean of the data is itself a one-parameter fit; a law that does worse explains nothing of the depth
  // dependence (SS_res > SS_tot).
  if (s.r2 < 0)
    why.push_back("R^2 = " + io::number::significant_unsigned_nan(s.r2, 4) +
                  " < 0: the fitted law describes the data worse than their mean");
  const bool load_law = target == "force_N" || target == "pressure_Pa";
  if (load_law) {
    const auto find = [&](const char* name) -> const Parameter* {
      for (const auto& p : parameters)
        if (p.name == name) return &p;
      return nullptr;
    };
    // Every load law here is c Z^e with c > 0: it grows with depth only if its exponent e is positive.
    const Parameter* n = find("n");
    const Parameter* b = find("b");
    if (n && std::isfinite(n->value) && !(n->value > 0))
      why.push_back("n = " + io::number::significant_unsigned_nan(n->value, 4) +
                    " <= 0: the fitted load does not increase with depth");
    else if (n && b && model == models::Revised::kName && std::isfinite(b->value) && !(n->value + b->value > 0))
      why.push_back("n + b = " + io::number::significant_unsigned_nan(n->value + b->value, 4) +
                    " <= 0: the fitted load of the partly immersed foot does not increase with depth");
    const Parameter* kc = find("k_c");
    const Parameter* kphi = find("k_phi");
    if (kc && kphi && context.is_object() && context.contains("plate_widths_m") &&
        context.at("plate_widths_m").is_array())
      for (const auto& w : context.at("plate_widths_m"))
        if (w.is_number() && w.get<double>() > 0 && !(kc->value / w.get<double>() + kphi->value > 0)) {
          why.push_back("k_c / w + k_phi <= 0 for the plate of width " +
                        io::number::significant_unsigned_nan(w.get<double>(), 6) +
                        " m: the fitted load does not increase with depth");
          break;
        }
    // Model-free check of the data themselves: the observed load must rise with depth, i.e. a positive rank
    // correlation, one-sided at 2.5 % (the level of the two-sided 95 % intervals reported everywhere).
    if (x.size() == observed.size() && x.size() >= 3) {
      const double rho = detail::spearman_rho(x, observed);
      const double p = detail::spearman_p_increasing(rho, x.size());
      const std::string what = target == "force_N" ? "force" : "pressure";
      if (!std::isfinite(rho))
        why.push_back("the observed " + what + " does not vary with depth");
      else if (!(p < 0.025))
        why.push_back("the observed " + what + " does not increase with depth (Spearman rank correlation " +
                      io::number::significant_unsigned_nan(rho, 3) +
                      ", one-sided p = " + io::number::significant_unsigned_nan(p, 3) + " >= 0.025)");
    }
  }
  for (const auto& r : recorded_unusable_reasons)
    if (std::find(why.begin(), why.end(), r) == why.end()) why.push_back(r);
  return why;
}

std::string FitResult::why_not_usable() const {
  std::string s;
  for (const std::string& r : unusable_reasons()) s += (s.empty() ? "" : "; ") + r;
  return s;
}

namespace {

// The seed paper's unit for a parameter, if it differs from SI (models::ParameterSpec::paper_unit: K in
// MPa m^-n, Han 2020 Table 4, and Bekker's customary kN m^-(n+1), kN m^-(n+2)).
bool paper_unit(const Parameter& p, double* value, std::string* unit) {
  const models::ParameterSpec* spec = models::paper_unit_of(p.unit);
  if (!spec) return false;
  *value = p.value * spec->per_si;
  *unit = std::string(spec->paper_unit);
  return true;
}

std::string pad(std::string s, std::size_t w) {
  if (s.size() < w) s.append(w - s.size(), ' ');
  return s;
}

json num(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

double get_num(const json& j, const char* key, double if_null, const std::string& where) {
  if (!j.contains(key)) throw InputError(where + ": missing key '" + key + "'");
  const json& v = j.at(key);
  if (v.is_null()) return if_null;
  if (!v.is_number()) throw InputError(where + ": key '" + key + "' must be a number or null");
  return v.get<double>();
}

// A count (points, parameters, iterations; `signed_ok` for dof = points - parameters): absent = 0, else a whole
// number that fits an int. Checked before the conversion: a float like 2.9e24 converted to int is undefined
// behaviour (a fuzz finding, 2026-12-24).
int get_count(const json& j, const char* key, const std::string& where, bool signed_ok = false) {
  if (!j.contains(key)) return 0;
  const json& v = j.at(key);
  const double x = v.is_number() ? v.get<double>() : std::nan("");
  const double lo = signed_ok ? -2147483648.0 : 0.0;
  if (!(x >= lo) || !(x < 2147483648.0) || x != std::floor(x))
    throw InputError(where + ": key '" + key + "' must be a whole number" + (signed_ok ? "" : " >= 0") +
                     ", found " + v.dump());
  return static_cast<int>(x);
}

void check_keys(const json& j, const std::set<std::string>& allowed, const std::string& where) {
  if (!j.is_object()) throw InputError(where + ": expected a JSON object");
  for (auto it = j.begin(); it != j.end(); ++it)
    if (!allowed.count(it.key())) throw InputError(where + ": unknown key '" + it.key() + "'");
}

json matrix_json(const Eigen::MatrixXd& m) {
  json a = json::array();
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    json row = json::array();
    for (Eigen::Index c = 0; c < m.cols(); ++c) row.push_back(num(m(r, c)));
    a.push_back(row);
  }
  return a;
}

Eigen::MatrixXd matrix_from(const json& a, Eigen::Index m, const std::string& where) {
  if (!a.is_array() || static_cast<Eigen::Index>(a.size()) != m)
    throw InputError(where + ": expected a " + std::to_string(m) + "x" + std::to_string(m) + " array");
  Eigen::MatrixXd out(m, m);
  for (Eigen::Index r = 0; r < m; ++r) {
    const json& row = a[static_cast<std::size_t>(r)];
    if (!row.is_array() || static_cast<Eigen::Index>(row.size()) != m)
      throw InputError(where + ": row " + std::to_string(r) + " must have " + std::to_string(m) + " entries");
    for (Eigen::Index c = 0; c < m; ++c) {
      const json& v = row[static_cast<std::size_t>(c)];
      if (v.is_null()) out(r, c) = kNaN;
      else if (v.is_number()) out(r, c) = v.get<double>();
      else throw InputError(where + ": entries must be numbers or null");
    }
  }
  return out;
}

std::vector<double> vec_from(const json& j, const char* key, const std::string& where) {
  if (!j.contains(key)) throw InputError(where + ": missing key '" + key + "'");
  const json& a = j.at(key);
  if (!a.is_array()) throw InputError(where + ": '" + key + "' must be an array");
  std::vector<double> out;
  out.reserve(a.size());
  for (const auto& v : a) {
    if (v.is_null()) out.push_back(kNaN);
    else if (v.is_number()) out.push_back(v.get<double>());
    else throw InputError(where + ": '" + key + "' must hold numbers");
  }
  return out;
}

std::string variable_line(const Parameter& p, std::size_t width) {
  std::string s =
      "    " + pad(p.name + ":", width + 2) + " " + io::number::significant_unsigned_nan(p.value, 8);
  if (!p.vary) {
    s += " (fixed)";
  } else if (std::isfinite(p.stderr_)) {
    s += " +/- " + io::number::significant_unsigned_nan(p.stderr_, 4);
    if (p.value != 0)
      s += " (" + io::number::significant_unsigned_nan(100.0 * std::fabs(p.stderr_ / p.value), 3) + "%)";
    s += " [95% CI " + io::number::significant_unsigned_nan(p.ci95_low, 6) + ", " +
         io::number::significant_unsigned_nan(p.ci95_high, 6) + "]";
  } else {
    s += " +/- nan (not estimable)";
  }
  if (!p.unit.empty()) s += " " + p.unit;
  double pv;
  std::string pu;
  if (paper_unit(p, &pv, &pu)) s += " (= " + io::number::significant_unsigned_nan(pv, 6) + " " + pu + ")";
  if (p.at_bound) s += " at boundary";
  return s;
}

// "usable", or "NOT USABLE: reason; reason" (the brief report's verdict; the full report's after "NO").
std::string usable_text(const FitResult& f) {
  const std::string why = f.why_not_usable();
  return why.empty() ? "usable" : "NOT USABLE: " + why;
}

}  // namespace

std::string FitResult::brief_report() const {
  std::ostringstream o;
  o << model << " (" << target << "): ";
  bool first = true;
  for (const auto& p : parameters) {
    if (!first) o << ", ";
    first = false;
    o << p.name << " = " << io::number::significant_unsigned_nan(p.value, 6);
    if (!p.vary) o << " (fixed)";
    else
      o << " +/- " << io::number::significant_unsigned_nan(p.stderr_, 3);
    if (!p.unit.empty()) o << " " << p.unit;
  }
  o << "; R2 = " << io::number::significant_unsigned_nan(statistics.r2, 5)
    << ", RMSE = " << io::number::significant_unsigned_nan(statistics.rmse, 4)
    << ", n = " << statistics.n_points << ", " << usable_text(*this) << "\n";
  return o.str();
}

std::string FitResult::full_report() const {
  const FitStatistics& s = statistics;
  std::ostringstream o;
  o << "[[Model]]\n    " << model << " (target " << target << ", x " << x_name << ")\n";
  o << "[[Fit Statistics]]\n";
  o << "    # fitting method   = " << s.method << "\n";
  o << "    # iterations       = " << s.iterations << "\n";
  o << "    # data points      = " << s.n_points << "\n";
  o << "    # variables        = " << s.n_varying << "\n";
  o << "    # deg. of freedom  = " << s.dof << "\n";
  o << "    converged          = " << (s.converged ? "yes" : "NO") << "\n";
  o << "    chi-square         = " << io::number::significant_unsigned_nan(s.chi2, 7) << "\n";
  o << "    reduced chi-square = " << io::number::significant_unsigned_nan(s.reduced_chi2, 7) << "\n";
  o << "    R-squared          = " << io::number::significant_unsigned_nan(s.r2, 7) << "\n";
  o << "    adjusted R-squared = " << io::number::significant_unsigned_nan(s.adj_r2, 7) << "\n";
  o << "    RMSE               = " << io::number::significant_unsigned_nan(s.rmse, 7) << "\n";
  o << "    Akaike info crit   = " << io::number::significant_unsigned_nan(s.aic, 7) << "\n";
  o << "    AICc               = " << io::number::significant_unsigned_nan(s.aicc, 7) << "\n";
  o << "    Bayesian info crit = " << io::number::significant_unsigned_nan(s.bic, 7) << "\n";
  o << "    Durbin-Watson      = " << io::number::significant_unsigned_nan(s.durbin_watson, 5) << "\n";
  o << "    runs test          = z " << io::number::significant_unsigned_nan(s.runs_z, 5) << ", p "
    << io::number::significant_unsigned_nan(s.runs_p, 4) << "\n";
  o << "    covariance         = "
    << (s.covariance_scaled ? "scaled by reduced chi-square" : "absolute (from the given SDs, not rescaled)")
    << (s.covariance_ok ? "" : "; NOT ESTIMABLE") << "\n";
  if (!x.empty()) {
    const auto [lo, hi] = std::minmax_element(x.begin(), x.end());
    o << "    " << pad(x_name + " range", 19) << "= [" << io::number::significant_unsigned_nan(*lo, 6) << ", "
      << io::number::significant_unsigned_nan(*hi, 6) << "]\n";
  }
  const std::string verdict = usable_text(*this);
  o << "    usable             = " << (verdict == "usable" ? "yes" : "NO" + verdict.substr(10)) << "\n";
  o << "[[Variables]]\n";
  std::size_t w = 0;
  for (const auto& p : parameters) w = std::max(w, p.name.size());
  for (const auto& p : parameters) o << variable_line(p, w) << "\n";
  o << "[[Correlations]] (unreported correlations are < 0.100)\n";
  std::vector<std::pair<double, std::string>> corr;
  std::vector<int> idx;
  for (int k = 0; k < static_cast<int>(parameters.size()); ++k)
    if (parameters[k].vary) idx.push_back(k);
  if (correlation.rows() == static_cast<Eigen::Index>(idx.size()))
    for (std::size_t a = 0; a < idx.size(); ++a)
      for (std::size_t b = a + 1; b < idx.size(); ++b) {
        const double c = correlation(static_cast<Eigen::Index>(a), static_cast<Eigen::Index>(b));
        if (std::isfinite(c) && std::fabs(c) > 0.1) {
          corr.emplace_back(-std::fabs(c), "    C(" + parameters[idx[a]].name + ", " +
                                               parameters[idx[b]].name +
                                               ") = " + io::number::fixed_signed(c, 4));
        }
      }
  std::stable_sort(corr.begin(), corr.end(),
                   [](const auto& l, const auto& r) { return l.first < r.first; });
  for (const auto& c : corr) o << c.second << "\n";
  o << "[[Warnings]]\n";
  if (warnings.empty()) o << "    none\n";
  for (const auto& wmsg : warnings) o << "    " << wmsg << "\n";
  return o.str();
}

json FitResult::to_json() const {
  json j;
  j["model"] = model;
  j["target"] = target;
  j["x_name"] = x_name;
  json params = json::object();
  json order = json::array();
  for (const auto& p : parameters) {
    json e;
    e["value"] = num(p.value);
    e["stderr"] = num(p.stderr_);
    e["ci95"] = json::array({num(p.ci95_low), num(p.ci95_high)});
    e["unit"] = p.unit;
    e["vary"] = p.vary;
    e["min"] = num(p.min);
    e["max"] = num(p.max);
    e["at_bound"] = p.at_bound;
    double pv;
    std::string pu;
    if (paper_unit(p, &pv, &pu)) {
      e["paper_value"] = num(pv);
      e["paper_unit"] = pu;
    }
    params[p.name] = e;
    order.push_back(p.name);
  }
  j["parameters"] = params;
  j["parameter_order"] = order;
  j["covariance"] = matrix_json(covariance);
  j["correlation"] = matrix_json(correlation);
  const FitStatistics& s = statistics;
  j["statistics"] = {{"n_points", s.n_points}, {"n_varying", s.n_varying}, {"dof", s.dof},
                     {"chi2", num(s.chi2)}, {"reduced_chi2", num(s.reduced_chi2)}, {"r2", num(s.r2)},
                     {"adj_r2", num(s.adj_r2)}, {"rmse", num(s.rmse)}, {"aic", num(s.aic)},
                     {"aicc", num(s.aicc)}, {"bic", num(s.bic)}, {"durbin_watson", num(s.durbin_watson)},
                     {"runs_z", num(s.runs_z)}, {"runs_p", num(s.runs_p)}, {"converged", s.converged},
                     {"termination", to_string(s.termination)}, {"fast_path", s.fast_path},
                     {"iterations", s.iterations}, {"covariance_scaled", s.covariance_scaled},
                     {"covariance_ok", s.covariance_ok}, {"method", s.method}, {"message", s.message},
                     {"usable", usable()}, {"unusable_reasons", unusable_reasons()}};
  if (!x.empty()) {
    const auto [lo, hi] = std::minmax_element(x.begin(), x.end());
    j["depth_range_m"] = json::array({*lo, *hi});
  } else {
    j["depth_range_m"] = json::array({nullptr, nullptr});
  }
  json res;
  auto arr = [](const std::vector<double>& v) {
    json a = json::array();
    for (double d : v) a.push_back(num(d));
    return a;
  };
  res["x"] = arr(x);
  res["observed"] = arr(observed);
  res["fitted"] = arr(fitted);
  res["residual"] = arr(residuals);
  if (!sigma.empty()) res["sigma"] = arr(sigma);
  if (!group.empty()) res["group"] = group;
  j["residuals"] = res;
  if (!group_names.empty()) j["group_names"] = group_names;
  j["warnings"] = warnings;
  j["context"] = context.is_null() ? json::object() : context;
  return j;
}

FitResult FitResult::from_json(const json& j) {
  const std::string w = "fit result JSON";
  try {
    FitResult f;
    check_keys(j, {"model", "target", "x_name", "parameters", "parameter_order", "covariance", "correlation",
                   "statistics", "depth_range_m", "residuals", "group_names", "warnings", "context"},
               w);
    for (const char* key : {"model", "target", "parameters", "parameter_order", "statistics"})
      if (!j.contains(key)) throw InputError(w + ": missing key '" + std::string(key) + "'");
    f.model = j.at("model").get<std::string>();
    f.target = j.at("target").get<std::string>();
    if (j.contains("x_name")) f.x_name = j.at("x_name").get<std::string>();
    const json& params = j.at("parameters");
    if (!params.is_object()) throw InputError(w + ": 'parameters' must be an object");
    const json& order = j.at("parameter_order");
    if (!order.is_array() || order.size() != params.size())
      throw InputError(w + ": 'parameter_order' must list every parameter once");
    for (const auto& name_j : order) {
      const std::string name = name_j.get<std::string>();
      if (!params.contains(name)) throw InputError(w + ": parameter '" + name + "' is in parameter_order only");
      const json& e = params.at(name);
      const std::string pw = w + " parameters." + name;
      check_keys(e, {"value", "stderr", "ci95", "unit", "vary", "min", "max", "at_bound", "paper_value",
                     "paper_unit"},
                 pw);
      Parameter p;
      p.name = name;
      p.value = get_num(e, "value", kNaN, pw);
      if (!std::isfinite(p.value)) throw InputError(pw + ": 'value' must be a finite number");
      p.stderr_ = get_num(e, "stderr", kNaN, pw);
      if (!e.contains("ci95") || !e.at("ci95").is_array() || e.at("ci95").size() != 2)
        throw InputError(pw + ": 'ci95' must be [low, high]");
      const json& ci = e.at("ci95");
      p.ci95_low = ci[0].is_number() ? ci[0].get<double>() : kNaN;
      p.ci95_high = ci[1].is_number() ? ci[1].get<double>() : kNaN;
      p.unit = e.value("unit", std::string());
      p.vary = e.value("vary", true);
      p.min = get_num(e, "min", -kInf, pw);
      p.max = get_num(e, "max", kInf, pw);
      p.at_bound = e.value("at_bound", false);
      f.parameters.push_back(p);
    }
    const json& st = j.at("statistics");
    check_keys(st, {"n_points", "n_varying", "dof", "chi2", "reduced_chi2", "r2", "adj_r2", "rmse", "aic", "aicc",
                    "bic", "durbin_watson", "runs_z", "runs_p", "converged", "termination", "fast_path",
                    "iterations", "covariance_scaled", "covariance_ok", "method", "message", "usable",
                    "unusable_reasons"},
               w + " statistics");
    FitStatistics& s = f.statistics;
    const std::string sw = w + " statistics";
    s.n_points = get_count(st, "n_points", sw);
    s.n_varying = get_count(st, "n_varying", sw);
    s.dof = get_count(st, "dof", sw, true);
    s.chi2 = get_num(st, "chi2", kNaN, sw);
    s.reduced_chi2 = get_num(st, "reduced_chi2", kNaN, sw);
    s.r2 = get_num(st, "r2", kNaN, sw);
    s.adj_r2 = get_num(st, "adj_r2", kNaN, sw);
    s.rmse = get_num(st, "rmse", kNaN, sw);
    s.aic = get_num(st, "aic", kNaN, sw);
    s.aicc = get_num(st, "aicc", kNaN, sw);
    s.bic = get_num(st, "bic", kNaN, sw);
    s.durbin_watson = get_num(st, "durbin_watson", kNaN, sw);
    s.runs_z = get_num(st, "runs_z", kNaN, sw);
    s.runs_p = get_num(st, "runs_p", kNaN, sw);
    s.converged = st.value("converged", false);
    // Documents written before the typed status: converged, or a failure of unknown kind.
    s.termination = s.converged ? Termination::kConverged : Termination::kFailure;
    if (st.contains("termination")) {
      try {
        s.termination = termination_from_string(st.at("termination").is_string()
                                                    ? st.at("termination").get<std::string>()
                                                    : st.at("termination").dump());
      } catch (const InputError& e) {
        throw InputError(sw + ": " + e.what());
      }
    }
    // Documents written before the field: false (their method text says it in words).
    if (st.contains("fast_path") && !st.at("fast_path").is_boolean())
      throw InputError(sw + ": 'fast_path' must be true or false");
    s.fast_path = st.value("fast_path", false);
    s.iterations = get_count(st, "iterations", sw);
    s.covariance_scaled = st.value("covariance_scaled", true);
    s.covariance_ok = st.value("covariance_ok", false);
    s.method = st.value("method", std::string());
    s.message = st.value("message", std::string());
    // A document written as not usable stays not usable, with its reasons (or a sentence saying so).
    if (st.contains("usable") && !st.at("usable").is_boolean())
      throw InputError(sw + ": 'usable' must be true or false");
    if (st.contains("usable") && !st.at("usable").get<bool>()) {
      if (st.contains("unusable_reasons"))
        f.recorded_unusable_reasons = st.at("unusable_reasons").get<std::vector<std::string>>();
      if (f.recorded_unusable_reasons.empty())
        f.recorded_unusable_reasons.push_back("the fit result records usable = false");
    }
    const Eigen::Index m = std::count_if(f.parameters.begin(), f.parameters.end(),
                                         [](const Parameter& p) { return p.vary; });
    f.covariance = j.contains("covariance") ? matrix_from(j.at("covariance"), m, w + " covariance")
                                            : Eigen::MatrixXd::Constant(m, m, kNaN);
    f.correlation = j.contains("correlation") ? matrix_from(j.at("correlation"), m, w + " correlation")
                                              : Eigen::MatrixXd::Constant(m, m, kNaN);
    if (j.contains("residuals")) {
      const json& r = j.at("residuals");
      check_keys(r, {"x", "observed", "fitted", "residual", "sigma", "group"}, w + " residuals");
      f.x = vec_from(r, "x", w + " residuals");
      f.observed = vec_from(r, "observed", w + " residuals");
      f.fitted = vec_from(r, "fitted", w + " residuals");
      f.residuals = vec_from(r, "residual", w + " residuals");
      if (r.contains("sigma")) f.sigma = vec_from(r, "sigma", w + " residuals");
      if (r.contains("group")) f.group = r.at("group").get<std::vector<int>>();
      const std::size_t n = f.x.size();
      if (f.observed.size() != n || f.fitted.size() != n || f.residuals.size() != n ||
          (!f.sigma.empty() && f.sigma.size() != n) || (!f.group.empty() && f.group.size() != n))
        throw InputError(w + " residuals: arrays differ in length");
    }
    if (j.contains("group_names")) f.group_names = j.at("group_names").get<std::vector<std::string>>();
    if (j.contains("warnings")) f.warnings = j.at("warnings").get<std::vector<std::string>>();
    if (j.contains("context")) f.context = j.at("context");
    return f;
  } catch (const json::exception& e) {
    throw InputError(w + ": " + std::string(e.what()));
  }
}

}  // namespace terrafit::calibration
