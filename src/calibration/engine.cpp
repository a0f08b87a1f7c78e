// The generic least-squares engine on Ceres: Levenberg-Marquardt with bounds, fixed parameters, SD weights and
// robust losses, followed by the statistics of docs/statistics.md. One residual block per point (so that a
// robust loss acts point by point), one size-1 parameter block per parameter (so that any subset can be held
// constant with SetParameterBlockConstant and bounded with SetParameterLower/UpperBound).
#include <ceres/ceres.h>

#include <algorithm>
#include <cmath>
#include <memory>

#include "calibration/internal.h"
#include "terrafit/error.h"
#include "terrafit/io/number_format.h"

namespace terrafit::calibration {

std::string_view to_string(LossKind kind) {
  switch (kind) {
    case LossKind::kNone: return "none";
    case LossKind::kHuber: return "huber";
    case LossKind::kCauchy: return "cauchy";
  }
  return "none";
}
LossKind loss_kind_from_string(std::string_view name) {
  for (LossKind k : {LossKind::kNone, LossKind::kHuber, LossKind::kCauchy})
    if (name == to_string(k)) return k;
  throw InputError("unknown loss '" + std::string(name) + "': expected one of none, huber, cauchy");
}
std::string_view to_string(WeightKind kind) { return kind == WeightKind::kSd ? "sd" : "none"; }
std::string_view to_string(Termination t) {
  switch (t) {
    case Termination::kConverged: return "converged";
    case Termination::kIterationLimit: return "iteration-limit";
    case Termination::kFailure: return "failure";
    case Termination::kNothingToSolve: return "nothing-to-solve";
  }
  return "failure";
}
Termination termination_from_string(std::string_view name) {
  for (Termination t : {Termination::kConverged, Termination::kIterationLimit, Termination::kFailure,
                        Termination::kNothingToSolve})
    if (name == to_string(t)) return t;
  throw InputError("unknown termination '" + std::string(name) +
                   "': expected one of converged, iteration-limit, failure, nothing-to-solve");
}
WeightKind weight_kind_from_string(std::string_view name) {
  if (name == "none") return WeightKind::kNone;
  if (name == "sd") return WeightKind::kSd;
  throw InputError("unknown weights '" + std::string(name) + "': expected one of none, sd");
}

bool FitOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (max_iterations < 1) return fail("max_iterations must be >= 1");
  if (!(function_tolerance >= 0) || !(parameter_tolerance >= 0) || !(gradient_tolerance >= 0))
    return fail("tolerances must be finite and >= 0");
  if (!(loss_scale >= 0) || !std::isfinite(loss_scale)) return fail("loss_scale must be finite and >= 0");
  if (absolute_sigma && weights != WeightKind::kSd) return fail("absolute_sigma requires weights = sd");
  return true;
}

namespace {

// Central-difference step for parameter value v: cbrt(machine epsilon) relative, with an absolute floor.
double fd_step(double v) { return 6.055454e-6 * std::max(std::fabs(v), 1e-6); }

void model_gradient(const ModelValue& value, const ModelGradient& gradient, double x, int g, double* p,
                    const std::vector<char>& vary, double* out) {
  const std::size_t k = vary.size();
  if (gradient) {
    std::fill(out, out + k, 0.0);
    gradient(x, g, p, out);
    return;
  }
  for (std::size_t j = 0; j < k; ++j) {
    out[j] = 0.0;
    if (!vary[j]) continue;
    const double v = p[j], h = fd_step(v);
    p[j] = v + h;
    const double fp = value(x, g, p);
    p[j] = v - h;
    const double fm = value(x, g, p);
    p[j] = v;
    out[j] = (fp - fm) / (2.0 * h);
  }
}

class PointCost final : public ceres::CostFunction {
 public:
  PointCost(const ModelValue* value, const ModelGradient* gradient, const std::vector<char>* vary, double x,
            double y, double sigma, int group)
      : value_(value), gradient_(gradient), vary_(vary), x_(x), y_(y), inv_sigma_(1.0 / sigma), group_(group) {
    set_num_residuals(1);
    for (std::size_t k = 0; k < vary->size(); ++k) mutable_parameter_block_sizes()->push_back(1);
  }
  bool Evaluate(double const* const* params, double* residuals, double** jacobians) const override {
    const std::size_t k = vary_->size();
    // No heap allocation per evaluation for up to 16 parameters.
    double pbuf[16], gbuf[16];
    std::vector<double> pv, gv;
    double* p = pbuf;
    double* grad = gbuf;
    if (k > 16) {
      pv.resize(k);
      gv.resize(k);
      p = pv.data();
      grad = gv.data();
    }
    for (std::size_t j = 0; j < k; ++j) p[j] = params[j][0];
    const double f = (*value_)(x_, group_, p);
    if (!std::isfinite(f)) return false;
    residuals[0] = (y_ - f) * inv_sigma_;
    if (jacobians) {
      model_gradient(*value_, *gradient_, x_, group_, p, *vary_, grad);
      for (std::size_t j = 0; j < k; ++j) {
        if (!jacobians[j]) continue;
        if (!std::isfinite(grad[j])) return false;
        jacobians[j][0] = -grad[j] * inv_sigma_;
      }
    }
    return true;
  }

