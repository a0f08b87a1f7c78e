// The seed paper's models on the engine: Table 4 recovery from the bundled reconstructed curves, Table 5
// beside the exact-geometry area fits, the revised model (continuity, fixed and profiled Z_t, flat feet),
// Bekker across plate widths, joint fits, evaluation and the confidence band.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include "terrafit/calibration/fit.h"
#include "terrafit/error.h"
#include "terrafit/io/csv.h"
#include "terrafit/models/han2020.h"

namespace tc = terrafit::calibration;
namespace geo = terrafit::geometry;
using terrafit::Curve;

namespace {

std::string data_path(geo::FootShape s, int sand) {
  return std::string(TERRAFIT_SOURCE_DIR) + "/test_data/han2020/" + std::string(geo::to_string(s)) +
         "_quartz-sand-" + std::to_string(sand) + ".csv";
}

// Force curve F = f(z) + N(0, (rel f + abs)^2) on z = step .. zmax.
template <typename F>
Curve force_curve(F f, double zmax, int n, double rel, double abs_n, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> nd(0.0, 1.0);
  Curve c;
  for (int i = 1; i <= n; ++i) {
    const double z = zmax * i / n, v = f(z);
    c.depth_m.push_back(z);
    c.force_N.push_back(v + (rel * std::fabs(v) + abs_n) * nd(rng));
  }
  return c;
}

bool covers(const tc::Parameter& p, double truth) { return p.ci95_low <= truth && truth <= p.ci95_high; }

}  // namespace

TEST(CalibrationModels, RecoversTable4KAndNWithinConfidenceIntervals) {
  for (const auto& row : terrafit::models::han2020::kTable4) {
    const auto rec = terrafit::io::read_curve_csv(data_path(row.foot, row.sand));
    const geo::Foot foot = geo::Foot::paper(row.foot);
    const tc::FitResult f = tc::fit_replicates_joint(rec.replicates, foot);
    SCOPED_TRACE(std::string(geo::to_string(row.foot)) + " sand " + std::to_string(row.sand));
    ASSERT_TRUE(f.usable()) << f.full_report();
    EXPECT_TRUE(covers(f.param("K"), row.K_Pa())) << f.full_report();
    EXPECT_TRUE(covers(f.param("n"), row.n)) << f.full_report();
    EXPECT_EQ(f.group_names.size(), rec.replicates.size());
    EXPECT_GT(f.statistics.r2, 0.98);
    // The single-curve fit of the combined mean agrees with the joint fit well within its uncertainty.
    const tc::FitResult c = tc::fit_pressure_sinkage(rec.combined, foot);
    EXPECT_LT(std::fabs(c.value("n") - f.value("n")), 3 * f.param("n").stderr_);
  }
}

TEST(CalibrationModels, AreaLawOfCurvedFeetBesideTable5) {
  for (const auto& row : terrafit::models::han2020::kTable5) {
    const geo::Foot foot = geo::Foot::paper(row.foot);
    const tc::FitResult f = tc::fit_area_law(foot, 200);
    SCOPED_TRACE(foot.name());
    ASSERT_TRUE(f.usable());
    EXPECT_EQ(f.target, "area_m2");
    // Least squares in A on (0, Z_t]: the law is close to the exact cross-section at Z_t ...
    const double zt = foot.transition_depth_m();
    EXPECT_NEAR(tc::evaluate(f, zt) / foot.cross_section_m2(zt), 1.0, 0.08);
    EXPECT_GT(f.statistics.r2, 0.97);
    // ... but its exponent is below Table 5's. A log-linearised fit at 1 mm steps (the paper's likely method,
    // docs/models.md) weights the shallow points, where A ~ Z^1, and moves b up towards the published value.
    std::vector<double> lz, la;
    for (int i = 1; i <= 35; ++i) {
      lz.push_back(std::log(zt * i / 35));
      la.push_back(std::log(foot.cross_section_m2(zt * i / 35)));
    }
    double mx = 0, my = 0, sxx = 0, sxy = 0;
    for (std::size_t i = 0; i < lz.size(); ++i) {
      mx += lz[i] / 35;
      my += la[i] / 35;
    }
    for (std::size_t i = 0; i < lz.size(); ++i) {
      sxx += (lz[i] - mx) * (lz[i] - mx);
      sxy += (lz[i] - mx) * (la[i] - my);
    }
    const double b_loglin = sxy / sxx;
    EXPECT_LT(f.value("b"), row.b);
    EXPECT_GT(b_loglin, f.value("b"));
    if (row.foot == geo::FootShape::kHemispherical) {
      EXPECT_NEAR(b_loglin, row.b, 0.02);
      EXPECT_NEAR(std::exp(my - b_loglin * mx), row.a, 0.01);
    }
  }
}

