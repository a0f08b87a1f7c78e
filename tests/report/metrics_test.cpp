// Error metrics and curve comparison against closed forms.
#include "terrafit/report/metrics.h"

#include <gtest/gtest.h>

#include <cmath>

#include "terrafit/error.h"

using terrafit::Curve;
using terrafit::report::compare_curves;
using terrafit::report::CompareOptions;
using terrafit::report::error_metrics;
using terrafit::report::metrics_by_depth_band;

TEST(ErrorMetrics, MatchClosedForms) {
  // e = predicted - observed = [1, 0, -1, 2]
  const std::vector<double> x = {1, 2, 3, 4}, obs = {1, 2, 3, 4}, pred = {2, 2, 2, 6};
  const auto m = error_metrics(x, obs, pred);
  EXPECT_EQ(m.n, 4);
  EXPECT_DOUBLE_EQ(m.rmse, std::sqrt(6.0 / 4.0));
  EXPECT_DOUBLE_EQ(m.mae, 1.0);
  EXPECT_DOUBLE_EQ(m.bias, 0.5);
  EXPECT_DOUBLE_EQ(m.max_abs_error, 2.0);
  EXPECT_DOUBLE_EQ(m.x_at_max_error, 4.0);
  EXPECT_DOUBLE_EQ(m.nrmse, std::sqrt(1.5) / 4.0);
  EXPECT_DOUBLE_EQ(m.r2, 1.0 - 6.0 / 5.0);  // SS_tot of 1..4 about 2.5 is 5
}

TEST(ErrorMetrics, NonFinitePairsAreSkipped) {
  const double nan = std::nan("");
  const auto m = error_metrics({1, 2, 3}, {1, nan, 3}, {2, 2, 4});
  EXPECT_EQ(m.n, 2);
  EXPECT_DOUBLE_EQ(m.bias, 1.0);
  EXPECT_DOUBLE_EQ(m.rmse, 1.0);
}

TEST(ErrorMetrics, MismatchedLengthsThrow) {
  EXPECT_THROW(error_metrics({1, 2}, {1}, {1, 2}), terrafit::InputError);
}

TEST(ErrorMetrics, DepthBandsAreHalfOpenExceptTheLast) {
  const std::vector<double> z = {0.0, 0.005, 0.010, 0.015, 0.020}, obs(5, 0.0), pred = {1, 1, 2, 2, 3};
  const auto b = metrics_by_depth_band(z, obs, pred, {0.0, 0.010, 0.020});
  ASSERT_EQ(b.size(), 2u);
  EXPECT_EQ(b[0].metrics.n, 2);  // 0 and 5 mm; 10 mm goes to the next band
  EXPECT_DOUBLE_EQ(b[0].metrics.bias, 1.0);
  EXPECT_EQ(b[1].metrics.n, 3);  // 10, 15 and the closing 20 mm
  EXPECT_DOUBLE_EQ(b[1].metrics.bias, 7.0 / 3.0);
  EXPECT_THROW(metrics_by_depth_band(z, obs, pred, {0.0, 0.0}), terrafit::InputError);
  const auto open = metrics_by_depth_band(z, obs, pred, {0.012, std::numeric_limits<double>::infinity()});
  EXPECT_EQ(open[0].metrics.n, 2);
}

namespace {
Curve line_curve(double slope, double offset, double z0, double z1, int n) {
  Curve c;
  for (int i = 0; i < n; ++i) {
    const double z = z0 + (z1 - z0) * i / (n - 1);
    c.depth_m.push_back(z);
    c.force_N.push_back(offset + slope * z);
  }
  return c;
}
}  // namespace

TEST(CompareCurves, LinearCurvesGiveExactDifferenceAndRatio) {
  // A = 2000 z on a coarse grid, B = 1000 z on a finer, shorter grid: A interpolates exactly.
  const Curve a = line_curve(2000.0, 0.0, 0.0, 0.06, 13);
  Curve b = line_curve(1000.0, 0.0, 0.001, 0.05, 50);
  b.sd_N.assign(b.size(), 5.0);
  CompareOptions o;
  o.ratio_floor_N = 10.0;
  const auto c = compare_curves(a, b, o);
  EXPECT_DOUBLE_EQ(c.overlap_low_m, 0.001);
  EXPECT_DOUBLE_EQ(c.overlap_high_m, 0.05);
  ASSERT_EQ(c.depth_m.size(), b.size());
  for (std::size_t i = 0; i < c.depth_m.size(); ++i) {
    EXPECT_NEAR(c.difference_N[i], 1000.0 * c.depth_m[i], 1e-9);
    if (b.force_N[i] >= 10.0)
      EXPECT_NEAR(c.ratio[i], 2.0, 1e-12);
    else
      EXPECT_TRUE(std::isnan(c.ratio[i]));
  }
  EXPECT_NEAR(c.median_ratio, 2.0, 1e-12);
  // |A - B| = 1000 z <= 5 N  <=>  z <= 5 mm
  std::size_t inside = 0;
  for (double z : c.depth_m) inside += (1000.0 * z <= 5.0 + 1e-9);
  EXPECT_DOUBLE_EQ(c.within_sd_fraction, static_cast<double>(inside) / static_cast<double>(c.depth_m.size()));
  // bias = mean(1000 z) over B's points in the overlap
  double mean_z = 0;
  for (double z : c.depth_m) mean_z += z;
  mean_z /= static_cast<double>(c.depth_m.size());
  EXPECT_NEAR(c.metrics.bias, 1000.0 * mean_z, 1e-9);
  EXPECT_NEAR(c.metrics.max_abs_error, 50.0, 1e-9);
  EXPECT_DOUBLE_EQ(c.metrics.x_at_max_error, 0.05);
}

TEST(CompareCurves, ConstantOffsetGivesBiasAndRmse) {
  const Curve b = line_curve(1000.0, 0.0, 0.0, 0.05, 21);
  const Curve a = line_curve(1000.0, 3.0, 0.0, 0.05, 21);
  const auto c = compare_curves(a, b);
  EXPECT_NEAR(c.metrics.bias, 3.0, 1e-12);
  EXPECT_NEAR(c.metrics.rmse, 3.0, 1e-12);
  EXPECT_NEAR(c.metrics.mae, 3.0, 1e-12);
  EXPECT_TRUE(std::isnan(c.within_sd_fraction));  // B has no SD
  ASSERT_EQ(c.bands.size(), 4u);                  // default bands 0-10-20-35-inf mm
  EXPECT_EQ(c.bands[0].metrics.n + c.bands[1].metrics.n + c.bands[2].metrics.n + c.bands[3].metrics.n, 21);
}

TEST(CompareCurves, DisjointCurvesThrowInputError) {
  const Curve a = line_curve(1.0, 0.0, 0.0, 0.01, 5);
  const Curve b = line_curve(1.0, 0.0, 0.02, 0.03, 5);
  EXPECT_THROW(compare_curves(a, b), terrafit::InputError);
  Curve no_force;
  no_force.depth_m = {0.0, 0.01};
  EXPECT_THROW(compare_curves(no_force, b), terrafit::InputError);
  CompareOptions bad;
  bad.depth_band_edges_m = {0.02, 0.01};
  std::string why;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_FALSE(why.empty());
}
