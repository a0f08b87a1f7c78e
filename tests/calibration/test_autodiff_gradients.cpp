// The fast path's hand-written gradients (src/calibration/paper_models.cpp, calibration::detail::
// hand_gradient) against Ceres automatic differentiation (ceres::Jet) of each model's one equation in the
// registry (include/terrafit/models/<model>.h; ModelDefinition::gradient), at several parameter points and
// depths: for the revised model on both branches, at the transition Z = Z_t itself and just either side of it.
// The autodiff gradient is in turn checked against central differences of ModelDefinition::value, so the
// chain hand gradient = autodiff = derivative of the equation holds.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "calibration/internal.h"
#include "terrafit/models/models.h"

namespace mdl = terrafit::models;
namespace td = terrafit::calibration::detail;

namespace {

// One evaluation point of a model: depth, parameters, point inputs.
struct Point {
  double z;
  std::vector<double> p;
  mdl::PointInputs in;
};

std::string describe(const mdl::ModelDefinition& def, const Point& q) {
  std::string s = std::string(def.name) + (def.variant.empty() ? "" : " (" + std::string(def.variant) + ")") +
                  " at Z = " + std::to_string(q.z) + ", p = {";
  for (double v : q.p) s += std::to_string(v) + " ";
  return s + "}";
}

// Entry by entry, relative agreement of two gradients (an entry that is exactly zero in one must be exactly
// zero in the other) and the same sign.
void expect_same_gradient(const std::vector<double>& hand, const std::vector<double>& autodiff, double tol,
                          const std::string& where) {
  ASSERT_EQ(hand.size(), autodiff.size());
  for (std::size_t k = 0; k < hand.size(); ++k) {
    ASSERT_TRUE(std::isfinite(hand[k]) && std::isfinite(autodiff[k])) << where << ", parameter " << k;
    EXPECT_LE(std::fabs(hand[k] - autodiff[k]), tol * std::fabs(autodiff[k]))
        << where << ", parameter " << k << ": hand " << hand[k] << ", autodiff " << autodiff[k];
    EXPECT_EQ(hand[k] > 0, autodiff[k] > 0) << where << ", parameter " << k;
    EXPECT_EQ(hand[k] < 0, autodiff[k] < 0) << where << ", parameter " << k;
  }
}

std::vector<double> hand_gradient(const mdl::ModelDefinition& def, const Point& q) {
  std::vector<double> g(def.n_parameters(), std::nan(""));
  const td::HandGradient hand = td::hand_gradient(def);
  hand(q.z, q.p.data(), q.in, g.data());
  return g;
}

std::vector<double> autodiff_gradient(const mdl::ModelDefinition& def, const Point& q) {
  std::vector<double> g(def.n_parameters(), std::nan(""));
  def.gradient(q.z, q.p.data(), q.in, g.data());
  return g;
}

// Central difference with one Richardson step of the registry's value, in parameter k.
double numeric_derivative(const mdl::ModelDefinition& def, const Point& q, std::size_t k) {
  auto central = [&](double h) {
    std::vector<double> p = q.p;
    p[k] = q.p[k] + h;
    const double up = def.value(q.z, p.data(), q.in);
    p[k] = q.p[k] - h;
    const double down = def.value(q.z, p.data(), q.in);
    return (up - down) / (2 * h);
  };
  const double h = 1e-4 * std::max(std::fabs(q.p[k]), 1e-6);
  return (4 * central(0.5 * h) - central(h)) / 3;
}

// Parameter points of each model (SI), chosen around the paper's values and away from them: exponents below
// and above 1, and for the revised model a negative b.
std::vector<Point> points_of(const mdl::ModelDefinition& def) {
  const std::vector<double> depths = {1e-4, 2.5e-3, 0.012, 0.035, 0.06, 0.2};
  std::vector<std::vector<double>> ps;
  mdl::PointInputs in;
  if (def.kind == mdl::ModelKind::kPressureSinkage || def.name == "feet-joint" ||
      def.variant == "constant cross-section") {
    ps = {{2.5e5, 1.0}, {1.05e5, 0.919}, {3.6e5, 0.673}, {6.3e4, 1.6}};
    in.area_m2 = 0.009815;
  } else if (def.kind == mdl::ModelKind::kArea) {
    ps = {{0.1125, 0.8409}, {0.033, 0.4576}, {0.0737, 0.733}};
  } else if (def.kind == mdl::ModelKind::kBekker) {
    ps = {{-2.7e5, 1.4e7, 1.41}, {5e4, 2e6, 0.8}, {1e3, 1e5, 1.0}};
    in.width_m = 0.04;
  }
  std::vector<Point> out;
  for (const auto& p : ps)
    for (double z : depths) out.push_back({z, p, in});
  return out;
}

// The revised model's points: both branches, the transition itself and either side of it.
std::vector<Point> revised_points() {
  const std::vector<std::vector<double>> ps = {
      {1.05e5, 0.919, 0.0737, 0.733, 0.035},   // hemispherical foot, Table 4 sand 1, our area law
      {3.6e5, 0.673, 0.1125, 0.8409, 0.032},   // the paper's a, b; a fitted Z_t
      {6.3e4, 1.2, 0.0222, 0.358, 0.035},      // semicylindrical
      {2e5, 1.5, 0.05, -0.2, 0.02},            // b < 0 (load still rising: n + b > 0)
  };
  std::vector<Point> out;
  for (const auto& p : ps) {
    const double zt = p[4];
    for (double z : {1e-4, 0.3 * zt, 0.9 * zt, zt * (1 - 1e-9), zt, zt * (1 + 1e-9), 1.1 * zt, 3.0 * zt})
      out.push_back({z, p, {}});
  }
  return out;
}

}  // namespace