TEST(CalibrationModels, AreaLawFromGivenAreasRecoversExactPowerLaw) {
  std::vector<double> z, a;
  for (int i = 0; i <= 30; ++i) {
    z.push_back(0.001 * i);
    a.push_back(0.05 * std::pow(0.001 * i, 0.6));
  }
  const auto f = tc::fit_area_law(z, a);
  EXPECT_NEAR(f.value("a"), 0.05, 1e-9);
  EXPECT_NEAR(f.value("b"), 0.6, 1e-9);
  EXPECT_EQ(f.context.at("skipped_points").get<int>(), 1);  // Z = 0
}

TEST(CalibrationModels, RevisedModelIsContinuousAtZt) {
  for (geo::FootShape s : {geo::FootShape::kHemispherical, geo::FootShape::kSemicylindrical}) {
    const geo::Foot foot = geo::Foot::paper(s);
    const auto row = terrafit::models::han2020::table4(s, 2).value();
    const Curve c = force_curve([&](double z) { return row.K_Pa() * foot.cross_section_m2(z) * std::pow(z, row.n); },
                                0.06, 240, 0.02, 0.2, 3);
    const tc::FitResult f = tc::fit_revised(c, foot);
    ASSERT_TRUE(f.usable()) << f.full_report();
    const double zt = f.value("Z_t");
    EXPECT_EQ(zt, foot.thickness_m);
    EXPECT_FALSE(f.param("a").vary);
    const double below = tc::evaluate(f, std::nextafter(zt, 0.0)), above = tc::evaluate(f, std::nextafter(zt, 1.0));
    EXPECT_NEAR(above / below, 1.0, 1e-12);
    // Both branches of Table 6 at Z_t: a K Z_t^(n+b) = (K a Z_t^b) Z_t^n.
    const double K = f.value("K"), n = f.value("n"), a = f.value("a"), b = f.value("b");
    EXPECT_NEAR(a * K * std::pow(zt, n + b), (K * a * std::pow(zt, b)) * std::pow(zt, n), 1e-9 * below);
    EXPECT_NEAR(tc::evaluate(f, zt), a * K * std::pow(zt, n + b), 1e-9 * below);
    // K of the revised fit is Table 4's K up to the area law's misfit.
    EXPECT_NEAR(K / row.K_Pa(), 1.0, 0.25);
  }
}

TEST(CalibrationModels, RevisedAutoZtLocatesTheBreakpoint) {
  const geo::Foot foot = geo::Foot::paper(geo::FootShape::kHemispherical);
  const double K = 1.4e5, n = 0.9, a = 0.0737, b = 0.733, zt_true = 0.030;
  const Curve c = force_curve([&](double z) { return terrafit::models::revised_force(z, K, n, a, b, zt_true); },
                              0.06, 240, 0.01, 0.05, 5);
  tc::ModelOptions o;
  o.zt_mode = tc::ZtMode::kAuto;
  o.area_a = a;
  o.area_b = b;
  const tc::FitResult f = tc::fit_revised(c, foot, o);
  ASSERT_TRUE(f.statistics.converged) << f.full_report();
  EXPECT_TRUE(f.param("Z_t").vary);
  EXPECT_NEAR(f.value("Z_t"), zt_true, 0.001) << f.full_report();
  EXPECT_NEAR(f.value("n"), n, 0.03);
  EXPECT_EQ(f.context.at("zt_mode"), "auto");
  EXPECT_EQ(f.context.at("zt_profile").at("zt_m").size(), 41u);
  // The profile's minimum is next to the refined value.
  EXPECT_NEAR(f.context.at("zt_profile").at("best_zt_m").get<double>(), f.value("Z_t"), 0.002);
}

TEST(CalibrationModels, RevisedFlatFootIsKAZn) {
  const geo::Foot foot = geo::Foot::paper(geo::FootShape::kRectangular);
  const double K = 2.3e5, n = 1.07, A = foot.full_area_m2();
  const Curve c = force_curve([&](double z) { return K * A * std::pow(z, n); }, 0.06, 200, 0.0, 0.0, 1);
  const tc::FitResult f = tc::fit_revised(c, foot);
  EXPECT_EQ(f.parameters.size(), 2u);
  EXPECT_NEAR(f.value("K") / K, 1.0, 1e-9);
  EXPECT_NEAR(f.value("n"), n, 1e-9);
  EXPECT_NEAR(tc::evaluate(f, 0.05), K * A * std::pow(0.05, n), 1e-6);
}

