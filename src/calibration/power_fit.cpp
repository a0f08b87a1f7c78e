// Fast P = K Z^n fits on ceres::TinySolver, and the straightforward Ceres set-up kept as the reference
// (docs/performance.md, section "Calibration").
#include "terrafit/calibration/power_fit.h"

#include <ceres/ceres.h>
#include <ceres/tiny_solver.h>

#include <algorithm>
#include <cmath>
#include <thread>

#include "calibration/internal.h"
#include "terrafit/error.h"
#include "terrafit/io/number_format.h"

namespace terrafit::calibration {

namespace {

// Residual r_i = exp(c + n ln z_i) - y_i / s with c = ln(K / s): one exp per point gives both the value and,
// times 1 and ln z_i, the two Jacobian columns. s (the RMS of y) makes the cost O(n) whatever the unit of y,
// so TinySolver's absolute function tolerance is meaningful.
struct PowerFunctor {
  using Scalar = double;
  enum { NUM_RESIDUALS = Eigen::Dynamic, NUM_PARAMETERS = 2 };
  const double* lz;
  const double* y;
  Eigen::Index n;
  // TinySolver evaluates a trial point without Jacobian and, if it accepts it, the same point again with the
  // Jacobian: the exponentials of the trial are cached so that each iteration costs one pass of exp.
  double* e_trial;  // n values of work space
  double* e_final;  // n values: the exponentials of the last Jacobian evaluation (TinySolver's final x)
  mutable double x_trial[2] = {kNaN, kNaN};
  mutable double x_jacobian[2] = {kNaN, kNaN};  // where e_final was computed
  int NumResiduals() const { return static_cast<int>(n); }
  // Scalar loops: glibc's exp is faster than Eigen's SSE2 packet exp on a baseline x86-64 build.
  bool operator()(const double* x, double* residuals, double* jacobian) const {
    double acc = 0.0;
    if (jacobian) {
      double* j0 = jacobian;
      double* j1 = jacobian + n;
      const bool cached = x[0] == x_trial[0] && x[1] == x_trial[1];
      for (Eigen::Index i = 0; i < n; ++i) {
        const double e = cached ? e_trial[i] : std::exp(x[0] + x[1] * lz[i]);
        e_final[i] = e;
        j0[i] = e;
        j1[i] = e * lz[i];
        residuals[i] = e - y[i];
        acc += e;
      }
      x_jacobian[0] = x[0];
      x_jacobian[1] = x[1];
      return std::isfinite(acc);
    }
    for (Eigen::Index i = 0; i < n; ++i) {
      e_trial[i] = std::exp(x[0] + x[1] * lz[i]);
      residuals[i] = e_trial[i] - y[i];
      acc += e_trial[i];
    }
    x_trial[0] = x[0];
    x_trial[1] = x[1];
    return std::isfinite(acc);
  }
};

struct PowerResidual {
  PowerResidual(double z, double y) : z_(z), y_(y) {}
  template <typename T>
  bool operator()(const T* K, const T* n, T* r) const {
    r[0] = K[0] * ceres::pow(T(z_), n[0]) - T(y_);
    return true;
  }
  double z_, y_;
};

}  // namespace

PowerLawFit fit_power_law_fast(const double* z, const double* y, std::size_t count, PowerLawWorkspace& work) {
  work.log_z.resize(count);
  work.y.resize(count);
  std::size_t m = 0;
  // One pass: ln z, and the start value from the log-log regression over the points with y > 0, weighted by
  // y^2 so that it approximates least squares on the linear scale (d ln y = dy / y); LM then only polishes it.
  double ss = 0.0, sw = 0, swx = 0, swy = 0, swxx = 0, swxy = 0;
  int positive = 0;
  for (std::size_t i = 0; i < count; ++i) {
    if (!(z[i] > 0)) continue;
    const double l = std::log(z[i]), v = y[i];
    work.log_z[m] = l;
    work.y[m] = v;
    ss += v * v;
    ++m;
    if (v > 0) {
      const double w = v * v, ly = std::log(v);
      sw += w;
      swx += w * l;
      swy += w * ly;
      swxx += w * l * l;
      swxy += w * l * ly;
      ++positive;
    }
  }
  PowerLawFit out;
  if (m < 3 || !(ss > 0) || !std::isfinite(ss)) return out;
  const Eigen::Index n = static_cast<Eigen::Index>(m);
  const double s = std::sqrt(ss / static_cast<double>(m));
  Eigen::Map<Eigen::ArrayXd>(work.y.data(), n) *= 1.0 / s;
  Eigen::Vector2d x(-std::log(s), 1.0);
  const double det = sw * swxx - swx * swx;
  if (det > 0 && positive >= 2) {
    x[1] = (sw * swxy - swx * swy) / det;
    x[0] = (swy - x[1] * swx) / sw - std::log(s);
  }
  work.scratch.resize(m);
  work.e_final.resize(m);
  PowerFunctor f{work.log_z.data(), work.y.data(), n, work.scratch.data(), work.e_final.data()};
  thread_local ceres::TinySolver<PowerFunctor> solver;  // keeps its buffers between fits
  solver.options.max_num_iterations = 100;
  solver.options.function_tolerance = 1e-13 * static_cast<double>(m);
  solver.options.parameter_tolerance = 1e-11;
  solver.options.gradient_tolerance = 1e-14;
  const auto& summary = solver.Solve(f, &x);
  // e_final at the returned x: TinySolver's last Jacobian evaluation, or the accepted trial it stopped on
  // without one (COST_CHANGE_TOO_SMALL), else recomputed.
  if (!(x[0] == f.x_jacobian[0] && x[1] == f.x_jacobian[1])) {
    if (x[0] == f.x_trial[0] && x[1] == f.x_trial[1])
      std::copy(work.scratch.begin(), work.scratch.end(), work.e_final.begin());
    else
      for (Eigen::Index i = 0; i < n; ++i) work.e_final[static_cast<std::size_t>(i)] = std::exp(x[0] + x[1] * work.log_z[static_cast<std::size_t>(i)]);
  }
  out.y_scale = s;
  out.K = s * std::exp(x[0]);
  out.n = x[1];
  out.sse = 2.0 * summary.final_cost * s * s;
  out.iterations = summary.iterations;
  out.converged = summary.status != ceres::TinySolver<PowerFunctor>::HIT_MAX_ITERATIONS &&
                  std::isfinite(out.K) && std::isfinite(out.n);
  return out;
}

PowerLawFit fit_power_law_fast(const std::vector<double>& z, const std::vector<double>& y) {
  if (z.size() != y.size()) throw InputError("power-law fit: z and y differ in length");
  PowerLawWorkspace w;
  return fit_power_law_fast(z.data(), y.data(), z.size(), w);
}

PowerLawFit fit_power_law_reference(const std::vector<double>& z, const std::vector<double>& y) {
  if (z.size() != y.size()) throw InputError("power-law fit: z and y differ in length");
  const auto [c, e] = guess_power_law(z, y);
  double K = c, n = e;
  ceres::Problem problem;
  for (std::size_t i = 0; i < z.size(); ++i) {
    if (!(z[i] > 0)) continue;
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<PowerResidual, 1, 1, 1>(new PowerResidual(z[i], y[i])),
                             nullptr, &K, &n);
  }
  ceres::Solver::Options options;  // defaults, as a first Ceres program would have them
  options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  PowerLawFit out;
  out.K = K;
  out.n = n;
  out.sse = 2.0 * summary.final_cost;
  out.iterations = static_cast<int>(summary.iterations.size());
  out.converged = summary.termination_type == ceres::CONVERGENCE;
  return out;
}

