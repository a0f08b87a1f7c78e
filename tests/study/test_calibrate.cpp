// The DEM calibration's response surface against closed forms, its choice against the solution of known
// surfaces, and its run loop (cache, interruption, runs without a heap) with an evaluator whose answer is known.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <stdexcept>

#include "terrafit/error.h"
#include "terrafit/study/calibrate.h"

namespace fs = std::filesystem;
using namespace terrafit;
using namespace terrafit::study;

namespace {

// The 3 x 3 design with 2 replicates: y = f(u, v) + d on replicate 1 and - d on replicate 2.
template <class F>
void design(F f, double d, std::vector<double>& u, std::vector<double>& v, std::vector<double>& y) {
  for (int i = -1; i <= 1; ++i)
    for (int j = -1; j <= 1; ++j)
      for (double e : {d, -d}) {
        u.push_back(i), v.push_back(j), y.push_back(f(i, j) + e);
      }
}

fs::path fresh(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("terrafit_calibrate_" + std::to_string(::getpid())) / name;
  fs::remove_all(p);
  return p;
}

// Angle = 20 + 15 mu_s + 42.7 mu_r, density = 1500 - 200 mu_s - 854.1 mu_r, each +- a replicate's noise by the
// seed's parity: sand 3's Table 2 targets (33.27 deg, 1294.59 kg/m^3) meet at mu_s = 0.6, mu_r = 0.1 (to 1e-4).
struct KnownSand {
  int calls = 0, fail_at = -1;
  BulkOutcome operator()(double s, double r, std::uint64_t seed) {
    if (++calls == fail_at) throw std::runtime_error("interrupted");
    const double sign = seed % 2 ? 1.0 : -1.0;
    BulkOutcome o;
    o.angle_deg = 20.0 + 15.0 * s + 42.7 * r + 0.3 * sign;
    o.density_kg_m3 = 1500.0 - 200.0 * s - 854.1 * r + 3.0 * sign;
    if (s < 0.11 && r < 1e-9 && seed == 1) {  // one corner run gives no heap
      o.angle_deg = std::numeric_limits<double>::quiet_NaN();
      o.problem = "no heap";
    }
    o.cpu_seconds = 1.0;
    return o;
  }
};

}  // namespace

TEST(CalibrateDem, QuadraticSurfaceRecoversItsCoefficientsPureErrorAndCovariance) {
  std::vector<double> u, v, y;
  const double d = 0.5;
  design([](double a, double b) { return 3.0 + 2.0 * a - 1.0 * b + 0.5 * a * a - 0.25 * b * b + 0.75 * a * b; }, d, u, v, y);
  const QuadraticSurface s = fit_quadratic_surface(u, v, y);
  const std::array<double, 6> want = {3.0, 2.0, -1.0, 0.5, -0.25, 0.75};
  for (int k = 0; k < 6; ++k) EXPECT_NEAR(s.b[k], want[k], 1e-12) << k;
  // The quadratic passes through every point's mean: SSE = SS_pe = 18 d^2 on 18 - 6 dof; no lack of fit.
  EXPECT_NEAR(s.residual_sd, std::sqrt(18 * d * d / 12.0), 1e-12);
  EXPECT_NEAR(s.lof_F, 0.0, 1e-9);
  EXPECT_NEAR(s.lof_p, 1.0, 1e-9);
  EXPECT_EQ(s.n, 18);
  EXPECT_EQ(s.points, 9);
  // u and u v are orthogonal to every other column of this design: var(b1) = s^2 / sum u^2 = s^2 / 12, var(b5) =
  // s^2 / sum (u v)^2 = s^2 / 8.
  const double s2 = s.residual_sd * s.residual_sd;
  EXPECT_NEAR(s.cov[1][1], s2 / 12.0, 1e-12);
  EXPECT_NEAR(s.cov[5][5], s2 / 8.0, 1e-12);
  EXPECT_NEAR(s.se(1.0, 0.0) * s.se(1.0, 0.0), s.cov[0][0] + 2 * s.cov[0][1] + 2 * s.cov[0][3] + s.cov[1][1] +
                                                    2 * s.cov[1][3] + s.cov[3][3], 1e-12);
}