TEST(CalibrationModels, BekkerJointFitRecoversModuliAndReportsNegativeKc) {
  for (double kc_true : {2.0e4, -3.0e3}) {
    const double kphi = 8.0e5, n = 1.2;
    const std::vector<double> widths = {0.03, 0.04, 0.05};
    std::vector<Curve> curves;
    for (std::size_t k = 0; k < widths.size(); ++k) {
      Curve c = force_curve([&](double z) { return (kc_true / widths[k] + kphi) * std::pow(z, n); }, 0.04, 150,
                            0.01, 0.0, static_cast<unsigned>(10 + k));
      c.pressure_Pa = c.force_N;  // the generator's value is a pressure here
      c.force_N.clear();
      curves.push_back(c);
    }
    const tc::FitResult f = tc::fit_bekker(curves, widths);
    ASSERT_TRUE(f.usable()) << f.full_report();
    EXPECT_TRUE(covers(f.param("k_c"), kc_true)) << f.full_report();
    EXPECT_TRUE(covers(f.param("k_phi"), kphi));
    EXPECT_TRUE(covers(f.param("n"), n));
    const bool warned = std::any_of(f.warnings.begin(), f.warnings.end(),
                                    [](const std::string& w) { return w.find("k_c") != std::string::npos; });
    EXPECT_EQ(warned, f.value("k_c") < 0);
    EXPECT_NEAR(tc::evaluate(f, 0.02, 2), (f.value("k_c") / 0.05 + f.value("k_phi")) * std::pow(0.02, f.value("n")),
                1e-9);
  }
  Curve one;
  one.depth_m = {0.01, 0.02, 0.03, 0.04};
  one.pressure_Pa = {1, 2, 3, 4};
  EXPECT_THROW(tc::fit_bekker({one, one}, {0.05, 0.05}), terrafit::InputError);
}

TEST(CalibrationModels, FeetJointSharesSoilParameters) {
  const std::vector<geo::Foot> feet = {geo::Foot::paper(geo::FootShape::kHemispherical),
                                       geo::Foot::paper(geo::FootShape::kCircular)};
  const double K = 2.5e5, n = 1.05;
  std::vector<Curve> curves;
  for (std::size_t k = 0; k < feet.size(); ++k)
    curves.push_back(force_curve([&](double z) { return K * feet[k].cross_section_m2(z) * std::pow(z, n); }, 0.06,
                                 200, 0.02, 0.1, static_cast<unsigned>(20 + k)));
  const tc::FitResult f = tc::fit_feet_joint(curves, feet);
  ASSERT_TRUE(f.usable());
  EXPECT_TRUE(covers(f.param("K"), K)) << f.full_report();
  EXPECT_TRUE(covers(f.param("n"), n));
  EXPECT_EQ(f.model, "feet-joint");
  EXPECT_NEAR(tc::evaluate(f, 0.02, 0), f.value("K") * feet[0].cross_section_m2(0.02) * std::pow(0.02, f.value("n")),
              1e-9);
  EXPECT_THROW(tc::evaluate(f, 0.02, 2), terrafit::InputError);
}

TEST(CalibrationModels, ConfidenceBandOfPressureSinkageContainsFitAndWidensWithDepth) {
  const auto rec = terrafit::io::read_curve_csv(data_path(geo::FootShape::kCircular, 2));
  const tc::FitResult f = tc::fit_pressure_sinkage(rec.combined, geo::Foot::paper(geo::FootShape::kCircular));
  const tc::Band b = tc::confidence_band(f, {0.01, 0.03, 0.06, 0.09});
  for (std::size_t i = 0; i < b.x.size(); ++i) {
    EXPECT_NEAR(b.y[i], tc::evaluate(f, b.x[i]), 1e-9 * b.y[i]);
    EXPECT_LT(b.low[i], b.y[i]);
    EXPECT_GT(b.high[i], b.y[i]);
  }
  EXPECT_GT(b.high[3] - b.low[3], b.high[2] - b.low[2]);  // extrapolation beyond 60 mm is less certain
}

TEST(CalibrationModels, FitModelDispatchesAndBekkerNeedsWidths) {
  const auto rec = terrafit::io::read_curve_csv(data_path(geo::FootShape::kSemicylindrical, 1));
  const geo::Foot foot = geo::Foot::paper(geo::FootShape::kSemicylindrical);
  EXPECT_EQ(tc::fit_model(terrafit::models::ModelKind::kPressureSinkage, rec.combined, foot).target, "pressure_Pa");
  EXPECT_EQ(tc::fit_model(terrafit::models::ModelKind::kRevised, rec.combined, foot).target, "force_N");
  EXPECT_EQ(tc::fit_model(terrafit::models::ModelKind::kArea, rec.combined, foot).target, "area_m2");
  EXPECT_THROW(tc::fit_model(terrafit::models::ModelKind::kBekker, rec.combined, foot), terrafit::InputError);
}

