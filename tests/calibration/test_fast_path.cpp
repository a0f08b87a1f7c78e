// The power-law fast path of fit_pressure_sinkage (detail::fit_power_law_full) gives the general Ceres path's
// result with every statistic to 1e-9 relative, and leaves to the general path what it cannot certify.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "calibration/internal.h"
#include "terrafit/calibration/fit.h"
#include "terrafit/error.h"
#include "terrafit/geometry/foot.h"

namespace {

namespace tc = terrafit::calibration;
using terrafit::Curve;
using terrafit::geometry::Foot;
using terrafit::geometry::FootShape;

constexpr double kRel = 1e-9;

// Pressure curve P = K Z^n (1 + rel e1) + abs e2 at `count` depths from zmax / count to zmax.
Curve pressure_curve(double K, double n, int count, double zmax, double rel, double abs, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> nd(0.0, 1.0);
  Curve c;
  for (int i = 1; i <= count; ++i) {
    const double z = zmax * i / count;
    c.depth_m.push_back(z);
    c.pressure_Pa.push_back(K * std::pow(z, n) * (1.0 + rel * nd(rng)) + abs * nd(rng));
  }
  return c;
}

tc::ModelOptions general_only() {
  tc::ModelOptions o;
  o.fit.allow_fast_path = false;
  return o;
}

bool is_fast(const tc::FitResult& f) { return f.statistics.fast_path; }

void expect_rel(double fast, double general, double tol, const std::string& what) {
  if (std::isnan(general)) {
    EXPECT_TRUE(std::isnan(fast)) << what;
    return;
  }
  EXPECT_LE(std::fabs(fast - general), tol * std::max(std::fabs(fast), std::fabs(general)) + 1e-300)
      << what << ": fast " << fast << " general " << general;
}

// Every field of the two results, numbers to `tol` relative; the method, fast_path, message and iteration
// count say which solver ran and are allowed to differ.
void expect_same_result(const tc::FitResult& fast, const tc::FitResult& general, double tol) {
  ASSERT_EQ(fast.parameters.size(), general.parameters.size());
  EXPECT_EQ(fast.model, general.model);
  EXPECT_EQ(fast.target, general.target);
  EXPECT_EQ(fast.x_name, general.x_name);
  for (std::size_t j = 0; j < fast.parameters.size(); ++j) {
    const tc::Parameter& a = fast.parameters[j];
    const tc::Parameter& b = general.parameters[j];
    EXPECT_EQ(a.name, b.name);
    EXPECT_EQ(a.unit, b.unit);
    EXPECT_EQ(a.vary, b.vary);
    EXPECT_EQ(a.min, b.min);
    EXPECT_EQ(a.max, b.max);
    EXPECT_EQ(a.at_bound, b.at_bound);
    expect_rel(a.value, b.value, tol, a.name + " value");
    expect_rel(a.stderr_, b.stderr_, tol, a.name + " stderr");
    expect_rel(a.ci95_low, b.ci95_low, tol, a.name + " ci95_low");
    expect_rel(a.ci95_high, b.ci95_high, tol, a.name + " ci95_high");
  }
  ASSERT_EQ(fast.covariance.rows(), general.covariance.rows());
  ASSERT_EQ(fast.covariance.cols(), general.covariance.cols());
  for (Eigen::Index r = 0; r < fast.covariance.rows(); ++r)
    for (Eigen::Index c = 0; c < fast.covariance.cols(); ++c) {
      expect_rel(fast.covariance(r, c), general.covariance(r, c), tol, "covariance");
      expect_rel(fast.correlation(r, c), general.correlation(r, c), tol, "correlation");
    }
  const tc::FitStatistics& a = fast.statistics;
  const tc::FitStatistics& b = general.statistics;
  EXPECT_EQ(a.n_points, b.n_points);
  EXPECT_EQ(a.n_varying, b.n_varying);
  EXPECT_EQ(a.dof, b.dof);
  EXPECT_EQ(a.converged, b.converged);
  EXPECT_EQ(a.termination, b.termination);
  EXPECT_EQ(a.covariance_scaled, b.covariance_scaled);
  EXPECT_EQ(a.covariance_ok, b.covariance_ok);
  expect_rel(a.chi2, b.chi2, tol, "chi2");
  expect_rel(a.reduced_chi2, b.reduced_chi2, tol, "reduced_chi2");
  expect_rel(a.r2, b.r2, tol, "r2");
  expect_rel(a.adj_r2, b.adj_r2, tol, "adj_r2");
  expect_rel(a.rmse, b.rmse, tol, "rmse");
  expect_rel(a.aic, b.aic, tol, "aic");
  expect_rel(a.aicc, b.aicc, tol, "aicc");
  expect_rel(a.bic, b.bic, tol, "bic");
  expect_rel(a.durbin_watson, b.durbin_watson, tol, "durbin_watson");
  expect_rel(a.runs_z, b.runs_z, tol, "runs_z");
  expect_rel(a.runs_p, b.runs_p, tol, "runs_p");
  EXPECT_EQ(fast.x, general.x);
  EXPECT_EQ(fast.observed, general.observed);
  EXPECT_EQ(fast.sigma, general.sigma);
  EXPECT_EQ(fast.group, general.group);
  EXPECT_EQ(fast.group_names, general.group_names);
  ASSERT_EQ(fast.fitted.size(), general.fitted.size());
  for (std::size_t i = 0; i < fast.fitted.size(); ++i) {
    expect_rel(fast.fitted[i], general.fitted[i], tol, "fitted " + std::to_string(i));
    // A residual is a difference: its error is relative to the observation, not to itself.
    EXPECT_LE(std::fabs(fast.residuals[i] - general.residuals[i]), tol * std::fabs(general.observed[i]) + 1e-300)
        << "residual " << i;
  }
  EXPECT_EQ(fast.warnings, general.warnings);
  EXPECT_EQ(fast.context, general.context);
  EXPECT_EQ(fast.usable(), general.usable());
  EXPECT_EQ(fast.why_not_usable(), general.why_not_usable());
  // The 95 % band at depths inside and beyond the data.
  std::vector<double> zq;
  const double zmax = fast.x.back();
  for (int i = 1; i <= 25; ++i) zq.push_back(1.2 * zmax * i / 25);
  const tc::Band bf = tc::confidence_band(fast, zq);
  const tc::Band bg = tc::confidence_band(general, zq);
  ASSERT_EQ(bf.y.size(), bg.y.size());
  for (std::size_t i = 0; i < bf.y.size(); ++i) {
    expect_rel(bf.y[i], bg.y[i], tol, "band y");
    expect_rel(bf.low[i], bg.low[i], tol, "band low");
    expect_rel(bf.high[i], bg.high[i], tol, "band high");
  }
}

TEST(FastFullStatistics, EqualsGeneralCeresPathOnSeveralCurves) {
  const Foot foot = Foot::paper(FootShape::kCircular);
  struct Case {
    const char* what;
    Curve curve;
  };
  const std::vector<Case> cases = {
      {"the benchmark's 500-point curve (n > 1)", pressure_curve(2.4921e5, 1.09116, 500, 0.06, 0.02, 20.0, 1)},
      {"noisy, n < 1", pressure_curve(8.0e4, 0.62, 240, 0.05, 0.08, 150.0, 7)},
      {"n = 1.8, few points", pressure_curve(3.0e6, 1.8, 12, 0.04, 0.03, 5.0, 3)},
      {"very noisy, n ~ 0.3", pressure_curve(1.0e4, 0.3, 80, 0.03, 0.2, 200.0, 11)},
      {"three points", pressure_curve(2.0e5, 1.2, 3, 0.03, 0.05, 0.0, 5)},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    const tc::FitResult fast = tc::fit_pressure_sinkage(c.curve, foot);
    const tc::FitResult general = tc::fit_pressure_sinkage(c.curve, foot, general_only());
    EXPECT_TRUE(is_fast(fast)) << fast.statistics.method << " / " << fast.statistics.message;
    EXPECT_FALSE(is_fast(general));
    expect_same_result(fast, general, kRel);
    // fit_model (what `terrafit fit --model pressure-sinkage` calls) takes the same path.
    const tc::FitResult via_model = tc::fit_model(terrafit::models::ModelKind::kPressureSinkage, c.curve, foot);
    EXPECT_TRUE(is_fast(via_model));
    expect_same_result(via_model, general, kRel);
  }
}

TEST(FastFullStatistics, CovarianceIsTheInverseOfJTJFromTheAnalyticJacobianTimesReducedChi2) {
  const Curve c = pressure_curve(2.4921e5, 1.09116, 500, 0.06, 0.02, 20.0, 1);
  const tc::FitResult f = tc::fit_pressure_sinkage(c, Foot::paper(FootShape::kCircular));
  ASSERT_TRUE(is_fast(f));
  // J^T J of P = K Z^n written out: d/dK = Z^n, d/dn = K Z^n ln Z; its 2x2 inverse in closed form.
  const double K = f.value("K"), n = f.value("n");
  double a00 = 0, a01 = 0, a11 = 0;
  for (double z : f.x) {
    const double zn = std::pow(z, n), g1 = K * zn * std::log(z);
    a00 += zn * zn;
    a01 += zn * g1;
    a11 += g1 * g1;
  }
  const double det = a00 * a11 - a01 * a01, s2 = f.statistics.reduced_chi2;
  expect_rel(f.covariance(0, 0), s2 * a11 / det, kRel, "C_KK");
  expect_rel(f.covariance(1, 1), s2 * a00 / det, kRel, "C_nn");
  expect_rel(f.covariance(0, 1), -s2 * a01 / det, kRel, "C_Kn");
  expect_rel(f.covariance(1, 0), -s2 * a01 / det, kRel, "C_nK");
  // Student-t interval: value -/+ t(0.975, dof) SE.
  const double t = tc::detail::t_quantile_975(f.statistics.dof);
  expect_rel(f.param("K").ci95_high, K + t * std::sqrt(s2 * a11 / det), kRel, "K ci95_high");
  expect_rel(f.param("n").ci95_low, n - t * std::sqrt(s2 * a00 / det), kRel, "n ci95_low");
}

TEST(FastFullStatistics, RobustLossGoesThroughTheGeneralPathAndRejectsTheOutliers) {
  // Exact law with every 10th point 50 % high: Huber brings K, n back near the truth, least squares does not.
  Curve c = pressure_curve(2.0e5, 1.1, 200, 0.05, 0.0, 0.0, 1);
  for (std::size_t i = 5; i < c.size(); i += 10) c.pressure_Pa[i] *= 1.5;
  const Foot foot = Foot::paper(FootShape::kCircular);
  tc::ModelOptions o;
  o.fit.loss = tc::LossKind::kHuber;
  const tc::FitResult robust = tc::fit_pressure_sinkage(c, foot, o);
  EXPECT_FALSE(is_fast(robust));
  EXPECT_NE(robust.statistics.method.find("huber loss"), std::string::npos);
  EXPECT_NEAR(robust.value("n"), 1.1, 0.01);
  EXPECT_NEAR(robust.value("K") / 2.0e5, 1.0, 0.05);
  const tc::FitResult ls = tc::fit_pressure_sinkage(c, foot);
  EXPECT_TRUE(is_fast(ls));
  EXPECT_GT(ls.value("K") / 2.0e5, 1.03);  // pulled up by the outliers
  // The same robust fit with the fast path forbidden: identical, since the fast path was not used.
  o.fit.allow_fast_path = false;
  const tc::FitResult robust_general = tc::fit_pressure_sinkage(c, foot, o);
  expect_same_result(robust, robust_general, 0.0);
  EXPECT_EQ(robust.statistics.iterations, robust_general.statistics.iterations);
}

TEST(FastFullStatistics, WeightedFitGoesThroughTheGeneralPath) {
  Curve c = pressure_curve(2.0e5, 1.1, 60, 0.05, 0.02, 10.0, 2);
  for (double p : c.pressure_Pa) c.sd_Pa.push_back(0.02 * std::fabs(p) + 10.0);
  tc::ModelOptions o;
  o.fit.weights = tc::WeightKind::kSd;
  const tc::FitResult f = tc::fit_pressure_sinkage(c, Foot::paper(FootShape::kCircular), o);
  EXPECT_FALSE(is_fast(f));
  EXPECT_EQ(f.sigma.size(), c.size());
}

TEST(FastFullStatistics, BoundActiveFitGoesThroughTheGeneralPathWithItsKnownAnswer) {
  // A negative (tensile) pressure: the best K >= 0 is the bound K = 0, which the general path reports as at
  // its bound and not usable.
  Curve c;
  for (int i = 1; i <= 30; ++i) {
    c.depth_m.push_back(1e-3 * i);
    c.pressure_Pa.push_back(-50.0 - 100.0 * i);
  }
  const Foot foot = Foot::paper(FootShape::kCircular);
  const tc::FitResult f = tc::fit_pressure_sinkage(c, foot);
  EXPECT_FALSE(is_fast(f));
  const tc::FitResult g = tc::fit_pressure_sinkage(c, foot, general_only());
  expect_same_result(f, g, 0.0);
  EXPECT_TRUE(f.param("K").at_bound);
  EXPECT_GE(f.value("K"), 0.0);
  EXPECT_LE(f.value("K"), 1e-8);  // Ceres stops at the bound to within its own margin (1e-12 here)
  EXPECT_FALSE(f.usable());
  EXPECT_EQ(f.why_not_usable().rfind("parameter 'K' = ", 0), 0u) << f.why_not_usable();
  EXPECT_NE(f.why_not_usable().find("is at a bound"), std::string::npos) << f.why_not_usable();
}

TEST(FastFullStatistics, NonConvergedFastSolveFallsBackToTheGeneralPath) {
  // One iteration allowed: the fast path needs more (TinySolver + certificate), so the general path reports
  // its iteration limit, exactly as without the fast path.
  const Curve c = pressure_curve(2.4921e5, 1.09116, 500, 0.06, 0.02, 20.0, 1);
  tc::ModelOptions o;
  o.fit.max_iterations = 1;
  const Foot foot = Foot::paper(FootShape::kCircular);
  const tc::FitResult f = tc::fit_pressure_sinkage(c, foot, o);
  EXPECT_FALSE(is_fast(f));
  o.fit.allow_fast_path = false;
  const tc::FitResult g = tc::fit_pressure_sinkage(c, foot, o);
  expect_same_result(f, g, 0.0);
  EXPECT_EQ(f.statistics.message, g.statistics.message);
  EXPECT_EQ(f.usable(), g.usable());
}

TEST(FastFullStatistics, DegenerateCurvesKeepTheirUsableStatusAndMessage) {
  const Foot foot = Foot::paper(FootShape::kCircular);
  auto with = [](std::vector<double> p) {
    Curve c;
    for (std::size_t i = 0; i < p.size(); ++i) c.depth_m.push_back(1e-3 * static_cast<double>(i + 1));
    c.pressure_Pa = std::move(p);
    return c;
  };
  const std::vector<std::pair<const char*, Curve>> cases = {
      {"constant", with(std::vector<double>(40, 1234.5))},
      {"zeros", with(std::vector<double>(40, 0.0))},
      {"three points", with({1000.0, 1900.0, 3100.0})},
      {"three exact points", with({1000.0, 2000.0, 3000.0})},
  };
  for (const auto& [what, c] : cases) {
    SCOPED_TRACE(what);
    const tc::FitResult f = tc::fit_pressure_sinkage(c, foot);
    const tc::FitResult g = tc::fit_pressure_sinkage(c, foot, general_only());
    EXPECT_EQ(f.usable(), g.usable());
    EXPECT_EQ(f.why_not_usable(), g.why_not_usable());
    EXPECT_EQ(f.warnings, g.warnings);
    if (is_fast(f)) expect_same_result(f, g, kRel);
  }
}

}  // namespace