TEST(CalibrateDem, LackOfFitFlagsATermTheQuadraticCannotFollow) {
  std::vector<double> u, v, y;
  design([](double a, double b) { return 1.0 + a * a * b * b; }, 1e-3, u, v, y);  // u^2 v^2: 1 at the corners only
  const QuadraticSurface s = fit_quadratic_surface(u, v, y);
  EXPECT_LT(s.lof_p, 1e-6);
  EXPECT_GT(s.lof_F, 1e4);
}

TEST(CalibrateDem, FewerThanSixDesignPointsAreNotASurface) {
  EXPECT_THROW(fit_quadratic_surface({-1, 0, 1, -1, 1, -1, 1}, {-1, -1, -1, 1, 1, 1, 1}, {1, 2, 3, 4, 5, 6, 7}), SolverError);
  EXPECT_THROW(fit_quadratic_surface({0, 1, 0, 1, 0, 1}, {0, 0, 1, 1, 0, 0}, {1, 2, 3, 4, 5, 6}), SolverError);
}

TEST(CalibrateDem, ChoiceMeetsBothTargetsWhereTheirPlanesCross) {
  QuadraticSurface a, r;
  a.b = {30, 5, 2, 0, 0, 0};        // angle: 5 u + 2 v = 1 at the target 31
  r.b = {1300, -40, 60, 0, 0, 0};   // density: -40 u + 60 v = -10 at the target 1290
  const SurfaceChoice c = choose_on_surfaces(a, 31.0, 1.0, &r, 1290.0, 5.0, {0, 0});
  // 76 v = -2, u = (1 - 2 v) / 5; the grid's step is 0.01.
  EXPECT_NEAR(c.v, -2.0 / 76.0, 0.006);
  EXPECT_NEAR(c.u, (1.0 + 4.0 / 76.0) / 5.0, 0.006);
  EXPECT_LT(c.chi2, 0.1);
}

TEST(CalibrateDem, AngleAloneTakesTheContourPointNearestTheTable3Set) {
  QuadraticSurface a;
  a.b = {30, 5, 2, 0, 0, 0};
  // The line 5 u + 2 v = 0 nearest (0.5, 0.5): p - (n . p) / |n|^2 n with n = (5, 2).
  const SurfaceChoice c = choose_on_surfaces(a, 30.0, 1.0, nullptr, 0, 0, {0.5, 0.5});
  EXPECT_NEAR(c.u, 0.5 - 3.5 / 29.0 * 5.0, 0.005);
  EXPECT_NEAR(c.v, 0.5 - 3.5 / 29.0 * 2.0, 0.005);
  EXPECT_NEAR(5 * c.u + 2 * c.v, 0.0, 1e-9);  // on the contour itself
}