namespace detail {

bool fit_power_law_full(const std::string& model_name, const std::vector<Parameter>& parameters,
                        DataSet& data, const FitOptions& options, FitResult* out) {
  // Conditions of use (anything else: the general Ceres path, which also reports bad input).
  if (!options.allow_fast_path || !options.IsValid(nullptr) || options.loss != LossKind::kNone || !data.sigma.empty()) return false;
  if (!data.group.empty() || parameters.size() != 2) return false;
  const Parameter& pk = parameters[0];
  const Parameter& pn = parameters[1];
  if (!pk.vary || !pn.vary || !(pk.min <= 0) || pk.max != kInf || pn.min != -kInf || pn.max != kInf) return false;
  const std::size_t m = data.x.size();
  if (m < 3 || data.y.size() != m) return false;
  for (std::size_t i = 0; i < m; ++i)
    if (!(data.x[i] > 0) || !std::isfinite(data.x[i]) || !std::isfinite(data.y[i])) return false;

  thread_local PowerLawWorkspace ws;
  const PowerLawFit f = fit_power_law_fast(data.x.data(), data.y.data(), m, ws);
  if (!f.converged || !(f.K > 0)) return false;
  // ws.log_z[i] = std::log(data.x[i]) for every point (all x > 0): the same ln Z as power_value's.
  const double* lz = ws.log_z.data();
  const double* y = data.y.data();
  const Eigen::Index n = static_cast<Eigen::Index>(m);

  // Certification: Gauss-Newton steps delta = (J^T J)^-1 J^T r on the analytic Jacobian of P = K Z^n, at most
  // four; the estimate is accepted when the step is <= 1e-10 relative in K and in n. The last evaluation
  // (residuals, Jacobian) is the one the statistics use, at exactly the accepted parameters.
  constexpr double kStepTol = 1e-10;
  double K = f.K, e = f.n;
  // Per-thread storage (a batch allocates it once per thread): finish_fit only reads it.
  thread_local Eigen::MatrixXd jw;
  jw.resize(n, 2);
  bool certified = false;
  int gn_steps = 0;
  double last_step = kNaN;
  // TinySolver's last Jacobian evaluation was at exactly (K, n) = (s e^c, n): Z^n = e_final / e^c there, so
  // the first pass needs no exp (rounding-level difference from exp(n ln Z)); later passes call exp.
  // After a step dn, Z^n changes by the factor exp(dn ln Z) = 1 + t + t^2/2 + t^3/6 (t = dn ln Z) to within
  // t^4/24 <= 4e-22 relative when |t| <= 1e-5, i.e. to rounding: such a pass needs no exp either.
  const double* ef = ws.e_final.data();
  const double inv_ec = f.y_scale / f.K;
  double* zn_prev = ws.scratch.data();  // Z^n of the previous pass (TinySolver is done with it)
  double lz_max = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) lz_max = std::max(lz_max, std::fabs(lz[i]));
  double dn_prev = 0.0;
  for (int pass = 0; pass < 5; ++pass) {
    const bool taylor = pass > 0 && std::fabs(dn_prev) * lz_max <= 1e-5;
    // power_value / power_grad: K exp(n ln z), d/dK = Z^n, d/dn = K Z^n ln Z. First Z^n, by the pass's
    // rule; then the normal equations from it. Fitted values, residuals and the Jacobian are written once,
    // after the last pass.
    if (pass == 0) {
      for (Eigen::Index i = 0; i < n; ++i) zn_prev[i] = ef[i] * inv_ec;
    } else if (taylor) {
      for (Eigen::Index i = 0; i < n; ++i) {
        const double t = dn_prev * lz[i];
        zn_prev[i] *= 1.0 + t * (1.0 + t * (0.5 + t * (1.0 / 6.0)));
      }
    } else {
      for (Eigen::Index i = 0; i < n; ++i) zn_prev[i] = std::exp(e * lz[i]);
    }
    // Sums over even and odd points kept apart: two independent chains of additions the compiler can run
    // side by side (one SSE2 register each), instead of one chain of dependent additions per sum.
    double a00[2] = {0, 0}, a01[2] = {0, 0}, a11[2] = {0, 0}, b0[2] = {0, 0}, b1[2] = {0, 0};
    Eigen::Index i = 0;
    for (; i + 1 < n; i += 2)
      for (int l = 0; l < 2; ++l) {
        const double zn = zn_prev[i + l], g1 = K * zn * lz[i + l], ri = y[i + l] - K * zn;
        a00[l] += zn * zn;
        a01[l] += zn * g1;
        a11[l] += g1 * g1;
        b0[l] += zn * ri;
        b1[l] += g1 * ri;
      }
    for (; i < n; ++i) {
      const double zn = zn_prev[i], g1 = K * zn * lz[i], ri = y[i] - K * zn;
      a00[0] += zn * zn;
      a01[0] += zn * g1;
      a11[0] += g1 * g1;
      b0[0] += zn * ri;
      b1[0] += g1 * ri;
    }
    const double A00 = a00[0] + a00[1], A01 = a01[0] + a01[1], A11 = a11[0] + a11[1];
    const double B0 = b0[0] + b0[1], B1 = b1[0] + b1[1];
    const double det = A00 * A11 - A01 * A01;
    if (!(A00 > 0) || !(A11 > 0) || !(det > 0) || !std::isfinite(det)) return false;
    const double dK = (A11 * B0 - A01 * B1) / det, dn = (A00 * B1 - A01 * B0) / det;
    if (!std::isfinite(dK) || !std::isfinite(dn)) return false;
    last_step = std::max(std::fabs(dK) / K, std::fabs(e) > 0 ? std::fabs(dn) / std::fabs(e) : kInf);
    if (last_step <= kStepTol) {
      certified = true;
      break;
    }
    if (pass == 4) break;
    K += dK;
    e += dn;
    dn_prev = dn;
    ++gn_steps;
    if (!(K > 0) || !std::isfinite(e)) return false;
  }
  if (!certified) return false;
  // K must lie away from its lower bound (flag_bounds' 1e-8 test): at or near it the general path decides.
  if (!(K - pk.min > 1e-8 * std::max(1.0, std::fabs(pk.min)))) return false;
  const int iterations = f.iterations + gn_steps;
  if (iterations > options.max_iterations) return false;
  // The statistics' evaluation: the certified pass's Z^n and K, the same expressions as its sums.
  std::vector<double> fitted(m), resid(m);
  {
    double* j0 = jw.col(0).data();
    double* j1 = jw.col(1).data();
    for (Eigen::Index i = 0; i < n; ++i) {
      const double zn = zn_prev[i], fi = K * zn;
      fitted[static_cast<std::size_t>(i)] = fi;
      resid[static_cast<std::size_t>(i)] = y[i] - fi;
      j0[i] = zn;
      j1[i] = K * zn * lz[i];
    }
  }

