// The paper models' hand-written gradients (src/calibration/paper_models.cpp) against Richardson-extrapolated
// central differences of the models' values. The gradients are what the fits' Jacobians, the covariances and
// the confidence bands use; they are read here through the public confidence band: with a covariance that is
// one on the diagonal entry k (and zero elsewhere) the band's half-width is t |dF/dp_k|, and with ones in the
// 2x2 block of parameters 0 and k it is t |dF/dp_0 + dF/dp_k|, which checks the sign as well.
#include <gsl/gsl_cdf.h>
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "terrafit/calibration/fit.h"
#include "terrafit/models/han2020.h"

namespace tc = terrafit::calibration;
namespace geo = terrafit::geometry;
using terrafit::Curve;

namespace {

constexpr int kDof = 1000;

// A copy of `fit` whose parameters all vary, with covariance e e^T for the given weights e.
tc::FitResult with_covariance(const tc::FitResult& fit, const std::vector<double>& e) {
  tc::FitResult f = fit;
  const auto k = static_cast<Eigen::Index>(f.parameters.size());
  for (auto& p : f.parameters) p.vary = true;
  Eigen::VectorXd v(k);
  for (Eigen::Index j = 0; j < k; ++j) v[j] = e[static_cast<std::size_t>(j)];
  f.covariance = v * v.transpose();
  f.statistics.covariance_ok = true;
  f.statistics.dof = kDof;
  return f;
}

// |e . dF/dp| at z from the band's half-width.
double projected_gradient(const tc::FitResult& fit, double z, int group, const std::vector<double>& e) {
  const tc::Band b = tc::confidence_band(with_covariance(fit, e), {z}, group);
  return (b.high[0] - b.y[0]) / gsl_cdf_tdist_Pinv(0.975, kDof);
}

// dF/dp_k at z by central differences with one Richardson step (error O(h^4)), h relative to p_k.
double numeric_derivative(const tc::FitResult& fit, double z, int group, std::size_t k) {
  auto central = [&](double h) {
    tc::FitResult f = fit;
    const double v = fit.parameters[k].value;
    f.parameters[k].value = v + h;
    const double up = tc::evaluate(f, z, group);
    f.parameters[k].value = v - h;
    const double down = tc::evaluate(f, z, group);
    return (up - down) / (2 * h);
  };
  const double h = 1e-3 * std::max(std::fabs(fit.parameters[k].value), 1e-6);
  return (4 * central(0.5 * h) - central(h)) / 3;
}

// Every partial derivative of `fit` at each depth and group, and its sign against parameter 0's.
void expect_gradient_matches(const tc::FitResult& fit, const std::vector<double>& depths, int groups) {
  const std::size_t k = fit.parameters.size();
  for (int g = 0; g < groups; ++g)
    for (double z : depths) {
      std::vector<double> fd(k);
      for (std::size_t j = 0; j < k; ++j) fd[j] = numeric_derivative(fit, z, g, j);
      for (std::size_t j = 0; j < k; ++j) {
        std::vector<double> e(k, 0.0);
        e[j] = 1.0;
        const double scale = std::max(std::fabs(fd[j]), 1e-12 * std::fabs(tc::evaluate(fit, z, g)) + 1e-300);
        EXPECT_NEAR(projected_gradient(fit, z, g, e), std::fabs(fd[j]), 1e-6 * scale)
            << fit.model << " d/d" << fit.parameters[j].name << " at z = " << z << ", group " << g;
        if (j == 0) continue;
        e[0] = 1.0;
        const double both = std::fabs(fd[0] + fd[j]);
        EXPECT_NEAR(projected_gradient(fit, z, g, e), both, 1e-6 * std::max(both, std::fabs(fd[0])))
            << fit.model << " sign of d/d" << fit.parameters[j].name << " at z = " << z << ", group " << g;
      }
    }
}

Curve sampled(double zmax, int n, const std::function<double(double)>& f, bool pressure = false) {
  Curve c;
  for (int i = 1; i <= n; ++i) {
    const double z = zmax * i / n;
    c.depth_m.push_back(z);
    (pressure ? c.pressure_Pa : c.force_N).push_back(f(z) * (1.0 + 0.01 * std::sin(7.0 * i)));
  }
  return c;
}

}  // namespace

TEST(CalibrationGradients, RevisedModelGradientMatchesFiniteDifferencesOnBothBranches) {
  const geo::Foot foot = geo::Foot::paper(geo::FootShape::kHemispherical);
  const double K = 1.4e5, n = 0.9, a = 0.0737, b = 0.733, zt = 0.030;
  const Curve c =
      sampled(0.06, 120, [&](double z) { return terrafit::models::revised_force(z, K, n, a, b, zt); });
  tc::ModelOptions o;
  o.zt_mode = tc::ZtMode::kAuto;
  o.area_a = a;
  o.area_b = b;
  const tc::FitResult f = tc::fit_revised(c, foot, o);
  ASSERT_EQ(f.parameters.size(), 5u);
  const double zt_fit = f.value("Z_t");
  // Both branches (below and above the breakpoint), away from it by more than the difference step.
  expect_gradient_matches(f, {0.3 * zt_fit, 0.8 * zt_fit, 1.2 * zt_fit, 1.9 * zt_fit}, 1);
}

TEST(CalibrationGradients, FlatFootAndPowerLawGradientsMatchFiniteDifferences) {
  const geo::Foot flat = geo::Foot::paper(geo::FootShape::kRectangular);
  const Curve c = sampled(0.06, 100, [&](double z) { return 2.3e5 * flat.full_area_m2() * std::pow(z, 1.07); });
  expect_gradient_matches(tc::fit_revised(c, flat), {0.005, 0.02, 0.055}, 1);
  expect_gradient_matches(tc::fit_pressure_sinkage(c, flat), {0.005, 0.02, 0.055}, 1);
  expect_gradient_matches(tc::fit_area_law(geo::Foot::paper(geo::FootShape::kHemispherical)), {0.004, 0.02}, 1);
}

TEST(CalibrationGradients, BekkerGradientMatchesFiniteDifferencesForEveryPlate) {
  const std::vector<double> widths = {0.03, 0.04, 0.05};
  std::vector<Curve> curves;
  for (double w : widths)
    curves.push_back(sampled(0.04, 80, [&](double z) { return (2.0e4 / w + 8.0e5) * std::pow(z, 1.2); }, true));
  const tc::FitResult f = tc::fit_bekker(curves, widths);
  ASSERT_EQ(f.parameters.size(), 3u);
  expect_gradient_matches(f, {0.004, 0.015, 0.038}, 3);
}

TEST(CalibrationGradients, JointFeetGradientMatchesFiniteDifferencesForEveryFoot) {
  const std::vector<geo::Foot> feet = {geo::Foot::paper(geo::FootShape::kHemispherical),
                                       geo::Foot::paper(geo::FootShape::kCircular)};
  std::vector<Curve> curves;
  for (const auto& foot : feet)
    curves.push_back(sampled(0.06, 100, [&](double z) { return 2.5e5 * foot.cross_section_m2(z) * std::pow(z, 1.05); }));
  const tc::FitResult f = tc::fit_feet_joint(curves, feet);
  ASSERT_EQ(f.parameters.size(), 2u);
  expect_gradient_matches(f, {0.004, 0.02, 0.05}, 2);
}