namespace {

TEST(FastFullStatistics, BatchEqualsFitModelForEveryStatisticOnEveryThreadCount) {
  // The batch runs fit_pressure_sinkage curve by curve on its threads; its results must be fit_model's to
  // 1e-12 relative (issue 20; in fact bit for bit: the same code on the same doubles), whichever thread
  // fitted a curve and whatever ran on that thread before (its per-thread work space).
  const Foot foot = Foot::paper(FootShape::kCircular);
  std::vector<Curve> curves = {
      pressure_curve(2.4921e5, 1.09116, 500, 0.06, 0.02, 20.0, 1),
      pressure_curve(8.0e4, 0.62, 240, 0.05, 0.08, 150.0, 7),
      pressure_curve(3.0e6, 1.8, 12, 0.04, 0.03, 5.0, 3),
      pressure_curve(1.0e4, 0.3, 80, 0.03, 0.2, 200.0, 11),
  };
  Curve tensile;  // the general path (K at its bound)
  for (int i = 1; i <= 30; ++i) {
    tensile.depth_m.push_back(1e-3 * i);
    tensile.pressure_Pa.push_back(-50.0 - 100.0 * i);
  }
  curves.push_back(tensile);
  for (int rep = 0; rep < 40; ++rep) curves.push_back(curves[static_cast<std::size_t>(rep % 5)]);
  for (int threads : {1, 2, 3}) {
    SCOPED_TRACE("threads " + std::to_string(threads));
    const std::vector<tc::FitResult> batch = tc::fit_pressure_sinkage_batch(curves, foot, {}, threads);
    ASSERT_EQ(batch.size(), curves.size());
    for (std::size_t i = 0; i < curves.size(); ++i) {
      SCOPED_TRACE("curve " + std::to_string(i));
      const tc::FitResult one = tc::fit_model(terrafit::models::ModelKind::kPressureSinkage, curves[i], foot);
      expect_same_result(batch[i], one, 1e-12);
      EXPECT_EQ(batch[i].statistics.fast_path, one.statistics.fast_path);
      EXPECT_EQ(batch[i].statistics.termination, one.statistics.termination);
      EXPECT_EQ(batch[i].statistics.iterations, one.statistics.iterations);
      EXPECT_EQ(batch[i].statistics.method, one.statistics.method);
      EXPECT_EQ(batch[i].statistics.message, one.statistics.message);
    }
    EXPECT_TRUE(batch[0].statistics.fast_path);
    EXPECT_FALSE(batch[4].statistics.fast_path);
  }
}

TEST(FastFullStatistics, BatchRethrowsTheFirstFailingCurvesError) {
  const Foot foot = Foot::paper(FootShape::kCircular);
  std::vector<Curve> curves(64, pressure_curve(2.0e5, 1.1, 50, 0.05, 0.02, 10.0, 4));
  Curve two_points;
  two_points.depth_m = {0.01, 0.02};
  two_points.pressure_Pa = {1.0, 2.0};
  Curve descending = curves[0];
  std::swap(descending.depth_m[3], descending.depth_m[4]);
  curves[37] = descending;  // depth must increase
  curves[50] = two_points;  // too few points
  for (int threads : {1, 2, 4}) {
    try {
      tc::fit_pressure_sinkage_batch(curves, foot, {}, threads);
      ADD_FAILURE() << "no error with " << threads << " threads";
    } catch (const terrafit::InputError& e) {
      EXPECT_NE(std::string(e.what()).find("depth must increase"), std::string::npos) << e.what();
    }
  }
}

// The area law A = a Z^b is the same power law: the fast path gives the general path's result with every
// statistic to 1e-9 relative, on the curved feet's exact A(Z) (which is not a pure power law, so the residuals
// are real) and on measured-style areas with scatter; a flat foot's constant area (an exact fit, chi^2 = 0) is
// left to the general path, which finds b = 0.
TEST(FastFullStatistics, AreaLawFitsEqualTheGeneralPathAndAFlatFootsConstantAreaGoesTheGeneralWay) {
  for (FootShape shape : {FootShape::kHemispherical, FootShape::kSemicylindrical}) {
    const Foot foot = Foot::paper(shape);
    const tc::FitResult fast = tc::fit_area_law(foot, 200);
    const tc::FitResult general = tc::fit_area_law(foot, 200, general_only());
    EXPECT_TRUE(is_fast(fast)) << fast.statistics.message;
    EXPECT_FALSE(is_fast(general));
    expect_same_result(fast, general, kRel);
  }
  std::mt19937 rng(11);
  std::normal_distribution<double> nd(0.0, 1.0);
  std::vector<double> z, a;
  for (int i = 1; i <= 80; ++i) {
    z.push_back(0.02 * i / 80);
    a.push_back(0.05 * std::pow(z.back(), 0.6) * (1.0 + 0.01 * nd(rng)));
  }
  const tc::FitResult fast = tc::fit_area_law(z, a);
  EXPECT_TRUE(is_fast(fast));
  expect_same_result(fast, tc::fit_area_law(z, a, general_only()), kRel);
  EXPECT_NEAR(fast.parameters[1].value, 0.6, 0.02);
  const tc::FitResult flat = tc::fit_area_law(Foot::paper(FootShape::kCircular), 50);
  EXPECT_FALSE(is_fast(flat));
  EXPECT_NEAR(flat.parameters[1].value, 0.0, 1e-9);
}

}  // namespace
