// Statistics of a least-squares fit: covariance from the Jacobian, Student-t confidence intervals (GSL),
// goodness of fit and residual diagnostics. Formulas and conventions: docs/statistics.md.
#include <gsl/gsl_cdf.h>

#include <algorithm>
#include <cmath>

#include "calibration/internal.h"
#include "terrafit/io/number_format.h"

namespace terrafit::calibration::detail {

double t_quantile_975(int dof) {
  if (dof <= 0) return kNaN;
  return gsl_cdf_tdist_Pinv(0.975, static_cast<double>(dof));
}

void runs_test(const std::vector<double>& r, double* z, double* p) {
  *z = kNaN;
  *p = kNaN;
  // Without data-dependent branches: residual signs are random, and a branch per sign mispredicted about every
  // other point (6 % of a fast-path fit's time in perf before this form).
  long n_pos = 0, n_signs = 0, runs = 0;
  long last = -1;  // sign of the previous counted residual: 1 positive, 0 negative, -1 none yet
  for (double v : r) {
    if (!(v != 0.0) || !std::isfinite(v)) continue;  // exact zeros and non-finite values: rare, predictable
    const long s = v > 0.0 ? 1 : 0;
    n_pos += s;
    ++n_signs;
    runs += s != last ? 1 : 0;
    last = s;
  }
  const long n_neg = n_signs - n_pos;
  if (n_pos < 2 || n_neg < 2) return;
  const double n1 = static_cast<double>(n_pos), n2 = static_cast<double>(n_neg), n = n1 + n2;
  const double mu = 2.0 * n1 * n2 / n + 1.0;
  const double var = (mu - 1.0) * (mu - 2.0) / (n - 1.0);
  if (!(var > 0)) return;
  *z = (static_cast<double>(runs) - mu) / std::sqrt(var);
  *p = 2.0 * gsl_cdf_ugaussian_Q(std::fabs(*z));
}

double durbin_watson(const std::vector<double>& r, const std::vector<int>& group) {
  double num = 0.0, den = 0.0;
  for (std::size_t i = 0; i < r.size(); ++i) {
    den += r[i] * r[i];
    if (i > 0 && (group.empty() || group[i] == group[i - 1])) num += (r[i] - r[i - 1]) * (r[i] - r[i - 1]);
  }
  return den > 0 ? num / den : kNaN;
}

void fill_covariance(FitResult& fit, const Eigen::MatrixXd& jw, double scale) {
  std::vector<int> idx;
  for (int k = 0; k < static_cast<int>(fit.parameters.size()); ++k)
    if (fit.parameters[k].vary) idx.push_back(k);
  const int m = static_cast<int>(idx.size());
  fit.covariance = Eigen::MatrixXd::Constant(m, m, kNaN);
  fit.correlation = Eigen::MatrixXd::Constant(m, m, kNaN);
  fit.statistics.covariance_ok = false;
  for (auto& p : fit.parameters) {
    p.stderr_ = kNaN;
    p.ci95_low = kNaN;
    p.ci95_high = kNaN;
  }
  if (m == 0) {
    fit.statistics.covariance_ok = true;
    return;
  }
  // Column (Jacobi) scaling makes the conditioning test independent of the parameters' units.
  Eigen::VectorXd d = jw.colwise().norm().transpose();
  bool finite = jw.allFinite() && std::isfinite(scale);
  std::string why;
  if (!finite) why = "the Jacobian is not finite at the estimate";
  for (int j = 0; j < m && why.empty(); ++j)
    if (!(d[j] > 0)) why = "parameter '" + fit.parameters[idx[j]].name + "' has no effect on the model";
  if (why.empty()) {
    // js = Q R (Householder): js and the m x m factor R have the same singular values and right singular
    // vectors, so the SVD runs on R (a 500 x 2 SVD cost more than the rest of a fast-path fit's statistics).
    // The factorisation's n x m storage is kept per thread: a fit of the same size (a batch, a profile scan)
    // then allocates nothing here; it holds one Jacobian's worth of memory per thread that fitted.
    thread_local Eigen::HouseholderQR<Eigen::MatrixXd> qr;
    qr.compute(jw * d.cwiseInverse().asDiagonal());
    const Eigen::MatrixXd r = qr.matrixQR().topRows(m).triangularView<Eigen::Upper>();
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(r, Eigen::ComputeFullV);
    const Eigen::VectorXd s = svd.singularValues();
    const double rcond = s.minCoeff() / s.maxCoeff();
    if (!(rcond > 1e-7)) {
      why =
          "J^T W J is singular or ill-conditioned (reciprocal condition number of the column-scaled "
          "Jacobian " +
          io::number::significant(rcond, 3) + " < 1e-7)";
    } else {
      const Eigen::MatrixXd v = svd.matrixV();
      Eigen::MatrixXd inv = v * s.array().square().inverse().matrix().asDiagonal() * v.transpose();
      Eigen::MatrixXd cov = d.cwiseInverse().asDiagonal() * inv * d.cwiseInverse().asDiagonal();
      fit.covariance = scale * cov;
      fit.statistics.covariance_ok = true;
    }
  }
  if (!fit.statistics.covariance_ok) {
    fit.warnings.push_back("covariance not estimable: " + why + "; standard errors are undefined");
    return;
  }
  const double t = t_quantile_975(fit.statistics.dof);
  for (int a = 0; a < m; ++a) {
    Parameter& p = fit.parameters[idx[a]];
    p.stderr_ = std::sqrt(std::max(0.0, fit.covariance(a, a)));
    p.ci95_low = p.value - t * p.stderr_;
    p.ci95_high = p.value + t * p.stderr_;
    for (int b = 0; b < m; ++b) {
      const double den = std::sqrt(fit.covariance(a, a) * fit.covariance(b, b));
      fit.correlation(a, b) = den > 0 ? fit.covariance(a, b) / den : kNaN;
    }
  }
}

void fill_goodness(FitResult& fit) {
  FitStatistics& s = fit.statistics;
  const std::size_t n = fit.observed.size();
  s.n_points = static_cast<int>(n);
  s.dof = s.n_points - s.n_varying;
  double chi2 = 0.0, ss_res = 0.0, mean = 0.0;
  // Weighted residuals r_i / sigma_i; unweighted they are the residuals themselves (r / 1 is exact), so no
  // copy is made.
  std::vector<double> weighted;
  if (!fit.sigma.empty()) weighted.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double w = fit.sigma.empty() ? fit.residuals[i] : (weighted[i] = fit.residuals[i] / fit.sigma[i]);
    chi2 += w * w;
    ss_res += fit.residuals[i] * fit.residuals[i];
    mean += fit.observed[i];
  }
  const std::vector<double>& wres = fit.sigma.empty() ? fit.residuals : weighted;
  mean /= static_cast<double>(n);
  double ss_tot = 0.0;
  for (double y : fit.observed) ss_tot += (y - mean) * (y - mean);
  const double nn = static_cast<double>(n), k = static_cast<double>(s.n_varying);
  s.chi2 = chi2;
  s.reduced_chi2 = s.dof > 0 ? chi2 / s.dof : kNaN;
  s.r2 = ss_tot > 0 ? 1.0 - ss_res / ss_tot : kNaN;
  s.adj_r2 = (s.dof > 0 && ss_tot > 0) ? 1.0 - (1.0 - s.r2) * (nn - 1.0) / s.dof : kNaN;
  s.rmse = std::sqrt(ss_res / nn);
  if (chi2 > 0) {
    s.aic = nn * std::log(chi2 / nn) + 2.0 * k;
    s.aicc = (nn - k - 1.0 > 0) ? s.aic + 2.0 * k * (k + 1.0) / (nn - k - 1.0) : kNaN;
    s.bic = nn * std::log(chi2 / nn) + k * std::log(nn);
  } else {
    s.aic = s.aicc = s.bic = -kInf;
  }
  s.durbin_watson = durbin_watson(wres, fit.group);
  runs_test(wres, &s.runs_z, &s.runs_p);
}

