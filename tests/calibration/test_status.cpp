// The typed solver status (FitStatistics::termination, issue 20): one test per outcome that can be provoked,
// on the path a caller takes (fit_pressure_sinkage / fit_model, fast or general, fit_generic, the batch).
// Callers read the status; the message is text for humans and is only printed here when a check fails.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "terrafit/calibration/fit.h"
#include "terrafit/error.h"
#include "terrafit/geometry/foot.h"

namespace {

namespace tc = terrafit::calibration;
using terrafit::Curve;
using terrafit::geometry::Foot;
using terrafit::geometry::FootShape;

Curve pressure_curve(int count = 200, unsigned seed = 3) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> nd(0.0, 1.0);
  Curve c;
  for (int i = 1; i <= count; ++i) {
    const double z = 0.05 * i / count;
    c.depth_m.push_back(z);
    c.pressure_Pa.push_back(2.0e5 * std::pow(z, 1.1) * (1.0 + 0.02 * nd(rng)) + 20.0 * nd(rng));
  }
  return c;
}

const Foot& circular() {
  static const Foot foot = Foot::paper(FootShape::kCircular);
  return foot;
}

tc::ModelOptions general_only() {
  tc::ModelOptions o;
  o.fit.allow_fast_path = false;
  return o;
}

TEST(SolverStatus, WordsRoundTripAndConvergedMeansConvergedOrNothingToSolve) {
  for (tc::Termination t : {tc::Termination::kConverged, tc::Termination::kIterationLimit,
                            tc::Termination::kFailure, tc::Termination::kNothingToSolve})
    EXPECT_EQ(tc::termination_from_string(tc::to_string(t)), t);
  EXPECT_EQ(tc::to_string(tc::Termination::kIterationLimit), "iteration-limit");
  EXPECT_TRUE(tc::is_converged(tc::Termination::kConverged));
  EXPECT_TRUE(tc::is_converged(tc::Termination::kNothingToSolve));
  EXPECT_FALSE(tc::is_converged(tc::Termination::kIterationLimit));
  EXPECT_FALSE(tc::is_converged(tc::Termination::kFailure));
  EXPECT_THROW(tc::termination_from_string("converged "), terrafit::InputError);
}

TEST(SolverStatus, ConvergedOnTheFastPathAndOnTheGeneralPath) {
  const Curve c = pressure_curve();
  const tc::FitResult fast = tc::fit_model(terrafit::models::ModelKind::kPressureSinkage, c, circular());
  EXPECT_EQ(fast.statistics.termination, tc::Termination::kConverged) << fast.statistics.message;
  EXPECT_TRUE(fast.statistics.converged);
  EXPECT_TRUE(fast.statistics.fast_path);
  EXPECT_TRUE(fast.usable()) << fast.why_not_usable();
  const tc::FitResult general = tc::fit_pressure_sinkage(c, circular(), general_only());
  EXPECT_EQ(general.statistics.termination, tc::Termination::kConverged) << general.statistics.message;
  EXPECT_TRUE(general.statistics.converged);
  EXPECT_FALSE(general.statistics.fast_path);
  // The flag is typed in the JSON too, and documents from before it read as the general path.
  const nlohmann::json j = fast.to_json();
  EXPECT_EQ(j["statistics"]["fast_path"], true);
  EXPECT_TRUE(tc::FitResult::from_json(j).statistics.fast_path);
  nlohmann::json old = j;
  old["statistics"].erase("fast_path");
  EXPECT_FALSE(tc::FitResult::from_json(old).statistics.fast_path);
  old["statistics"]["fast_path"] = "yes";
  EXPECT_THROW(tc::FitResult::from_json(old), terrafit::InputError);
}

TEST(SolverStatus, IterationLimitOfOneIsAnIterationLimitAndNotUsable) {
  tc::ModelOptions o;
  o.fit.max_iterations = 1;
  const tc::FitResult f = tc::fit_pressure_sinkage(pressure_curve(), circular(), o);
  // The fast path needs more than one iteration, so the general path ran and was stopped by the limit.
  EXPECT_FALSE(f.statistics.fast_path);
  EXPECT_EQ(f.statistics.termination, tc::Termination::kIterationLimit) << f.statistics.message;
  EXPECT_FALSE(f.statistics.converged);
  EXPECT_FALSE(f.usable());
  ASSERT_FALSE(f.unusable_reasons().empty());
  EXPECT_EQ(f.unusable_reasons()[0].rfind("the solver did not converge (", 0), 0u) << f.why_not_usable();
  EXPECT_EQ(f.to_json()["statistics"]["termination"], "iteration-limit");
}

