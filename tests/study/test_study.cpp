// The paper's DEM studies (terrafit::study, docs/studies.md): the tests against closed forms, the plan of each
// study, the verdict from known responses, and the cache that lets an interrupted study continue.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "terrafit/error.h"
#include "terrafit/io/curve.h"
#include "terrafit/study/study.h"
#include "tiny_scenario.h"

namespace fs = std::filesystem;
using namespace terrafit;
using namespace terrafit::study;

namespace {

// The shared tiny intrusion (tests/tiny_scenario.h), 3 mm deep.
dem::Scenario tiny() { return test::tiny_dem_scenario(0.003); }

// F = c z on 0..10 mm: its depth average over the stroke is c * 5 mm exactly (the trapezoid rule is exact).
Curve line(double c) {
  Curve k;
  for (int i = 0; i <= 40; ++i) {
    k.depth_m.push_back(0.00025 * i);
    k.force_N.push_back(c * 0.00025 * i);
  }
  return k;
}

}  // namespace

TEST(Study, OneWayAnovaMatchesItsClosedForm) {
  // Groups {1,2,3}, {2,3,4}, {5,6,7}: SS_between 26, SS_within 6, F(2, 6) = 13; for 2 numerator dof the F tail is
  // (1 + 2F/d2)^(-d2/2) = (16/3)^-3 = 27/4096; eta^2 = 26/32, omega^2 = (26 - 2)/(32 + 1).
  const Anova a = one_way_anova({{1, 2, 3}, {2, 3, 4}, {5, 6, 7}});
  EXPECT_NEAR(a.F, 13.0, 1e-12);
  EXPECT_EQ(a.df_between, 2.0);
  EXPECT_EQ(a.df_within, 6.0);
  EXPECT_NEAR(a.p, 27.0 / 4096.0, 1e-12);
  EXPECT_NEAR(a.eta2, 26.0 / 32.0, 1e-12);
  EXPECT_NEAR(a.omega2, 24.0 / 33.0, 1e-12);
  EXPECT_THROW(one_way_anova({{1, 2}}), InputError);
  EXPECT_THROW(one_way_anova({{1, 2}, {3}}), InputError);
}

TEST(Study, WelchTMatchesTheClosedFormOfFourDegreesOfFreedom) {
  // {3,4,5} against {1,2,3}: equal variances and sizes, so the Welch dof is 2 (n - 1) = 4, t = 2 / sqrt(2/3);
  // the t(4) tail is 1/2 - (3/8) x / sqrt(1 + x^2/4) (1 - x^2 / (12 (1 + x^2/4))).
  const StudyTest t = welch_greater({3, 4, 5}, {1, 2, 3}, "a > b");
  const double x = 2.0 / std::sqrt(2.0 / 3.0), u = 1 + x * x / 4;
  EXPECT_NEAR(t.statistic, x, 1e-12);
  EXPECT_NEAR(t.dof1, 4.0, 1e-12);
  EXPECT_NEAR(t.p_value, 0.5 - 0.375 * x / std::sqrt(u) * (1 - x * x / (12 * u)), 1e-10);
  EXPECT_NEAR(t.effect, 2.0, 1e-12);
  // 95 % interval 2 +- t_{0.975,4} sqrt(2/3), t_{0.975,4} = 2.776445105.
  EXPECT_NEAR(t.effect_high - t.effect, 2.776445105 * std::sqrt(2.0 / 3.0), 1e-8);
  EXPECT_GT(welch_greater({1, 2, 3}, {3, 4, 5}, "b > a").p_value, 0.95);
}

TEST(Study, PlansSweepOneConditionAndMeetTheSameBedsOnEveryLevel) {
  StudyOptions o;
  o.kind = StudyKind::kSpeed;
  o.levels = {0.1, 0.05};
  o.seed = 7;
  const StudyPlan p = plan_study(tiny(), o);
  ASSERT_EQ(p.levels.size(), 2u);
  EXPECT_EQ(p.levels[0].label, "v0.05");  // sorted
  EXPECT_DOUBLE_EQ(p.scenario(1, 0).intrusion.speed_m_per_s, 0.1);
  EXPECT_EQ(p.scenario(0, 2).bed.seed, 9u);
  EXPECT_EQ(p.scenario(1, 2).bed.seed, 9u);
  EXPECT_EQ(p.runs_key(1, 2), "v0.1_r3");
  o.kind = StudyKind::kSize;
  o.levels.clear();
  dem::Scenario finer = tiny();
  finer.sand.size_scale = 1.5;  // sand 3's 3 mm grains x 3 would not fit the tiny box beside the foot
  const StudyPlan size = plan_study(finer, o);
  ASSERT_EQ(size.levels.size(), 3u);
  EXPECT_LT(size.levels[0].value, size.levels[1].value);  // mean diameters grow from sand 1 to sand 3
  EXPECT_LT(size.levels[1].value, size.levels[2].value);
  for (const auto& l : size.levels) EXPECT_DOUBLE_EQ(l.scenario.sand.size_scale, 1.5);
  EXPECT_THROW(plan_study(tiny(), o), InputError);  // a level that does not fit the box is refused up front
  o.kind = StudyKind::kCompaction;
  const StudyPlan comp = plan_study(tiny(), o);
  ASSERT_EQ(comp.levels.size(), 2u);
  EXPECT_FALSE(comp.levels[0].scenario.bed.compacted);
  EXPECT_TRUE(comp.levels[1].scenario.bed.compacted);
  EXPECT_DOUBLE_EQ(comp.levels[1].scenario.bed.compaction_pressure_Pa, 5000.0);
  o.kind = StudyKind::kShape;
  const StudyPlan shape = plan_study(tiny(), o);
  EXPECT_EQ(shape.levels[0].scenario.shape, dem::ShapeMix::kSpheres);
  EXPECT_NE(shape.levels[1].scenario.shape, dem::ShapeMix::kSpheres);
  // Bad options are refused with what was expected.
  o.replicates = 1;
  EXPECT_THROW(plan_study(tiny(), o), InputError);
  o.replicates = 3;
  o.kind = StudyKind::kSpeed;
  o.levels = {0.1, -1};
  EXPECT_THROW(plan_study(tiny(), o), InputError);
  o.kind = StudyKind::kShape;
  EXPECT_THROW(plan_study(tiny(), o), InputError);  // shape takes no levels
  EXPECT_THROW(study_kind_from_string("colour"), InputError);
}

