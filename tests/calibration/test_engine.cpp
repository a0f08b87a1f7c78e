// The generic Ceres engine against independent references: GSL's gsl_multifit_nlinear, NIST StRD certified
// values, closed forms for the statistics; and the flags for fixed parameters, bounds, singular covariance,
// non-convergence and robust losses.
#include <gsl/gsl_blas.h>
#include <gsl/gsl_cdf.h>
#include <gsl/gsl_multifit_nlinear.h>
#include <gsl/gsl_vector.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "terrafit/calibration/fit.h"
#include "terrafit/calibration/power_fit.h"
#include "terrafit/error.h"

namespace tc = terrafit::calibration;

namespace {

double power_value(double z, int, const double* p) { return p[0] * std::pow(z, p[1]); }
void power_grad(double z, int, const double* p, double* g) {
  g[0] = std::pow(z, p[1]);
  g[1] = p[0] * std::pow(z, p[1]) * std::log(z);
}

tc::Parameter param(const char* name, double v, double lo = -tc::kInf, double hi = tc::kInf, bool vary = true) {
  tc::Parameter p;
  p.name = name;
  p.value = v;
  p.min = lo;
  p.max = hi;
  p.vary = vary;
  return p;
}

// A fixed, reproducible curve P = K Z^n + noise (K = 2e5 Pa m^-n, n = 1.1, 3 % noise).
tc::DataSet power_curve(int n = 120, unsigned seed = 7, double noise = 0.03) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> nd(0.0, 1.0);
  tc::DataSet d;
  for (int i = 1; i <= n; ++i) {
    const double z = 0.06 * i / n;
    const double p = 2e5 * std::pow(z, 1.1);
    d.x.push_back(z);
    d.y.push_back(p * (1.0 + noise * nd(rng)) + 50.0 * nd(rng));
  }
  return d;
}

// ---- GSL reference solver ------------------------------------------------------------------------------
int gsl_f(const gsl_vector* x, void* data, gsl_vector* f) {
  const auto* d = static_cast<const tc::DataSet*>(data);
  const double p[2] = {gsl_vector_get(x, 0), gsl_vector_get(x, 1)};
  for (std::size_t i = 0; i < d->x.size(); ++i) gsl_vector_set(f, i, power_value(d->x[i], 0, p) - d->y[i]);
  return GSL_SUCCESS;
}
int gsl_df(const gsl_vector* x, void* data, gsl_matrix* J) {
  const auto* d = static_cast<const tc::DataSet*>(data);
  const double p[2] = {gsl_vector_get(x, 0), gsl_vector_get(x, 1)};
  double g[2];
  for (std::size_t i = 0; i < d->x.size(); ++i) {
    power_grad(d->x[i], 0, p, g);
    gsl_matrix_set(J, i, 0, g[0]);
    gsl_matrix_set(J, i, 1, g[1]);
  }
  return GSL_SUCCESS;
}

struct GslFit {
  double p[2], se[2], chi2;
};
GslFit gsl_reference(const tc::DataSet& d, double p0, double p1) {
  gsl_multifit_nlinear_fdf fdf;
  fdf.f = gsl_f;
  fdf.df = gsl_df;
  fdf.fvv = nullptr;
  fdf.n = d.x.size();
  fdf.p = 2;
  fdf.params = const_cast<tc::DataSet*>(&d);
  gsl_multifit_nlinear_parameters params = gsl_multifit_nlinear_default_parameters();
  params.trs = gsl_multifit_nlinear_trs_lm;
  gsl_multifit_nlinear_workspace* w = gsl_multifit_nlinear_alloc(gsl_multifit_nlinear_trust, &params, fdf.n, 2);
  gsl_vector* x = gsl_vector_alloc(2);
  gsl_vector_set(x, 0, p0);
  gsl_vector_set(x, 1, p1);
  gsl_multifit_nlinear_init(x, &fdf, w);
  int info = 0;
  gsl_multifit_nlinear_driver(500, 1e-15, 1e-15, 1e-15, nullptr, nullptr, &info, w);
  gsl_matrix* covar = gsl_matrix_alloc(2, 2);
  gsl_multifit_nlinear_covar(gsl_multifit_nlinear_jac(w), 0.0, covar);
  double chi2 = 0;
  gsl_blas_ddot(gsl_multifit_nlinear_residual(w), gsl_multifit_nlinear_residual(w), &chi2);
  GslFit out;
  const double s2 = chi2 / static_cast<double>(fdf.n - 2);
  for (int k = 0; k < 2; ++k) {
    out.p[k] = gsl_vector_get(gsl_multifit_nlinear_position(w), static_cast<std::size_t>(k));
    out.se[k] = std::sqrt(s2 * gsl_matrix_get(covar, static_cast<std::size_t>(k), static_cast<std::size_t>(k)));
  }
  out.chi2 = chi2;
  gsl_matrix_free(covar);
  gsl_vector_free(x);
  gsl_multifit_nlinear_free(w);
  return out;
}