TEST(CalibrateDem, RunLoopFindsTheKnownSetCachesEveryRunAndContinuesAfterAnInterruption) {
  const dem::Scenario base = dem::Scenario::preset("circular", "quartz-sand-3");
  CalibrationOptions o;  // Table 2 targets, box static 0.1-1.2, rolling 0-0.3, 2 replicates, 3 confirmations
  const fs::path dir = fresh("known");
  KnownSand sand;
  const CalibrationResult r = run_calibration(base, o, dir.string(), {}, std::ref(sand));
  EXPECT_EQ(sand.calls, 9 * 2 + 3);
  EXPECT_EQ(r.runs_made, 21);
  EXPECT_EQ(r.angle.n, 17);  // the corner run without a heap is reported, not fitted
  EXPECT_EQ(r.design.front().outcome.problem, "no heap");
  EXPECT_EQ(r.density.n, 18);
  EXPECT_NEAR(r.static_friction, 0.6, 0.01);
  EXPECT_NEAR(r.rolling_friction, 0.1, 0.004);
  EXPECT_LE(r.static_lo95, 0.6);
  EXPECT_GE(r.static_hi95, 0.6);
  EXPECT_LE(r.rolling_lo95, 0.1);
  EXPECT_GE(r.rolling_hi95, 0.1);
  EXPECT_NEAR(r.predicted_angle_deg, 33.27, 0.1);
  EXPECT_NEAR(r.table3_static, 1.16, 1e-12);
  // Confirmation seeds 1001..1003: noise +0.3, -0.3, +0.3 about the set's angle.
  EXPECT_NEAR(r.verify_angle_mean, 20.0 + 15.0 * r.static_friction + 42.7 * r.rolling_friction + 0.1, 1e-9);
  ASSERT_FALSE(r.contour.empty());
  for (const auto& p : r.contour) EXPECT_NEAR(20.0 + 15.0 * p[0] + 42.7 * p[1], 33.27, 0.3);  // the fitted contour

  KnownSand again;
  const CalibrationResult r2 = run_calibration(base, o, dir.string(), {}, std::ref(again));
  EXPECT_EQ(again.calls, 0);
  EXPECT_EQ(r2.runs_cached, 21);
  EXPECT_DOUBLE_EQ(r2.static_friction, r.static_friction);

  const fs::path cut = fresh("interrupted");
  KnownSand first;
  first.fail_at = 5;
  EXPECT_THROW(run_calibration(base, o, cut.string(), {}, std::ref(first)), std::runtime_error);
  KnownSand rest;
  const CalibrationResult r3 = run_calibration(base, o, cut.string(), {}, std::ref(rest));
  EXPECT_EQ(rest.calls, 21 - 4);
  EXPECT_DOUBLE_EQ(r3.static_friction, r.static_friction);

  CalibrationOptions other = o;  // another box: only the three points at static 0.1 keep their inputs
  other.static_hi = 1.0;
  KnownSand fresh_runs;
  run_calibration(base, other, dir.string(), {}, std::ref(fresh_runs));
  EXPECT_EQ(fresh_runs.calls, 21 - 3 * 2);
}

TEST(CalibrateDem, InvalidOptionsAreRefusedBeforeAnyRun) {
  const dem::Scenario base = dem::Scenario::preset("circular", "quartz-sand-3");
  KnownSand sand;
  CalibrationOptions o;
  o.replicates = 1;
  EXPECT_THROW(run_calibration(base, o, fresh("bad1").string(), {}, std::ref(sand)), InputError);
  o = {};
  o.method = dem::BulkMethod::kDensity;
  EXPECT_THROW(run_calibration(base, o, fresh("bad2").string(), {}, std::ref(sand)), InputError);
  o = {};
  o.rolling_lo = 0.3;
  o.rolling_hi = 0.1;
  EXPECT_THROW(run_calibration(base, o, fresh("bad3").string(), {}, std::ref(sand)), InputError);
  EXPECT_EQ(sand.calls, 0);
  EXPECT_FALSE(fs::exists(fresh("bad1")));
}

TEST(CalibrateDem, AngleIsResolvedOnlyWhenTheConfirmationIntervalHoldsTheTargetWithinTwoDegrees) {
  CalibrationResult r;
  r.target_angle_deg = 33.27;
  r.verify_angle_mean = 33.0, r.verify_angle_lo = 31.5, r.verify_angle_hi = 34.5;
  EXPECT_TRUE(r.angle_resolved());
  r.verify_angle_lo = 30.9;  // 2.1 deg below the mean: too wide
  EXPECT_FALSE(r.angle_resolved());
  r.verify_angle_mean = 35.0, r.verify_angle_lo = 34.0, r.verify_angle_hi = 36.0;  // narrow, misses the target
  EXPECT_FALSE(r.angle_resolved());
  // Sand 3, run 3: two angles, interval [-39.0, 99.8] deg.
  r.verify_angle_mean = 30.40, r.verify_angle_lo = -38.98, r.verify_angle_hi = 99.78;
  EXPECT_FALSE(r.angle_resolved());
  r.verify_angle_mean = 33.0, r.verify_angle_lo = r.verify_angle_hi = std::nan("");  // one angle: no interval
  EXPECT_FALSE(r.angle_resolved());
}