  FitResult fit;
  fit.model = model_name;
  fit.parameters = parameters;
  fit.parameters[0].value = K;
  fit.parameters[1].value = e;
  fit.fitted = std::move(fitted);
  fit.residuals = std::move(resid);
  // The data become the result's x and observed (moved, not copied; given back if the path declines below).
  fit.x = std::move(data.x);
  fit.observed = std::move(data.y);
  fit.group_names = data.group_names;
  FitStatistics& s = fit.statistics;
  s.n_varying = 2;
  s.iterations = iterations;
  s.fast_path = true;
  s.method = "Levenberg-Marquardt (Ceres " CERES_VERSION_STRING
             " TinySolver, power-law fast path), analytic derivatives";
  fill_goodness(fit);
  // Degenerate data: a constant curve (SS_tot = 0, R^2 undefined) or a fit exact to rounding (residuals
  // below 1e-12 of the data's RMS, where the statistics are rounding noise): the general path decides.
  double ss_y = 0.0;
  for (double v : fit.observed) ss_y += v * v;
  if (!(s.chi2 > 1e-24 * ss_y) || !std::isfinite(s.r2)) {
    data.x = std::move(fit.x);  // give the data back untouched for the general path
    data.y = std::move(fit.observed);
    return false;
  }
  // Certified above: the fast path only ever returns a converged estimate (anything else falls back).
  finish_fit(fit, Termination::kConverged,
             "fast path: TinySolver then " + std::to_string(gn_steps) +
                 " Gauss-Newton step(s); last relative step " + io::number::significant(last_step, 2) +
                 " <= 1e-10",
             jw, s.reduced_chi2);
  *out = std::move(fit);
  return true;
}

}  // namespace detail