double rel(double a, double b) { return std::fabs(a - b) / std::fabs(b); }
// Log relative error (number of matching significant digits), as NIST StRD scores a result.
double lre(double est, double cert) {
  const double r = rel(est, cert);
  return r == 0 ? 15.0 : -std::log10(r);
}

}  // namespace

TEST(Calibration, EstimatesAndStandardErrorsAgreeWithGslMultifitNlinear) {
  const tc::DataSet d = power_curve();
  const tc::FitResult f =
      tc::fit_generic("power", {param("K", 1e5), param("n", 1.0)}, d, power_value, power_grad, {});
  const GslFit g = gsl_reference(d, 1e5, 1.0);
  ASSERT_TRUE(f.usable());
  for (int k = 0; k < 2; ++k) {
    EXPECT_LT(rel(f.parameters[static_cast<std::size_t>(k)].value, g.p[k]), 1e-6) << k;
    EXPECT_LT(rel(f.parameters[static_cast<std::size_t>(k)].stderr_, g.se[k]), 1e-6) << k;
  }
  EXPECT_LT(rel(f.statistics.chi2, g.chi2), 1e-9);
  EXPECT_TRUE(f.statistics.covariance_scaled);
}

TEST(Calibration, CentralDifferencesMatchAnalyticGradient) {
  const tc::DataSet d = power_curve();
  const auto fa = tc::fit_generic("power", {param("K", 1e5), param("n", 1.0)}, d, power_value, power_grad, {});
  const auto fn = tc::fit_generic("power", {param("K", 1e5), param("n", 1.0)}, d, power_value, nullptr, {});
  ASSERT_TRUE(fn.usable());
  for (std::size_t k = 0; k < 2; ++k) {
    EXPECT_LT(rel(fn.parameters[k].value, fa.parameters[k].value), 1e-7);
    EXPECT_LT(rel(fn.parameters[k].stderr_, fa.parameters[k].stderr_), 1e-4);
  }
  EXPECT_NE(fn.statistics.method.find("central-difference"), std::string::npos);
}

// NIST StRD nonlinear regression, Misra1a (lower difficulty): y = b1 (1 - exp(-b2 x)).
// Data and certified values typed from https://www.itl.nist.gov/div898/strd/nls/data/misra1a.shtml
// (Misra, D., 1978, NIST dental research monomolecular adsorption study).
TEST(Calibration, NistMisra1aCertifiedValuesToSixDigits) {
  const double y[] = {10.07, 14.73, 17.94, 23.93, 29.61, 35.18, 40.02,
                      44.82, 50.76, 55.05, 61.01, 66.40, 75.47, 81.78};
  const double x[] = {77.6, 114.9, 141.1, 190.8, 239.9, 289.0, 332.8,
                      378.4, 434.8, 477.3, 536.8, 593.1, 689.1, 760.0};
  tc::DataSet d;
  d.x.assign(std::begin(x), std::end(x));
  d.y.assign(std::begin(y), std::end(y));
  const double b1 = 2.3894212918E+02, sd1 = 2.7070075241E+00;
  const double b2 = 5.5015643181E-04, sd2 = 7.2668688436E-06;
  const double rss = 1.2455138894E-01;
  auto value = [](double xv, int, const double* p) { return p[0] * (1.0 - std::exp(-p[1] * xv)); };
  auto grad = [](double xv, int, const double* p, double* g) {
    g[0] = 1.0 - std::exp(-p[1] * xv);
    g[1] = p[0] * xv * std::exp(-p[1] * xv);
  };
  for (auto start : {std::pair{500.0, 1e-4}, std::pair{250.0, 5e-4}}) {
    const auto f = tc::fit_generic("misra1a", {param("b1", start.first), param("b2", start.second)}, d, value,
                                   grad, {});
    ASSERT_TRUE(f.usable()) << f.full_report();
    EXPECT_GE(lre(f.value("b1"), b1), 6.0);
    EXPECT_GE(lre(f.value("b2"), b2), 6.0);
    EXPECT_GE(lre(f.param("b1").stderr_, sd1), 6.0);
    EXPECT_GE(lre(f.param("b2").stderr_, sd2), 6.0);
    EXPECT_GE(lre(f.statistics.chi2, rss), 6.0);
    EXPECT_EQ(f.statistics.dof, 12);
  }
}