void flag_bounds(FitResult& fit) {
  for (auto& p : fit.parameters) {
    p.at_bound = false;
    if (!p.vary) continue;
    const auto near = [&](double b) {
      return std::isfinite(b) && std::fabs(p.value - b) <= 1e-8 * std::max(1.0, std::fabs(b));
    };
    if (near(p.min) || near(p.max)) {
      p.at_bound = true;
      fit.warnings.push_back("parameter '" + p.name +
                             "' = " + io::number::significant_unsigned_nan(p.value, 6) + " is at its " +
                             (near(p.min) ? "lower" : "upper") + " bound " +
                             io::number::significant_unsigned_nan(near(p.min) ? p.min : p.max, 6) +
                             ": the optimum lies outside the allowed range and its uncertainty is not valid");
    }
  }
}

namespace {
// Ranks 1..n with ties given their average rank.
std::vector<double> average_ranks(const std::vector<double>& v) {
  const std::size_t n = v.size();
  std::vector<std::size_t> order(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return v[a] < v[b]; });
  std::vector<double> rank(n);
  for (std::size_t i = 0; i < n;) {
    std::size_t j = i;
    while (j + 1 < n && v[order[j + 1]] == v[order[i]]) ++j;
    const double r = 0.5 * static_cast<double>(i + j) + 1.0;
    for (std::size_t k = i; k <= j; ++k) rank[order[k]] = r;
    i = j + 1;
  }
  return rank;
}
}  // namespace