TEST(Study, TheVerdictFollowsTheTestOnKnownResponses) {
  StudyOptions o;
  o.kind = StudyKind::kSpeed;
  o.levels = {0.05, 0.1, 0.2};
  const StudyPlan p = plan_study(tiny(), o);
  // Responses c * 5 mm: {1,2,3}, {2,3,4}, {5,6,7} x 5e-3 N for c = 200..1400 N/m: the ANOVA of the closed form.
  auto level = [](std::vector<double> cs) {
    std::vector<Curve> out;
    for (double c : cs) out.push_back(line(c / 0.005));
    return out;
  };
  const StudyResult differ = analyse_study(p, {level({1, 2, 3}), level({2, 3, 4}), level({5, 6, 7})});
  ASSERT_EQ(differ.levels.size(), 3u);
  EXPECT_NEAR(differ.levels[2].mean_N, 6.0, 1e-9);
  EXPECT_NEAR(differ.levels[2].response_N[0], 5.0, 1e-9);
  ASSERT_EQ(differ.tests.size(), 1u);
  EXPECT_NEAR(differ.tests[0].statistic, 13.0, 1e-6);
  EXPECT_NEAR(differ.tests[0].p_value, 27.0 / 4096.0, 1e-8);
  EXPECT_EQ(differ.verdict, "no");  // the speeds differ at 0.05
  EXPECT_EQ(differ.conclusion_id, "speed-independent");
  const StudyResult same = analyse_study(p, {level({1, 2, 3}), level({2, 3, 1}), level({3, 1, 2})});
  EXPECT_NEAR(same.tests[0].statistic, 0.0, 1e-9);
  EXPECT_EQ(same.verdict, "yes");
  EXPECT_EQ(same.to_json()["conclusion"]["verdict"], "yes");
  // Shape: clumps above spheres by far more than their scatter -> yes; the reverse -> no.
  o.kind = StudyKind::kShape;
  o.levels.clear();
  const StudyPlan sp = plan_study(tiny(), o);
  EXPECT_EQ(analyse_study(sp, {level({1, 1.1, 0.9}), level({2, 2.1, 1.9})}).verdict, "yes");
  EXPECT_EQ(analyse_study(sp, {level({2, 2.1, 1.9}), level({1, 1.1, 0.9})}).verdict, "no");
  EXPECT_THROW(analyse_study(sp, {level({1}), level({2, 2.1})}), InputError);  // one run is no replicate SD
}

TEST(Study, AnInterruptedStudyContinuesFromItsCachedRunsAndRerunsAChangedOne) {
  const fs::path dir = fs::temp_directory_path() / "terrafit_study_cache";
  fs::remove_all(dir);
  StudyOptions o;
  o.kind = StudyKind::kShape;
  o.replicates = 2;
  const StudyPlan p = plan_study(tiny(), o);
  const StudyResult first = run_study(p, dir.string());
  EXPECT_EQ(first.runs_done, 4);
  EXPECT_EQ(first.runs_cached, 0);
  EXPECT_GT(first.levels[0].mean_N, 0.0);
  // "Interrupted" after three runs: one curve gone; the rerun makes only that one and gives the same numbers
  // (a DEM run is bit-reproducible by seed).
  fs::remove(dir / "runs" / (p.runs_key(1, 1) + ".csv"));
  const StudyResult again = run_study(p, dir.string());
  EXPECT_EQ(again.runs_done, 1);
  EXPECT_EQ(again.runs_cached, 3);
  EXPECT_EQ(again.levels[1].response_N, first.levels[1].response_N);
  // A changed plan (another depth) never reuses a cached run of the old one.
  dem::Scenario deeper = tiny();
  deeper.intrusion.max_depth_m = 0.0035;
  const StudyResult changed = run_study(plan_study(deeper, o), dir.string());
  EXPECT_EQ(changed.runs_done, 4);
  fs::remove_all(dir);
}