TEST(SolverStatus, ANonFiniteModelDuringTheSolveIsAFailure) {
  // Finite at the start's first point (the engine's up-front check), NaN at every other point: Ceres cannot
  // evaluate the cost at the start and stops with FAILURE.
  tc::DataSet d;
  for (int i = 1; i <= 20; ++i) {
    d.x.push_back(0.01 * i);
    d.y.push_back(3.0 * 0.01 * i);
  }
  const tc::ModelValue value = [](double x, int, const double* p) {
    return x > 0.015 ? std::numeric_limits<double>::quiet_NaN() : p[0] * x;
  };
  tc::Parameter a;
  a.name = "a";
  a.value = 1.0;
  const tc::FitResult f = tc::fit_generic("line", {a}, d, value, {}, {});
  EXPECT_EQ(f.statistics.termination, tc::Termination::kFailure) << f.statistics.message;
  EXPECT_FALSE(f.statistics.converged);
  EXPECT_FALSE(f.usable());
  EXPECT_EQ(f.statistics.message.rfind("solver failure: ", 0), 0u) << f.statistics.message;
}

TEST(SolverStatus, NoVaryingParameterIsNothingToSolveAndCountsAsConverged) {
  tc::DataSet d;
  for (int i = 1; i <= 10; ++i) {
    d.x.push_back(i);
    d.y.push_back(2.0 * i + 0.1 * (i % 3));
  }
  tc::Parameter a;
  a.name = "a";
  a.value = 2.0;
  a.vary = false;
  const tc::FitResult f =
      tc::fit_generic("line", {a}, d, [](double x, int, const double* p) { return p[0] * x; }, {}, {});
  EXPECT_EQ(f.statistics.termination, tc::Termination::kNothingToSolve);
  EXPECT_TRUE(f.statistics.converged);
  EXPECT_EQ(f.statistics.iterations, 0);
}

TEST(SolverStatus, TooFewPointsIsBadInputThrownBeforeAnySolve) {
  Curve c;
  c.depth_m = {0.01, 0.02};
  c.pressure_Pa = {1000.0, 2100.0};
  EXPECT_THROW(tc::fit_pressure_sinkage(c, circular()), terrafit::InputError);
  EXPECT_THROW(tc::fit_pressure_sinkage(c, circular(), general_only()), terrafit::InputError);
  // The batch rethrows it after every thread has finished.
  EXPECT_THROW(tc::fit_pressure_sinkage_batch({pressure_curve(), c}, circular(), {}, 2), terrafit::InputError);
}

TEST(SolverStatus, AllZeroForceIsSolvedToTheBoundAndNotUsable) {
  // F = 0 everywhere: the best K >= 0 is the bound K = 0. The solver converges (status), but the estimate is at
  // its bound and the data do not rise: not usable, for the reasons stated, on both paths (the fast path
  // declines a curve without any spread).
  Curve c;
  for (int i = 1; i <= 40; ++i) {
    c.depth_m.push_back(1e-3 * i);
    c.force_N.push_back(0.0);
  }
  const tc::FitResult f = tc::fit_pressure_sinkage(c, circular());
  const tc::FitResult g = tc::fit_pressure_sinkage(c, circular(), general_only());
  for (const tc::FitResult* r : {&f, &g}) {
    EXPECT_FALSE(r->statistics.fast_path);
    EXPECT_EQ(r->statistics.termination, tc::Termination::kConverged) << r->statistics.message;
    EXPECT_FALSE(r->usable());
    EXPECT_TRUE(r->param("K").at_bound) << r->why_not_usable();
  }
  EXPECT_EQ(f.why_not_usable(), g.why_not_usable());
}

TEST(SolverStatus, TheBatchCarriesEachCurvesOwnStatus) {
  Curve zero;
  for (int i = 1; i <= 40; ++i) {
    zero.depth_m.push_back(1e-3 * i);
    zero.pressure_Pa.push_back(0.0);
  }
  tc::ModelOptions capped;
  capped.fit.max_iterations = 1;
  const std::vector<Curve> curves = {pressure_curve(), zero, pressure_curve(50, 9)};
  for (const tc::ModelOptions& o : {tc::ModelOptions{}, capped}) {
    const std::vector<tc::FitResult> batch = tc::fit_pressure_sinkage_batch(curves, circular(), o, 2);
    ASSERT_EQ(batch.size(), curves.size());
    for (std::size_t i = 0; i < curves.size(); ++i) {
      const tc::FitResult one = tc::fit_pressure_sinkage(curves[i], circular(), o);
      EXPECT_EQ(batch[i].statistics.termination, one.statistics.termination) << i;
      EXPECT_EQ(batch[i].statistics.fast_path, one.statistics.fast_path) << i;
      EXPECT_EQ(batch[i].usable(), one.usable()) << i;
    }
  }
}

}  // namespace