// NIST StRD nonlinear regression, DanWood (lower difficulty): y = b1 x^b2, a power law like Bernstein's.
// Data and certified values typed from https://www.itl.nist.gov/div898/strd/nls/data/danwood.shtml
// (Daniel, C. and F. S. Wood, 1980, Fitting Equations to Data).
TEST(Calibration, NistDanWoodPowerLawCertifiedValuesToSixDigits) {
  tc::DataSet d;
  d.x = {1.309, 1.471, 1.490, 1.565, 1.611, 1.680};
  d.y = {2.138, 3.421, 3.597, 4.340, 4.882, 5.660};
  const double b1 = 7.6886226176E-01, sd1 = 1.8281973860E-02;
  const double b2 = 3.8604055871E+00, sd2 = 5.1726610913E-02;
  const double rss = 4.3173084083E-03;
  for (auto start : {std::pair{1.0, 5.0}, std::pair{0.7, 4.0}}) {
    const auto f = tc::fit_generic("danwood", {param("b1", start.first), param("b2", start.second)}, d, power_value,
                                   power_grad, {});
    ASSERT_TRUE(f.usable()) << f.full_report();
    EXPECT_GE(lre(f.value("b1"), b1), 6.0);
    EXPECT_GE(lre(f.value("b2"), b2), 6.0);
    EXPECT_GE(lre(f.param("b1").stderr_, sd1), 6.0);
    EXPECT_GE(lre(f.param("b2").stderr_, sd2), 6.0);
    EXPECT_GE(lre(f.statistics.chi2, rss), 6.0);
  }
}

TEST(Calibration, FixedParameterIsNotMoved) {
  const tc::DataSet d = power_curve();
  const auto f = tc::fit_generic("power", {param("K", 1e5), param("n", 1.3, -tc::kInf, tc::kInf, false)}, d,
                                 power_value, power_grad, {});
  EXPECT_EQ(f.value("n"), 1.3);
  EXPECT_TRUE(std::isnan(f.param("n").stderr_));
  EXPECT_EQ(f.statistics.n_varying, 1);
  EXPECT_EQ(f.covariance.rows(), 1);
  // With n fixed, K is the linear least-squares solution sum(y z^n) / sum(z^2n).
  double num = 0, den = 0;
  for (std::size_t i = 0; i < d.x.size(); ++i) {
    num += d.y[i] * std::pow(d.x[i], 1.3);
    den += std::pow(d.x[i], 2.6);
  }
  EXPECT_LT(rel(f.value("K"), num / den), 1e-9);
}

TEST(Calibration, ParameterAtBoundIsFlaggedAndNotUsable) {
  const tc::DataSet d = power_curve();
  const auto f = tc::fit_generic("power", {param("K", 1e5), param("n", 1.0, 0.0, 1.0)}, d, power_value,
                                 power_grad, {});
  EXPECT_TRUE(f.param("n").at_bound);
  EXPECT_NEAR(f.value("n"), 1.0, 1e-10);
  EXPECT_FALSE(f.usable());
  ASSERT_FALSE(f.warnings.empty());
  EXPECT_NE(f.full_report().find("at boundary"), std::string::npos);
}