 private:
  const ModelValue* value_;
  const ModelGradient* gradient_;
  const std::vector<char>* vary_;
  double x_, y_, inv_sigma_;
  int group_;
};

struct SolveOutcome {
  Termination termination = Termination::kFailure;
  int iterations = 0;
  std::string message;
};

// One Ceres solve from the values in `p` (updated in place). `loss_a` > 0 selects the robust loss.
SolveOutcome solve(std::vector<double>& p, const std::vector<Parameter>& params, const DataSet& data,
                   const ModelValue& value, const ModelGradient& gradient, const std::vector<char>& vary,
                   const FitOptions& options, LossKind loss, double loss_a) {
  ceres::Problem::Options po;
  ceres::Problem problem(po);
  const std::size_t n = data.x.size(), k = p.size();
  std::vector<double*> blocks(k);
  for (std::size_t j = 0; j < k; ++j) blocks[j] = &p[j];
  for (std::size_t i = 0; i < n; ++i) {
    const double sig = data.sigma.empty() ? 1.0 : data.sigma[i];
    const int g = data.group.empty() ? 0 : data.group[i];
    ceres::LossFunction* lf = nullptr;
    if (loss == LossKind::kHuber) lf = new ceres::HuberLoss(loss_a);
    if (loss == LossKind::kCauchy) lf = new ceres::CauchyLoss(loss_a);
    problem.AddResidualBlock(new PointCost(&value, &gradient, &vary, data.x[i], data.y[i], sig, g), lf, blocks);
  }
  for (std::size_t j = 0; j < k; ++j) {
    if (!vary[j]) {
      problem.SetParameterBlockConstant(&p[j]);
      continue;
    }
    if (std::isfinite(params[j].min)) problem.SetParameterLowerBound(&p[j], 0, params[j].min);
    if (std::isfinite(params[j].max)) problem.SetParameterUpperBound(&p[j], 0, params[j].max);
  }
  ceres::Solver::Options so;
  so.minimizer_type = ceres::TRUST_REGION;
  so.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = options.max_iterations;
  so.function_tolerance = options.function_tolerance;
  so.parameter_tolerance = options.parameter_tolerance;
  so.gradient_tolerance = options.gradient_tolerance;
  so.logging_type = ceres::SILENT;
  so.minimizer_progress_to_stdout = false;
  so.num_threads = 1;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  SolveOutcome out;
  switch (summary.termination_type) {
    case ceres::CONVERGENCE:
    case ceres::USER_SUCCESS: out.termination = Termination::kConverged; break;
    case ceres::NO_CONVERGENCE: out.termination = Termination::kIterationLimit; break;  // iterations or time
    case ceres::FAILURE:
    case ceres::USER_FAILURE: out.termination = Termination::kFailure; break;
  }
  out.iterations = static_cast<int>(summary.iterations.size());
  out.message = summary.message;
  if (summary.termination_type == ceres::FAILURE) out.message = "solver failure: " + summary.message;
  return out;
}

// Gauss-Newton polish of a converged least-squares estimate (no robust loss): LM accepts steps by their cost
// decrease, which on noisy data (large cost) vanishes in rounding ~1e-7 standard errors before the optimum;
// a step solved from the gradient (J delta = r by QR) still points at it. At most three steps, each accepted
// only if it is small (||delta|| <= 1e-6 ||p||), keeps every varying parameter strictly inside its bounds and
// does not raise chi^2 beyond rounding; stops once ||delta|| <= 1e-13 ||p||. Returns the steps taken.
int polish(std::vector<double>& p, const std::vector<Parameter>& params, const DataSet& data,
           const ModelValue& value, const ModelGradient& gradient, const std::vector<char>& vary, int n_vary) {
  const std::size_t n = data.x.size(), k = p.size();
  std::vector<double> grad(k), trial(k);
  Eigen::MatrixXd j(static_cast<Eigen::Index>(n), n_vary);
  Eigen::VectorXd r(static_cast<Eigen::Index>(n));
  auto chi2_at = [&](std::vector<double>& q, bool with_jacobian) {
    double c = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const int g = data.group.empty() ? 0 : data.group[i];
      const double sig = data.sigma.empty() ? 1.0 : data.sigma[i];
      const double ri = (data.y[i] - value(data.x[i], g, q.data())) / sig;
      c += ri * ri;
      if (!with_jacobian) continue;
      r[static_cast<Eigen::Index>(i)] = ri;
      model_gradient(value, gradient, data.x[i], g, q.data(), vary, grad.data());
      int col = 0;
      for (std::size_t a = 0; a < k; ++a)
        if (vary[a]) j(static_cast<Eigen::Index>(i), col++) = grad[a] / sig;
    }
    return c;
  };
  int steps = 0;
  for (int it = 0; it < 3; ++it) {
    const double c0 = chi2_at(p, true);
    if (!std::isfinite(c0) || !j.allFinite()) break;
    const Eigen::VectorXd d = j.colPivHouseholderQr().solve(r);
    if (!d.allFinite()) break;
    double pn = 0.0;
    for (double v : p) pn += v * v;
    const double dn = d.norm();
    pn = std::sqrt(pn);
    if (dn <= 1e-13 * pn || dn > 1e-6 * pn) break;
    trial = p;
    int col = 0;
    bool inside = true;
    for (std::size_t a = 0; a < k; ++a) {
      if (!vary[a]) continue;
      trial[a] += d[col++];
      if (!(trial[a] > params[a].min && trial[a] < params[a].max)) inside = false;
    }
    if (!inside) break;
    const double c1 = chi2_at(trial, false);
    if (!(c1 <= c0 * (1.0 + 1e-14))) break;
    p = trial;
    ++steps;
  }
  return steps;
}