TEST(AutodiffGradients, EveryHandGradientHasCheckPoints) {
  // A model with a hand gradient (the fast path) must have points here, or its gradient would go unchecked; a
  // model without one is fitted with its autodiff gradient (paper_models.cpp, functions()).
  int with_hand = 0;
  for (const mdl::ModelDefinition& def : mdl::all_models()) {
    if (!td::hand_gradient(def)) continue;
    ++with_hand;
    const bool curved_revised = def.kind == mdl::ModelKind::kRevised && def.variant != "constant cross-section";
    EXPECT_FALSE((curved_revised ? revised_points() : points_of(def)).empty()) << def.name << " " << def.variant;
  }
  EXPECT_EQ(with_hand, static_cast<int>(mdl::all_models().size()));  // today every model has one
}

TEST(AutodiffGradients, HandGradientsOfThePowerLawsMatchAutodiffOfTheRegistryEquation) {
  int checked = 0;
  for (const mdl::ModelDefinition& def : mdl::all_models()) {
    if (def.kind == mdl::ModelKind::kRevised && def.variant != "constant cross-section") continue;
    if (!td::hand_gradient(def)) continue;
    for (const Point& q : points_of(def)) {
      expect_same_gradient(hand_gradient(def, q), autodiff_gradient(def, q), 1e-13, describe(def, q));
      ++checked;
    }
  }
  EXPECT_EQ(checked, 6 * (4 + 3 + 4 + 3 + 4));  // pressure-sinkage, area, flat revised, bekker, feet-joint
}

TEST(AutodiffGradients, RevisedHandGradientMatchesAutodiffOnBothBranchesAndAtTheTransition) {
  const mdl::ModelDefinition& def = mdl::definition(mdl::ModelKind::kRevised);
  ASSERT_EQ(def.n_parameters(), 5u);
  for (const Point& q : revised_points()) {
    const auto hand = hand_gradient(def, q), ad = autodiff_gradient(def, q);
    expect_same_gradient(hand, ad, 1e-13, describe(def, q));
    // Z_t moves the load only beyond it (the first branch does not involve Z_t; at Z = Z_t the first
    // branch holds, Z <= Z_t).
    if (q.z <= q.p[4]) EXPECT_EQ(ad[4], 0.0) << describe(def, q);
    else EXPECT_GT(std::fabs(ad[4]), 0.0) << describe(def, q);
  }
}

TEST(AutodiffGradients, RevisedModelIsContinuousAtTheTransitionInValueAndInTheSharedParameters) {
  // Either side of Z_t (1e-9 relative) the two branches agree in F and in dF/dK, dF/dn, dF/da (the branches
  // meet: a Z_t^(n+b) K = a Z_t^b K Z_t^n); dF/db and dF/dZ_t jump, which is the model, not an error.
  const mdl::ModelDefinition& def = mdl::definition(mdl::ModelKind::kRevised);
  for (const Point& q : revised_points()) {
    const double zt = q.p[4];
    if (q.z != zt) continue;
    const Point lo{zt * (1 - 1e-9), q.p, {}}, hi{zt * (1 + 1e-9), q.p, {}};
    const double flo = def.value(lo.z, lo.p.data(), lo.in), fhi = def.value(hi.z, hi.p.data(), hi.in);
    EXPECT_NEAR(flo, fhi, 1e-7 * fhi);
    const auto glo = autodiff_gradient(def, lo), ghi = autodiff_gradient(def, hi);
    for (int k : {0, 1, 2}) EXPECT_NEAR(glo[k], ghi[k], 1e-7 * std::fabs(ghi[k])) << "parameter " << k;
  }
}

TEST(AutodiffGradients, AutodiffGradientIsTheDerivativeOfTheRegistryValue) {
  // The registry's Jet plumbing against central differences of its double value (Richardson, 1e-7 relative).
  for (const mdl::ModelDefinition& def : mdl::all_models()) {
    // The piecewise revised model (Z_t is its parameter 4); the constant cross-section variant has no kink.
    const bool piecewise = def.kind == mdl::ModelKind::kRevised && def.variant != "constant cross-section";
    const auto pts = piecewise ? revised_points() : points_of(def);
    for (const Point& q : pts) {
      if (piecewise && std::fabs(q.z - q.p[4]) < 1e-6 * q.p[4]) continue;  // kink
      const auto ad = autodiff_gradient(def, q);
      double scale = 0.0;
      for (double v : ad) scale = std::max(scale, std::fabs(v));
      for (std::size_t k = 0; k < ad.size(); ++k)
        EXPECT_NEAR(ad[k], numeric_derivative(def, q, k), 1e-7 * scale) << describe(def, q) << ", parameter " << k;
    }
  }
}

TEST(AutodiffGradients, GradientsVanishAtAndAboveTheSurface) {
  // Z <= 0: every equation is 0, and so is its gradient (the fits skip such points; the band reads them).
  for (const mdl::ModelDefinition& def : mdl::all_models()) {
    Point q = def.kind == mdl::ModelKind::kRevised && def.variant != "constant cross-section" ? revised_points()[0]
                                                                                              : points_of(def)[0];
    for (double z : {0.0, -0.01}) {
      q.z = z;
      EXPECT_EQ(def.value(z, q.p.data(), q.in), 0.0) << describe(def, q);
      for (double g : hand_gradient(def, q)) EXPECT_EQ(g, 0.0) << describe(def, q);
      for (double g : autodiff_gradient(def, q)) EXPECT_EQ(g, 0.0) << describe(def, q);
    }
  }
}