TEST(Calibration, SingularCovarianceIsFlagged) {
  // y = a b x: only the product is identifiable.
  tc::DataSet d;
  for (int i = 1; i <= 20; ++i) {
    d.x.push_back(i);
    d.y.push_back(6.0 * i + 0.1 * std::sin(i));
  }
  auto value = [](double x, int, const double* p) { return p[0] * p[1] * x; };
  auto grad = [](double x, int, const double* p, double* g) {
    g[0] = p[1] * x;
    g[1] = p[0] * x;
  };
  const auto f = tc::fit_generic("product", {param("a", 1.0), param("b", 2.0)}, d, value, grad, {});
  EXPECT_FALSE(f.statistics.covariance_ok);
  EXPECT_FALSE(f.usable());
  EXPECT_TRUE(std::isnan(f.param("a").stderr_));
  EXPECT_NEAR(f.value("a") * f.value("b"), 6.0, 0.01);
}

TEST(Calibration, NonConvergenceIsFlagged) {
  const tc::DataSet d = power_curve();
  tc::FitOptions o;
  o.max_iterations = 1;
  const auto f = tc::fit_generic("power", {param("K", 1.0), param("n", 3.0)}, d, power_value, power_grad, o);
  EXPECT_FALSE(f.statistics.converged);
  EXPECT_FALSE(f.usable());
  EXPECT_NE(f.full_report().find("did not converge"), std::string::npos);
}

TEST(Calibration, RobustLossDownweightsAnOutlier) {
  tc::DataSet d;
  for (int i = 0; i < 30; ++i) {
    d.x.push_back(i);
    d.y.push_back(2.0 + 0.5 * i + 0.05 * std::sin(1.7 * i));
  }
  d.y[15] += 30.0;  // one gross outlier
  auto value = [](double x, int, const double* p) { return p[0] + p[1] * x; };
  auto grad = [](double x, int, const double*, double* g) {
    g[0] = 1.0;
    g[1] = x;
  };
  const auto ls = tc::fit_generic("line", {param("c", 0.0), param("m", 1.0)}, d, value, grad, {});
  for (tc::LossKind k : {tc::LossKind::kHuber, tc::LossKind::kCauchy}) {
    tc::FitOptions o;
    o.loss = k;
    const auto rb = tc::fit_generic("line", {param("c", 0.0), param("m", 1.0)}, d, value, grad, o);
    EXPECT_LT(std::fabs(rb.value("c") - 2.0), 0.2 * std::fabs(ls.value("c") - 2.0)) << tc::to_string(k);
    EXPECT_NEAR(rb.value("m"), 0.5, 0.01);
    EXPECT_TRUE(rb.usable());
  }
}

TEST(Calibration, AbsoluteSigmaIsNotRescaledByReducedChi2) {
  tc::DataSet d = power_curve();
  for (double y : d.y) d.sigma.push_back(0.03 * std::fabs(y) + 50.0);
  tc::FitOptions scaled;
  scaled.weights = tc::WeightKind::kSd;
  tc::FitOptions absolute = scaled;
  absolute.absolute_sigma = true;
  const auto fs = tc::fit_generic("power", {param("K", 1e5), param("n", 1.0)}, d, power_value, power_grad, scaled);
  const auto fa = tc::fit_generic("power", {param("K", 1e5), param("n", 1.0)}, d, power_value, power_grad, absolute);
  EXPECT_FALSE(fa.statistics.covariance_scaled);
  EXPECT_TRUE(fs.statistics.covariance_scaled);
  EXPECT_LT(rel(fa.value("K"), fs.value("K")), 1e-9);
  EXPECT_LT(rel(fs.param("K").stderr_, fa.param("K").stderr_ * std::sqrt(fs.statistics.reduced_chi2)), 1e-9);
  EXPECT_NE(fa.full_report().find("absolute"), std::string::npos);
}