std::vector<PowerLawFit> fit_power_law_batch(const std::vector<std::vector<double>>& z,
                                             const std::vector<std::vector<double>>& y, int threads) {
  if (z.size() != y.size()) throw InputError("power-law batch: z and y hold different numbers of curves");
  if (threads < 1) throw InputError("power-law batch: threads must be >= 1");
  for (std::size_t i = 0; i < z.size(); ++i)
    if (z[i].size() != y[i].size())
      throw InputError("power-law batch: curve " + std::to_string(i) + " has z and y of different lengths");
  std::vector<PowerLawFit> out(z.size());
  auto work = [&](std::size_t begin, std::size_t end) {
    PowerLawWorkspace ws;
    for (std::size_t i = begin; i < end; ++i) out[i] = fit_power_law_fast(z[i].data(), y[i].data(), z[i].size(), ws);
  };
  const std::size_t t = std::min<std::size_t>(static_cast<std::size_t>(threads), std::max<std::size_t>(1, z.size()));
  std::vector<std::thread> pool;
  const std::size_t chunk = (z.size() + t - 1) / t;
  for (std::size_t k = 1; k < t; ++k)
    pool.emplace_back(work, std::min(z.size(), k * chunk), std::min(z.size(), (k + 1) * chunk));
  work(0, std::min(z.size(), chunk));
  for (auto& th : pool) th.join();
  return out;
}

}  // namespace terrafit::calibration