double median(std::vector<double> v) {
  if (v.empty()) return kNaN;
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

}  // namespace

FitResult fit_generic(const std::string& model_name, std::vector<Parameter> parameters, const DataSet& data,
                      const ModelValue& value, const ModelGradient& gradient, const FitOptions& options) {
  std::string err;
  if (!options.IsValid(&err)) throw InputError("fit options: " + err);
  if (!value) throw InputError("fit_generic: no model function");
  const std::size_t n = data.x.size(), k = parameters.size();
  if (data.y.size() != n) throw InputError("fit_generic: x and y differ in length");
  if (!data.sigma.empty() && data.sigma.size() != n) throw InputError("fit_generic: sigma and x differ in length");
  if (!data.group.empty() && data.group.size() != n) throw InputError("fit_generic: group and x differ in length");
  if (k == 0) throw InputError("fit_generic: no parameters");
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(data.x[i]) || !std::isfinite(data.y[i]))
      throw InputError("fit_generic: point " + std::to_string(i) + " is not finite");
    if (!data.sigma.empty() && !(data.sigma[i] > 0 && std::isfinite(data.sigma[i])))
      throw InputError("fit_generic: sigma of point " + std::to_string(i) +
                       " is not positive and finite (found " +
                       io::number::significant_unsigned_nan(data.sigma[i], 6) + ")");
  }
  FitResult fit;
  fit.model = model_name;
  std::vector<char> vary(k);
  int n_vary = 0;
  for (std::size_t j = 0; j < k; ++j) {
    Parameter& p = parameters[j];
    if (!std::isfinite(p.value)) throw InputError("parameter '" + p.name + "': start value is not finite");
    if (p.min > p.max) throw InputError("parameter '" + p.name + "': min > max");
    vary[j] = p.vary;
    n_vary += p.vary ? 1 : 0;
    if (p.vary && (p.value < p.min || p.value > p.max)) {
      const double c = std::clamp(p.value, p.min, p.max);
      fit.warnings.push_back(
          "start value of '" + p.name + "' (" + io::number::significant_unsigned_nan(p.value, 6) +
          ") was outside its bounds and was moved to " + io::number::significant_unsigned_nan(c, 6));
      p.value = c;
    }
  }
  if (static_cast<int>(n) <= n_vary)
    throw InputError("fit '" + model_name + "': " + std::to_string(n) + " points for " + std::to_string(n_vary) +
                     " varying parameters; need more points than parameters");
  std::vector<double> p(k);
  for (std::size_t j = 0; j < k; ++j) p[j] = parameters[j].value;
  {
    const int g0 = data.group.empty() ? 0 : data.group[0];
    if (!std::isfinite(value(data.x[0], g0, p.data())))
      throw InputError("fit '" + model_name + "': the model is not finite at the start values");
  }

  SolveOutcome out;
  double loss_a = 0.0;
  if (n_vary > 0) {
    out = solve(p, parameters, data, value, gradient, vary, options, LossKind::kNone, 0.0);
    if (out.termination == Termination::kConverged && options.loss == LossKind::kNone)
      out.iterations += polish(p, parameters, data, value, gradient, vary, n_vary);
    if (options.loss != LossKind::kNone) {
      loss_a = options.loss_scale;
      if (!(loss_a > 0)) {
        // Robust scale from the least-squares residuals: sigma = 1.4826 MAD; tuning 1.345 (Huber) and
        // 2.385 (Cauchy) give 95 % efficiency at the normal distribution.
        std::vector<double> r(n);
        for (std::size_t i = 0; i < n; ++i) {
          const int g = data.group.empty() ? 0 : data.group[i];
          const double sig = data.sigma.empty() ? 1.0 : data.sigma[i];
          r[i] = (data.y[i] - value(data.x[i], g, p.data())) / sig;
        }
        const double med = median(r);
        for (double& v : r) v = std::fabs(v - med);
        const double s = 1.4826 * median(r);
        loss_a = (options.loss == LossKind::kHuber ? 1.345 : 2.385) * (s > 0 ? s : 1.0);
      }
      const int it0 = out.iterations;
      out = solve(p, parameters, data, value, gradient, vary, options, options.loss, loss_a);
      out.iterations += it0;
    }
  } else {
    out.termination = Termination::kNothingToSolve;
    out.message = "no varying parameters: model evaluated at the given values";
  }
  for (std::size_t j = 0; j < k; ++j) parameters[j].value = p[j];
  fit.parameters = std::move(parameters);
  fit.x = data.x;
  fit.group = data.group;
  fit.group_names = data.group_names;
  fit.sigma = data.sigma;
  fit.observed = data.y;
  fit.fitted.resize(n);
  fit.residuals.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const int g = data.group.empty() ? 0 : data.group[i];
    fit.fitted[i] = value(data.x[i], g, p.data());
    fit.residuals[i] = data.y[i] - fit.fitted[i];
  }
  FitStatistics& s = fit.statistics;
  s.n_varying = n_vary;
  s.iterations = out.iterations;
  s.method = "Levenberg-Marquardt (Ceres " CERES_VERSION_STRING ")";
  if (options.loss != LossKind::kNone)
    s.method += ", " + std::string(to_string(options.loss)) + " loss (scale " +
                io::number::significant_unsigned_nan(loss_a, 4) + ")";
  s.method += gradient ? ", analytic derivatives" : ", central-difference derivatives";
  detail::fill_goodness(fit);

  // Weighted Jacobian of the varying parameters at the estimate; with a robust loss each row is multiplied by
  // sqrt(rho'(r^2)) (the IRLS weights at convergence), and the variance factor is sum(rho' r^2)/dof.
  Eigen::MatrixXd jw(static_cast<Eigen::Index>(n), n_vary);
  std::vector<double> grad(k);
  double robust_ss = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const int g = data.group.empty() ? 0 : data.group[i];
    const double sig = data.sigma.empty() ? 1.0 : data.sigma[i];
    model_gradient(value, gradient, data.x[i], g, p.data(), vary, grad.data());
    double w = 1.0;
    const double r = fit.residuals[i] / sig;
    if (options.loss != LossKind::kNone) {
      double rho[3];
      if (options.loss == LossKind::kHuber) ceres::HuberLoss(loss_a).Evaluate(r * r, rho);
      else ceres::CauchyLoss(loss_a).Evaluate(r * r, rho);
      w = rho[1];
    }
    robust_ss += w * r * r;
    const double sw = std::sqrt(w);
    int c = 0;
    for (std::size_t j = 0; j < k; ++j)
      if (vary[j]) jw(static_cast<Eigen::Index>(i), c++) = grad[j] / sig * sw;
  }
  const bool absolute = options.weights == WeightKind::kSd && options.absolute_sigma && !data.sigma.empty();
  s.covariance_scaled = !absolute;
  double scale = 1.0;
  if (!absolute) scale = options.loss != LossKind::kNone ? robust_ss / s.dof : s.reduced_chi2;
  detail::finish_fit(fit, out.termination, std::move(out.message), jw, scale);
  return fit;
}