TEST(Calibration, StatisticsMatchClosedForms) {
  // Straight line through exact OLS: R^2, AIC/BIC, Student-t interval and the delta-method band all have
  // closed forms.
  tc::DataSet d;
  const int n = 12;
  for (int i = 0; i < n; ++i) {
    d.x.push_back(i);
    d.y.push_back(1.0 + 2.0 * i + ((i % 3) - 1) * 0.3 + (i % 2 ? 0.1 : -0.1));
  }
  auto value = [](double x, int, const double* p) { return p[0] + p[1] * x; };
  auto grad = [](double x, int, const double*, double* g) {
    g[0] = 1.0;
    g[1] = x;
  };
  const auto f = tc::fit_generic("line", {param("c", 0.0), param("m", 1.0)}, d, value, grad, {});
  double mx = 0, my = 0;
  for (int i = 0; i < n; ++i) {
    mx += d.x[i] / n;
    my += d.y[i] / n;
  }
  double sxx = 0, sxy = 0, syy = 0;
  for (int i = 0; i < n; ++i) {
    sxx += (d.x[i] - mx) * (d.x[i] - mx);
    sxy += (d.x[i] - mx) * (d.y[i] - my);
    syy += (d.y[i] - my) * (d.y[i] - my);
  }
  const double m = sxy / sxx, c = my - m * mx;
  double rss = 0;
  for (int i = 0; i < n; ++i) rss += std::pow(d.y[i] - c - m * d.x[i], 2);
  const double s2 = rss / (n - 2);
  EXPECT_NEAR(f.value("m"), m, 1e-9);
  EXPECT_NEAR(f.value("c"), c, 1e-9);
  EXPECT_NEAR(f.param("m").stderr_, std::sqrt(s2 / sxx), 1e-9);
  const double t = gsl_cdf_tdist_Pinv(0.975, n - 2);
  EXPECT_NEAR(f.param("m").ci95_high - f.value("m"), t * std::sqrt(s2 / sxx), 1e-9);
  EXPECT_NEAR(f.statistics.r2, 1.0 - rss / syy, 1e-12);
  EXPECT_NEAR(f.statistics.adj_r2, 1.0 - (rss / (n - 2)) / (syy / (n - 1)), 1e-12);
  EXPECT_NEAR(f.statistics.aic, n * std::log(rss / n) + 4.0, 1e-9);
  EXPECT_NEAR(f.statistics.aicc, n * std::log(rss / n) + 4.0 + 12.0 / (n - 3), 1e-9);
  EXPECT_NEAR(f.statistics.bic, n * std::log(rss / n) + 2.0 * std::log(n), 1e-9);
  EXPECT_NEAR(f.statistics.rmse, std::sqrt(rss / n), 1e-12);
  EXPECT_NEAR(std::fabs(f.correlation(0, 1)), std::fabs(-mx / std::sqrt(sxx / n + mx * mx)), 1e-9);
  // Delta-method band of a line: t s sqrt(1/n + (x - xbar)^2 / Sxx).
  const tc::Band b = tc::confidence_band(f, {0.0, 5.5, 20.0}, value, grad);
  for (std::size_t k = 0; k < b.x.size(); ++k) {
    const double half = t * std::sqrt(s2 * (1.0 / n + std::pow(b.x[k] - mx, 2) / sxx));
    EXPECT_NEAR(b.high[k] - b.y[k], half, 1e-9);
    EXPECT_NEAR(b.y[k] - b.low[k], half, 1e-9);
  }
}

TEST(Calibration, DurbinWatsonAndRunsTestOnKnownResiduals) {
  // Fitting a line to a parabola leaves residuals with one sign pattern (+ - +): few runs, DW << 2.
  tc::DataSet d;
  for (int i = 0; i < 40; ++i) {
    d.x.push_back(i);
    d.y.push_back(0.05 * (i - 19.5) * (i - 19.5));
  }
  auto value = [](double x, int, const double* p) { return p[0] + p[1] * x; };
  const auto f = tc::fit_generic("line", {param("c", 0.0), param("m", 0.0)}, d, value, nullptr, {});
  double num = 0, den = 0;
  long pos = 0, neg = 0, runs = 0;
  int last = 0;
  for (std::size_t i = 0; i < f.residuals.size(); ++i) {
    den += f.residuals[i] * f.residuals[i];
    if (i) num += std::pow(f.residuals[i] - f.residuals[i - 1], 2);
    const int s = f.residuals[i] > 0 ? 1 : -1;
    (s > 0 ? pos : neg)++;
    if (s != last) ++runs;
    last = s;
  }
  EXPECT_NEAR(f.statistics.durbin_watson, num / den, 1e-12);
  EXPECT_LT(f.statistics.durbin_watson, 0.2);
  EXPECT_EQ(runs, 3);
  const double mu = 2.0 * pos * neg / 40.0 + 1.0, var = (mu - 1) * (mu - 2) / 39.0;
  EXPECT_NEAR(f.statistics.runs_z, (runs - mu) / std::sqrt(var), 1e-12);
  EXPECT_LT(f.statistics.runs_p, 1e-4);
}