TEST(CalibrationModels, PowerLawGuessIsTheLogLogLine) {
  std::vector<double> z, y;
  for (int i = 0; i <= 20; ++i) {
    z.push_back(0.003 * i);
    y.push_back(3.0e5 * std::pow(0.003 * i, 1.3));
  }
  y.push_back(-1.0);  // non-positive values are ignored
  z.push_back(0.07);
  const auto [c, e] = tc::guess_power_law(z, y);
  EXPECT_NEAR(c / 3.0e5, 1.0, 1e-10);
  EXPECT_NEAR(e, 1.3, 1e-12);
  const auto [c1, e1] = tc::guess_power_law({0.0}, {1.0});
  EXPECT_EQ(c1, 1.0);
  EXPECT_EQ(e1, 1.0);
}

namespace {

void expect_rel(double a, double b, double tol, const std::string& what) {
  if (std::isnan(b)) {
    EXPECT_TRUE(std::isnan(a)) << what;
    return;
  }
  EXPECT_LE(std::fabs(a - b), tol * std::max(std::fabs(a), std::fabs(b)) + 1e-300)
      << what << ": " << a << " vs " << b;
}

}  // namespace

TEST(CalibrationModels, RevisedAutoZtWithClosedFormProfileNodesEqualsTheGeneralEngineTo1e9) {
  // The Z_t profile's nodes solved by revised_profile_node (issue 20 part 3) against every node through the
  // general engine (allow_fast_path = false, the former code): the same profile, the same refined fit.
  struct Case {
    std::string what;
    Curve curve;
    geo::FootShape foot;
  };
  std::vector<Case> cases;
  for (geo::FootShape s : {geo::FootShape::kHemispherical, geo::FootShape::kSemicylindrical})
    for (int sand = 1; sand <= 3; ++sand)
      cases.push_back({std::string(geo::to_string(s)) + " sand " + std::to_string(sand),
                       terrafit::io::read_curve_csv(data_path(s, sand)).combined, s});
  const auto law = [](double z) { return terrafit::models::revised_force(z, 1.4e5, 0.9, 0.0737, 0.733, 0.030); };
  cases.push_back({"synthetic, breakpoint at 30 mm", force_curve(law, 0.06, 240, 0.01, 0.05, 5),
                   geo::FootShape::kHemispherical});
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    const geo::Foot foot = geo::Foot::paper(c.foot);
    tc::ModelOptions o;
    o.zt_mode = tc::ZtMode::kAuto;
    const tc::FitResult fast = tc::fit_revised(c.curve, foot, o);
    o.fit.allow_fast_path = false;
    const tc::FitResult general = tc::fit_revised(c.curve, foot, o);
    ASSERT_EQ(fast.parameters.size(), general.parameters.size());
    for (std::size_t j = 0; j < fast.parameters.size(); ++j) {
      const tc::Parameter& a = fast.parameters[j];
      const tc::Parameter& b = general.parameters[j];
      expect_rel(a.value, b.value, 1e-9, a.name);
      expect_rel(a.stderr_, b.stderr_, 1e-9, a.name + " stderr");
      expect_rel(a.ci95_low, b.ci95_low, 1e-9, a.name + " ci95_low");
      EXPECT_EQ(a.at_bound, b.at_bound) << a.name;
    }
    for (auto [x, y, what] : {std::tuple{fast.statistics.chi2, general.statistics.chi2, "chi2"},
                              std::tuple{fast.statistics.r2, general.statistics.r2, "r2"},
                              std::tuple{fast.statistics.aicc, general.statistics.aicc, "aicc"},
                              std::tuple{fast.statistics.durbin_watson, general.statistics.durbin_watson, "dw"}})
      expect_rel(x, y, 1e-9, what);
    EXPECT_EQ(fast.statistics.termination, general.statistics.termination);
    EXPECT_EQ(fast.usable(), general.usable());
    EXPECT_EQ(fast.warnings, general.warnings);
    const auto& pf = fast.context.at("zt_profile");
    const auto& pg = general.context.at("zt_profile");
    EXPECT_EQ(pf.at("zt_m"), pg.at("zt_m"));
    EXPECT_EQ(pf.at("best_zt_m"), pg.at("best_zt_m"));
    ASSERT_EQ(pf.at("chi2").size(), pg.at("chi2").size());
    for (std::size_t i = 0; i < pf.at("chi2").size(); ++i)
      expect_rel(pf.at("chi2")[i].get<double>(), pg.at("chi2")[i].get<double>(), 1e-9,
                 "profile chi2 " + std::to_string(i));
  }
}
