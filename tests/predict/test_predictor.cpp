// Predictor: exact inversion, stiffness, intervals against an independent Monte-Carlo, flags, stance helper.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Dense>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "terrafit/calibration/fit.h"
#include "terrafit/error.h"
#include "terrafit/models/models.h"
#include "terrafit/predict.h"

namespace {

using terrafit::geometry::Foot;
using terrafit::geometry::FootShape;
using terrafit::models::ModelKind;
using terrafit::predict::ModelParameters;
using terrafit::predict::Prediction;
using terrafit::predict::Predictor;
using terrafit::predict::Status;

// Han et al. 2020: Table 4 (sand 2, hemispherical foot, K in Pa) and Table 5 (area law).
constexpr double kK = 0.13966e6, kN = 0.90701, kA = 0.1125, kB = 0.8409, kZt = 0.035;

ModelParameters revised_hemi() {
  ModelParameters p;
  p.model = ModelKind::kRevised;
  p.foot = Foot::paper(FootShape::kHemispherical);
  p.K = kK;
  p.n = kN;
  p.a = kA;
  p.b = kB;
  p.zt_m = kZt;
  p.depth_min_m = 0.002;
  p.depth_max_m = 0.06;
  return p;
}

ModelParameters pressure_sinkage(FootShape shape) {
  ModelParameters p;
  p.model = ModelKind::kPressureSinkage;
  p.foot = Foot::paper(shape);
  p.K = kK;
  p.n = kN;
  return p;
}

double rel(double a, double b) { return std::abs(a - b) / std::abs(b); }

TEST(Predictor, RevisedLoadMatchesTable6Equation) {
  const Predictor p(revised_hemi());
  for (double z : {0.001, 0.01, 0.035, 0.05, 0.09}) {
    const double expected = z <= kZt ? kA * kK * std::pow(z, kN + kB) : kA * std::pow(kZt, kB) * kK * std::pow(z, kN);
    EXPECT_LT(rel(p.load_at_depth(z).value, expected), 1e-13) << z;
    EXPECT_LT(rel(p.load_N(z), terrafit::models::revised_force(z, kK, kN, kA, kB, kZt)), 1e-13) << z;
  }
  EXPECT_LT(rel(p.breakpoint_load_N(), kA * kK * std::pow(kZt, kN + kB)), 1e-13);
}

TEST(Predictor, RevisedInversionRoundTripsOnEachPieceAndAcrossBreakpoint) {
  const Predictor p(revised_hemi());
  const double ft = p.breakpoint_load_N();
  std::vector<double> loads = {1e-6, 0.01, 1.0, 10.0, 0.5 * ft, ft, std::nextafter(ft, 0.0), std::nextafter(ft, 1e9),
                               1.0001 * ft, 2.0 * ft, 500.0, 1e4};
  for (double f : loads) {
    const Prediction z = p.depth_for_load(f);
    ASSERT_TRUE(z.ok()) << f;
    EXPECT_LT(rel(p.load_N(z.value), f), 1e-12) << f;
    // The piece is the right one: closed form of that piece.
    const double zc = f <= ft ? std::pow(f / (kA * kK), 1.0 / (kN + kB))
                              : std::pow(f / (kA * std::pow(kZt, kB) * kK), 1.0 / kN);
    EXPECT_LT(rel(z.value, zc), 1e-12) << f;
  }
  // Forward then back, across the breakpoint depth.
  for (double z : {0.0005, 0.02, 0.0349999, kZt, 0.0350001, 0.08}) EXPECT_LT(rel(p.depth_m(p.load_N(z)), z), 1e-12);
}

TEST(Predictor, CurvedFootExactAreaInversionRoundTrips) {
  for (FootShape shape : {FootShape::kHemispherical, FootShape::kSemicylindrical}) {
    const Predictor p(pressure_sinkage(shape));
    const Foot foot = Foot::paper(shape);
    EXPECT_DOUBLE_EQ(p.breakpoint_depth_m(), foot.thickness_m);
    for (double z : {1e-5, 0.001, 0.01, 0.02, 0.0349, 0.035, 0.05}) {
      // Independent forward value: P = K Z^n times the foot's exact cross-section.
      const double r = foot.radius_m;
      const double zc = std::min(z, foot.thickness_m);
      const double area = shape == FootShape::kHemispherical
                              ? std::numbers::pi * zc * (2 * r - zc)
                              : 2.0 * std::sqrt(zc * (2 * r - zc)) * foot.length_m;
      const double f = kK * std::pow(z, kN) * area;
      EXPECT_LT(rel(p.load_N(z), f), 1e-12) << foot.name() << " " << z;
      const Prediction back = p.depth_for_load(f);
      ASSERT_TRUE(back.ok()) << foot.name() << " " << z;
      EXPECT_LT(rel(back.value, z), 1e-11) << foot.name() << " " << z;
      EXPECT_LT(rel(p.load_N(back.value), f), 1e-12) << foot.name() << " " << z;
    }
  }
}

TEST(Predictor, FlatFootLawsAreSinglePowerLaws) {
  const Foot plate = Foot::paper(FootShape::kCircular);
  const double area = plate.full_area_m2();
  ModelParameters ps = pressure_sinkage(FootShape::kCircular);
  ModelParameters rv = ps;
  rv.model = ModelKind::kRevised;  // a, b, Zt NaN: F = K A Z^n
  ModelParameters bk;
  bk.model = ModelKind::kBekker;
  bk.foot = plate;
  bk.k_c = 2000.0;
  bk.k_phi = 1.5e5;
  bk.n = 1.1;
  const double w = terrafit::predict::bekker_width_m(plate);
  EXPECT_DOUBLE_EQ(w, plate.radius_m);
  for (double z : {0.004, 0.03}) {
    EXPECT_LT(rel(Predictor(ps).load_N(z), kK * area * std::pow(z, kN)), 1e-13);
    EXPECT_LT(rel(Predictor(rv).load_N(z), kK * area * std::pow(z, kN)), 1e-13);
    const double fb = (bk.k_c / w + bk.k_phi) * std::pow(z, bk.n) * area;
    EXPECT_LT(rel(Predictor(bk).load_N(z), fb), 1e-13);
    EXPECT_LT(rel(Predictor(bk).depth_m(fb), z), 1e-12);
  }
  rv.area_m2 = 0.5 * area;
  EXPECT_LT(rel(Predictor(rv).load_N(0.02), 0.5 * kK * area * std::pow(0.02, kN)), 1e-13);
}

// Central differences with a step small against the distance to the breakpoint.
double fd(const Predictor& p, double z) {
  const double h = 1e-6 * z;
  return (p.load_N(z + h) - p.load_N(z - h)) / (2 * h);
}

TEST(Predictor, StiffnessMatchesFiniteDifferences) {
  std::vector<Predictor> preds = {Predictor(revised_hemi()), Predictor(pressure_sinkage(FootShape::kHemispherical)),
                                  Predictor(pressure_sinkage(FootShape::kSemicylindrical)),
                                  Predictor(pressure_sinkage(FootShape::kRectangular))};
  for (const Predictor& p : preds)
    for (double z : {0.0007, 0.012, 0.03, 0.0345, 0.036, 0.07}) {
      const Prediction s = p.stiffness(z);
      ASSERT_TRUE(s.ok());
      EXPECT_LT(rel(s.value, fd(p, z)), 1e-7) << p.describe() << " z=" << z;
    }
  // At the breakpoint the Z <= Zt side is reported: left difference.
  const Predictor p(revised_hemi());
  const double h = 1e-7;
  const double left = (p.load_N(kZt) - p.load_N(kZt - h)) / h;
  EXPECT_LT(rel(p.stiffness(kZt).value, left), 1e-5);
  EXPECT_GT(p.stiffness(kZt).value, p.stiffness(std::nextafter(kZt, 1.0)).value);  // kink: n+b > n
}

// ---- Intervals: delta method against a Monte-Carlo over the covariance ------------------------------------

struct McCase {
  ModelParameters params;
  Eigen::MatrixXd cov;  // over parameter_names order
};

McCase revised_with_covariance() {
  McCase c;
  c.params = revised_hemi();
  // K 2 %, n 0.01, Z_t 0.5 mm, corr(K, n) = -0.9, corr(n, Z_t) = 0.3; a, b fixed (zero rows).
  const double sK = 0.02 * kK, sn = 0.01, sz = 5e-4;
  c.cov = Eigen::MatrixXd::Zero(5, 5);
  c.cov(0, 0) = sK * sK;
  c.cov(1, 1) = sn * sn;
  c.cov(4, 4) = sz * sz;
  c.cov(0, 1) = c.cov(1, 0) = -0.9 * sK * sn;
  c.cov(1, 4) = c.cov(4, 1) = 0.3 * sn * sz;
  c.params.covariance.assign(c.cov.data(), c.cov.data() + 25);
  c.params.dof = 1000000;  // t -> normal quantile
  return c;
}

// Inverse of the revised law by bisection on models::revised_force (independent of the Predictor).
double bisect_depth(double f, const double* q) {
  double lo = 0.0, hi = 1.0;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (terrafit::models::revised_force(mid, q[0], q[1], q[2], q[3], q[4]) < f ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

TEST(Predictor, IntervalAgreesWithMonteCarloOfTheCovariance) {
  const McCase c = revised_with_covariance();
  const Predictor p(c.params);
  ASSERT_TRUE(p.has_interval());
  const double z95 = 1.959963984540054;
  std::mt19937_64 rng(12345);
  std::normal_distribution<double> normal;
  // Sample the 3 varying parameters through the Cholesky factor of their block.
  const std::vector<int> vary = {0, 1, 4};
  Eigen::Matrix3d cv;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) cv(i, j) = c.cov(vary[i], vary[j]);
  const Eigen::Matrix3d L = cv.llt().matrixL();
  const double mean[5] = {kK, kN, kA, kB, kZt};
  const std::vector<double> depths = {0.01, 0.025, 0.06};
  const std::vector<double> loads = {10.0, 150.0};
  std::vector<double> sf(depths.size()), sf2(depths.size()), sz(loads.size()), sz2(loads.size());
  const int samples = 20000;
  for (int s = 0; s < samples; ++s) {
    const Eigen::Vector3d e(normal(rng), normal(rng), normal(rng));
    const Eigen::Vector3d d = L * e;
    double q[5];
    std::copy(mean, mean + 5, q);
    for (int i = 0; i < 3; ++i) q[vary[i]] += d[i];
    for (std::size_t i = 0; i < depths.size(); ++i) {
      const double f = terrafit::models::revised_force(depths[i], q[0], q[1], q[2], q[3], q[4]);
      sf[i] += f;
      sf2[i] += f * f;
    }
    for (std::size_t i = 0; i < loads.size(); ++i) {
      const double z = bisect_depth(loads[i], q);
      sz[i] += z;
      sz2[i] += z * z;
    }
  }
  auto sd = [&](double s1, double s2) { return std::sqrt((s2 - s1 * s1 / samples) / (samples - 1)); };
  for (std::size_t i = 0; i < depths.size(); ++i) {
    const Prediction f = p.load_at_depth(depths[i]);
    const double delta_sd = (f.high - f.value) / z95;
    EXPECT_NEAR(delta_sd / sd(sf[i], sf2[i]), 1.0, 0.03) << "load at " << depths[i];
    EXPECT_NEAR(f.value - f.low, f.high - f.value, 1e-9 * f.value);
  }
  for (std::size_t i = 0; i < loads.size(); ++i) {
    const Prediction z = p.depth_for_load(loads[i]);
    const double delta_sd = (z.high - z.value) / z95;
    EXPECT_NEAR(delta_sd / sd(sz[i], sz2[i]), 1.0, 0.03) << "depth for " << loads[i];
  }
}

TEST(Predictor, StiffnessIntervalMatchesFiniteDifferenceDeltaMethod) {
  const McCase c = revised_with_covariance();
  const Predictor p(c.params);
  const double z95 = 1.959963984540054;
  for (double z : {0.01, 0.06}) {
    // g_k = d stiffness / d theta_k by central differences of the closed-form stiffness.
    Eigen::VectorXd g(5);
    const double base[5] = {kK, kN, kA, kB, kZt};
    for (int k = 0; k < 5; ++k) {
      double up[5], dn[5];
      std::copy(base, base + 5, up);
      std::copy(base, base + 5, dn);
      const double h = 1e-6 * base[k];
      up[k] += h;
      dn[k] -= h;
      auto s = [&](const double* q) {
        ModelParameters m = revised_hemi();
        m.K = q[0]; m.n = q[1]; m.a = q[2]; m.b = q[3]; m.zt_m = q[4];
        return Predictor(m).stiffness(z).value;
      };
      g[k] = (s(up) - s(dn)) / (2 * h);
    }
    const double sd = std::sqrt(g.dot(c.cov * g));
    const Prediction s = p.stiffness(z);
    EXPECT_NEAR((s.high - s.value) / z95 / sd, 1.0, 1e-5) << z;
  }
}

TEST(Predictor, IntervalUsesStudentTWithTheFitsDegreesOfFreedom) {
  McCase c = revised_with_covariance();
  const Prediction wide = [&] {
    c.params.dof = 5;
    return Predictor(c.params).load_at_depth(0.02);
  }();
  c.params.dof = 1000000;
  const Prediction narrow = Predictor(c.params).load_at_depth(0.02);
  // t(0.975, 5) = 2.570582 (tables), t(0.975, inf) = 1.959964.
  EXPECT_NEAR((wide.high - wide.value) / (narrow.high - narrow.value), 2.5705818 / 1.9599640, 1e-5);
  terrafit::predict::PredictorOptions o;
  o.confidence = 0.68;
  const Prediction p68 = Predictor(c.params, o).load_at_depth(0.02);
  EXPECT_NEAR((p68.high - p68.value) / (narrow.high - narrow.value), 0.9944579 / 1.9599640, 1e-5);
}

TEST(Predictor, PredictionIntervalAddsResidualScatterInQuadrature) {
  McCase c = revised_with_covariance();
  c.params.residual_sd = 0.8;  // [N]
  terrafit::predict::PredictorOptions po;
  po.interval = terrafit::predict::IntervalKind::kPrediction;
  const Predictor conf(c.params), pred(c.params, po);
  const double t = 1.959963984540054;  // t(0.975, 10^6) agrees to 2e-6
  for (double z : {0.01, 0.05}) {
    const double hc = conf.load_at_depth(z).high - conf.load_at_depth(z).value;
    const double hp = pred.load_at_depth(z).high - pred.load_at_depth(z).value;
    EXPECT_NEAR(hp * hp, hc * hc + t * t * 0.8 * 0.8, 1e-5 * hp * hp) << z;
    // Depth: the same variance through 1 / F'(Z).
    const double f = conf.load_N(z);
    const double hz = pred.depth_for_load(f).high - pred.depth_for_load(f).value;
    EXPECT_NEAR(hz, hp / conf.stiffness(z).value, 1e-9 * hz) << z;
  }
  // Pressure fits: the scatter is in Pa and scales with the exact cross-section A(Z).
  ModelParameters ps = pressure_sinkage(FootShape::kHemispherical);
  ps.covariance = {0.0, 0.0, 0.0, 0.0};
  ps.dof = 1000000;
  ps.residual_sd = 50.0;  // [Pa]
  ps.residual_in_pressure = true;
  const Predictor pp(ps, po);
  const Foot hemi = Foot::paper(FootShape::kHemispherical);
  const double hw = t * 50.0 * hemi.cross_section_m2(0.02);
  EXPECT_NEAR(pp.load_at_depth(0.02).high - pp.load_at_depth(0.02).value, hw, 1e-5 * hw);
  // Unknown scatter: no prediction interval rather than a confidence interval under the wrong name.
  ModelParameters unknown = revised_with_covariance().params;
  EXPECT_FALSE(Predictor(unknown, po).has_interval());
  EXPECT_EQ(terrafit::predict::interval_kind_from_string("prediction"), terrafit::predict::IntervalKind::kPrediction);
  EXPECT_THROW(terrafit::predict::interval_kind_from_string("credible"), terrafit::InputError);
}

TEST(Predictor, NoCovarianceMeansNoInterval) {
  const Predictor p(revised_hemi());
  EXPECT_FALSE(p.has_interval());
  const Prediction z = p.depth_for_load(50.0);
  EXPECT_TRUE(z.ok());
  EXPECT_FALSE(z.has_interval());
}

TEST(Predictor, ExtrapolationBeyondFittedDepthRangeIsFlagged) {
  const Predictor p(revised_hemi());  // fitted on [2, 60] mm
  EXPECT_FALSE(p.load_at_depth(0.002).extrapolated);
  EXPECT_FALSE(p.load_at_depth(0.03).extrapolated);
  EXPECT_FALSE(p.load_at_depth(0.06).extrapolated);
  EXPECT_TRUE(p.load_at_depth(0.001).extrapolated);
  EXPECT_TRUE(p.load_at_depth(0.0601).extrapolated);
  EXPECT_TRUE(p.stiffness(0.2).extrapolated);
  EXPECT_FALSE(p.depth_for_load(p.load_N(0.05)).extrapolated);
  EXPECT_TRUE(p.depth_for_load(p.load_N(0.07)).extrapolated);
  EXPECT_TRUE(p.depth_for_load(p.load_N(0.0015)).extrapolated);
  // Extrapolated answers are still answers.
  EXPECT_TRUE(p.depth_for_load(p.load_N(0.07)).ok());
}

TEST(Predictor, BadQueriesReturnInvalidInputWithoutThrowing) {
  const Predictor p(revised_hemi());
  for (double v : {-1.0, std::nan(""), terrafit::predict::kInf, -terrafit::predict::kInf}) {
    EXPECT_EQ(p.load_at_depth(v).status, Status::kInvalidInput);
    EXPECT_EQ(p.depth_for_load(v).status, Status::kInvalidInput);
    EXPECT_EQ(p.stiffness(v).status, Status::kInvalidInput);
    EXPECT_TRUE(std::isnan(p.depth_m(v)));
    EXPECT_TRUE(std::isnan(p.load_N(v)));
  }
  EXPECT_EQ(p.depth_for_load(0.0).value, 0.0);
  EXPECT_EQ(p.load_at_depth(0.0).value, 0.0);
  EXPECT_EQ(p.stiffness(0.0).value, 0.0);  // n + b > 1: F' -> 0 at the surface
}

TEST(Predictor, BatchMatchesScalarAndRejectsSizeMismatch) {
  const McCase c = revised_with_covariance();
  const Predictor p(c.params);
  const std::vector<double> loads = {1.0, 50.0, 300.0, -2.0};
  std::vector<Prediction> out(loads.size());
  ASSERT_TRUE(p.depth_for_load(loads, out));
  std::vector<double> values(loads.size());
  ASSERT_TRUE(p.depth_m(loads, values));
  for (std::size_t i = 0; i < loads.size(); ++i) {
    const Prediction s = p.depth_for_load(loads[i]);
    EXPECT_EQ(out[i].status, s.status);
    if (s.ok()) {
      EXPECT_EQ(out[i].value, s.value);
      EXPECT_EQ(out[i].low, s.low);
      EXPECT_EQ(values[i], s.value);
    }
  }
  std::vector<Prediction> wrong(2);
  wrong[0].value = 42.0;
  EXPECT_FALSE(p.depth_for_load(loads, wrong));
  EXPECT_EQ(wrong[0].value, 42.0);
  std::vector<double> depths = {0.01, 0.05}, f(2), s(3);
  std::vector<Prediction> fp(2);
  ASSERT_TRUE(p.load_N(depths, f));
  ASSERT_TRUE(p.load_at_depth(depths, fp));
  EXPECT_EQ(f[1], p.load_N(0.05));
  EXPECT_EQ(fp[1].value, f[1]);
  std::vector<Prediction> sp(3);
  EXPECT_FALSE(p.stiffness(depths, sp));
}

TEST(Predictor, InvalidParametersAreInputErrors) {
  ModelParameters p = revised_hemi();
  p.n = -0.2;
  EXPECT_THROW(Predictor{p}, terrafit::InputError);
  p = revised_hemi();
  p.b = std::nan("");
  EXPECT_THROW(Predictor{p}, terrafit::InputError);
  p = revised_hemi();
  p.covariance = {1.0, 2.0, 3.0};
  EXPECT_THROW(Predictor{p}, terrafit::InputError);
  p = revised_hemi();
  p.depth_max_m = 0.001;
  EXPECT_THROW(Predictor{p}, terrafit::InputError);
  p = revised_hemi();
  p.model = ModelKind::kArea;
  std::string why;
  EXPECT_FALSE(p.IsValid(&why));
  EXPECT_NE(why.find("area"), std::string::npos);
  terrafit::predict::PredictorOptions o;
  o.confidence = 1.0;
  EXPECT_THROW(Predictor(revised_hemi(), o), terrafit::InputError);
}

// ---- Stance helper ------------------------------------------------------------------------------------------

TEST(Stance, PerFootLoadAndSinkageMatchClosedForm) {
  const Predictor p(revised_hemi());
  // 16 kg quadruped, 4 feet down: F = m g / 4 per foot.
  const auto r = terrafit::predict::stance_sinkage_for_mass(p, 16.0, 4);
  const double f = 16.0 * 9.80665 / 4.0;
  EXPECT_DOUBLE_EQ(r.load_per_foot_N, f);
  ASSERT_TRUE(r.sinkage.ok());
  const double ft = kA * kK * std::pow(kZt, kN + kB);
  const double z = f <= ft ? std::pow(f / (kA * kK), 1 / (kN + kB)) : std::pow(f / (kA * std::pow(kZt, kB) * kK), 1 / kN);
  EXPECT_LT(rel(r.sinkage.value, z), 1e-12);
  // Trot: 2 feet, load factor 1.5.
  terrafit::predict::StanceOptions o;
  o.load_factor = 1.5;
  const auto trot = terrafit::predict::stance_sinkage(p, 100.0, 2, o);
  EXPECT_DOUBLE_EQ(trot.load_per_foot_N, 75.0);
  EXPECT_LT(rel(trot.sinkage.value, p.depth_m(75.0)), 1e-15);
  EXPECT_EQ(terrafit::predict::stance_sinkage(p, 100.0, 0).sinkage.status, Status::kInvalidInput);
  EXPECT_EQ(terrafit::predict::stance_sinkage(p, -1.0, 4).sinkage.status, Status::kInvalidInput);
}

TEST(Stance, CapacityIsTheLoadAtTheSinkageLimit) {
  const Predictor p(revised_hemi());
  const auto c = terrafit::predict::stance_capacity(p, 0.02, 4);
  const double f = kA * kK * std::pow(0.02, kN + kB);
  EXPECT_LT(rel(c.max_load_per_foot_N, f), 1e-13);
  EXPECT_LT(rel(c.max_robot_weight_N.value, 4 * f), 1e-13);
  EXPECT_LT(rel(c.max_robot_mass_kg, 4 * f / 9.80665), 1e-13);
  // Round trip: that robot sinks exactly to the limit.
  const auto back = terrafit::predict::stance_sinkage(p, c.max_robot_weight_N.value, 4);
  EXPECT_LT(rel(back.sinkage.value, 0.02), 1e-12);
  EXPECT_FALSE(terrafit::predict::stance_capacity(p, -0.01, 4).max_robot_weight_N.ok());
}

}  // namespace