namespace detail {

void finish_fit(FitResult& fit, Termination termination, std::string message, const Eigen::MatrixXd& jw,
                double scale) {
  FitStatistics& s = fit.statistics;
  s.termination = termination;
  s.converged = is_converged(termination);
  s.message = std::move(message);
  fill_covariance(fit, jw, scale);
  flag_bounds(fit);
  if (!s.converged) fit.warnings.push_back("the solver did not converge: " + s.message);
  if (s.durbin_watson < 1.0)
    fit.warnings.push_back("residuals are strongly autocorrelated (Durbin-Watson " +
                           io::number::significant_unsigned_nan(s.durbin_watson, 3) + ", runs test p " +
                           io::number::significant_unsigned_nan(s.runs_p, 3) +
                           "): the standard errors assume independent points and are likely too small");
}

}  // namespace detail

Band confidence_band(const FitResult& fit, const std::vector<double>& xq, const ModelValue& value,
                     const ModelGradient& gradient, int group) {
  Band band;
  band.x = xq;
  const std::size_t k = fit.parameters.size();
  std::vector<double> p(k), grad(k);
  std::vector<char> vary(k);
  std::vector<int> idx;
  for (std::size_t j = 0; j < k; ++j) {
    p[j] = fit.parameters[j].value;
    vary[j] = fit.parameters[j].vary;
    if (vary[j]) idx.push_back(static_cast<int>(j));
  }
  const double t = detail::t_quantile_975(fit.statistics.dof);
  const bool cov_ok = fit.statistics.covariance_ok &&
                      fit.covariance.rows() == static_cast<Eigen::Index>(idx.size()) &&
                      fit.covariance.cols() == static_cast<Eigen::Index>(idx.size());
  for (double x : xq) {
    const double y = value(x, group, p.data());
    double half = kNaN;
    if (cov_ok) {
      model_gradient(value, gradient, x, group, p.data(), vary, grad.data());
      Eigen::VectorXd g(static_cast<Eigen::Index>(idx.size()));
      for (std::size_t a = 0; a < idx.size(); ++a) g[static_cast<Eigen::Index>(a)] = grad[idx[a]];
      half = t * std::sqrt(std::max(0.0, g.dot(fit.covariance * g)));
    }
    band.y.push_back(y);
    band.low.push_back(y - half);
    band.high.push_back(y + half);
  }
  return band;
}

}  // namespace terrafit::calibration