double spearman_rho(const std::vector<double>& x, const std::vector<double>& y) {
  const std::size_t n = std::min(x.size(), y.size());
  if (n < 3) return kNaN;
  const std::vector<double> rx = average_ranks(std::vector<double>(x.begin(), x.begin() + static_cast<long>(n)));
  const std::vector<double> ry = average_ranks(std::vector<double>(y.begin(), y.begin() + static_cast<long>(n)));
  // Pearson correlation of the ranks (exact with ties, unlike 1 - 6 sum d^2 / (n (n^2 - 1))).
  const double mean = 0.5 * static_cast<double>(n + 1);
  double sxy = 0, sxx = 0, syy = 0;
  for (std::size_t i = 0; i < n; ++i) {
    sxy += (rx[i] - mean) * (ry[i] - mean);
    sxx += (rx[i] - mean) * (rx[i] - mean);
    syy += (ry[i] - mean) * (ry[i] - mean);
  }
  if (!(sxx > 0) || !(syy > 0)) return kNaN;
  return std::clamp(sxy / std::sqrt(sxx * syy), -1.0, 1.0);
}

double spearman_p_increasing(double rho, std::size_t n) {
  if (!std::isfinite(rho) || n < 3) return kNaN;
  if (rho >= 1.0) return 0.0;
  if (rho <= -1.0) return 1.0;
  const double df = static_cast<double>(n - 2);
  return gsl_cdf_tdist_Q(rho * std::sqrt(df / (1.0 - rho * rho)), df);
}

bool line_fit(const std::vector<double>& x, const std::vector<double>& y, double* c0, double* c1) {
  const std::size_t n = std::min(x.size(), y.size());
  if (n < 2) return false;
  double mx = 0, my = 0;
  for (std::size_t i = 0; i < n; ++i) {
    mx += x[i];
    my += y[i];
  }
  mx /= static_cast<double>(n);
  my /= static_cast<double>(n);
  double sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < n; ++i) {
    sxx += (x[i] - mx) * (x[i] - mx);
    sxy += (x[i] - mx) * (y[i] - my);
  }
  if (!(sxx > 0)) return false;
  *c1 = sxy / sxx;
  *c0 = my - *c1 * mx;
  return std::isfinite(*c0) && std::isfinite(*c1);
}

bool loglog_fit(const std::vector<double>& x, const std::vector<double>& y, double* c0, double* c1) {
  std::vector<double> lx, ly;
  for (std::size_t i = 0; i < std::min(x.size(), y.size()); ++i)
    if (x[i] > 0 && y[i] > 0 && std::isfinite(x[i]) && std::isfinite(y[i])) {
      lx.push_back(std::log(x[i]));
      ly.push_back(std::log(y[i]));
    }
  return line_fit(lx, ly, c0, c1);
}

}  // namespace terrafit::calibration::detail