TEST(Calibration, TooFewPointsIsAnInputError) {
  tc::DataSet d;
  d.x = {0.01, 0.02};
  d.y = {1.0, 2.0};
  EXPECT_THROW(tc::fit_generic("power", {param("K", 1.0), param("n", 1.0)}, d, power_value, power_grad, {}),
               terrafit::InputError);
  tc::FitOptions bad;
  bad.absolute_sigma = true;
  std::string why;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_FALSE(why.empty());
  EXPECT_THROW(tc::loss_kind_from_string("l1"), terrafit::InputError);
  EXPECT_EQ(tc::loss_kind_from_string("huber"), tc::LossKind::kHuber);
}

TEST(Calibration, FastPathAndReferenceCeresAgreeWithFullFit) {
  const tc::DataSet d = power_curve(500, 11);
  const auto full = tc::fit_generic("power", {param("K", 1e5), param("n", 1.0)}, d, power_value, power_grad, {});
  const tc::PowerLawFit fast = tc::fit_power_law_fast(d.x, d.y);
  const tc::PowerLawFit ref = tc::fit_power_law_reference(d.x, d.y);
  ASSERT_TRUE(fast.converged);
  ASSERT_TRUE(ref.converged);
  EXPECT_LT(rel(fast.K, full.value("K")), 1e-7);
  EXPECT_LT(rel(fast.n, full.value("n")), 1e-7);
  // Default Solver::Options stop at a relative cost change of 1e-6: agreement to ~1e-5 only.
  EXPECT_LT(rel(ref.K, full.value("K")), 1e-4);
  EXPECT_LT(rel(fast.sse, full.statistics.chi2), 1e-9);
  const auto batch = tc::fit_power_law_batch({d.x, d.x}, {d.y, d.y}, 2);
  ASSERT_EQ(batch.size(), 2u);
  EXPECT_EQ(batch[1].K, fast.K);
}

TEST(Calibration, TheSolverSaysHowItStoppedAsATypedStatusThatSurvivesJson) {
  const tc::DataSet d = power_curve();
  const tc::FitResult ok = tc::fit_generic("power", {param("K", 1e5), param("n", 1.0)}, d, power_value, power_grad, {});
  EXPECT_EQ(ok.statistics.termination, tc::Termination::kConverged);
  EXPECT_TRUE(ok.statistics.converged);
  // One iteration from a far start cannot meet the tolerances: stopped by the limit, not converged.
  tc::FitOptions one;
  one.max_iterations = 1;
  const tc::FitResult capped =
      tc::fit_generic("power", {param("K", 1.0), param("n", 3.0)}, d, power_value, power_grad, one);
  EXPECT_EQ(capped.statistics.termination, tc::Termination::kIterationLimit) << capped.statistics.message;
  EXPECT_FALSE(capped.statistics.converged);
  EXPECT_FALSE(capped.usable());
  // Nothing varies: nothing to solve, the model evaluated at the given values.
  tc::Parameter K = param("K", 1e5), n = param("n", 1.0);
  K.vary = n.vary = false;
  const tc::FitResult fixed = tc::fit_generic("power", {K, n}, d, power_value, power_grad, {});
  EXPECT_EQ(fixed.statistics.termination, tc::Termination::kNothingToSolve);
  // JSON: written as a word, read back; a document from before the field derives it from `converged`; an
  // unknown word is bad input.
  nlohmann::json j = capped.to_json();
  EXPECT_EQ(j["statistics"]["termination"], "iteration-limit");
  EXPECT_EQ(tc::FitResult::from_json(j).statistics.termination, tc::Termination::kIterationLimit);
  nlohmann::json old = ok.to_json();
  old["statistics"].erase("termination");
  EXPECT_EQ(tc::FitResult::from_json(old).statistics.termination, tc::Termination::kConverged);
  j["statistics"]["termination"] = "stopped";
  EXPECT_THROW(tc::FitResult::from_json(j), terrafit::InputError);
}
