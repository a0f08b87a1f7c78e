// The concealed benchmark's analytic generator and its scorer (terrafit::suites, tools/suites/): the checked-in
// suite is what the generator writes, the bench scores sub-suites and foreign keys, and a CI subset of the
// checked-in suite is diagnosed without false alarms (the full bench is `terrafit diagnose-bench`).
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "suites/analytic.h"
#include "suites/bench.h"
#include "terrafit/error.h"
#include "terrafit/diagnosis/rig_evidence.h"
#include "terrafit/geometry/foot.h"
#include "terrafit/io/csv.h"

namespace fs = std::filesystem;
using namespace terrafit;
using namespace terrafit::suites;

namespace {

std::string concealed_dir() { return std::string(TERRAFIT_SOURCE_DIR) + "/test_data/concealed"; }

}  // namespace

TEST(DiagnosisConcealed, CheckedInSuiteMatchesItsGenerator) {
  const fs::path tmp = fs::temp_directory_path() / ("terrafit_conceal_" + std::to_string(::getpid()));
  ConcealOptions o;
  o.out_dir = tmp.string();
  const int n = generate_concealed_suite(o);
  EXPECT_GE(n, 50);
  EXPECT_EQ(io::read_file((tmp / "answer_key.json").string()), io::read_file(concealed_dir() + "/answer_key.json"));
  EXPECT_EQ(io::read_file((tmp / "pairs" / "case_07" / "real.csv").string()),
            io::read_file(concealed_dir() + "/pairs/case_07/real.csv"));
  EXPECT_EQ(io::read_file((tmp / "pairs" / "case_07" / "foot").string()),
            io::read_file(concealed_dir() + "/pairs/case_07/foot"));
  fs::remove_all(tmp);
}

TEST(DiagnosisConcealed, TheBenchScoresTheSuiteWithItsSubSuites) {
  // test_data/concealed holds the analytic key and, in dem/, the DEM-made suite's own key: both are scored,
  // the sub-suite's ids prefixed with its folder; without sub-suites the DEM case is not found.
  const BenchResult r = run_bench(concealed_dir(), {}, {"case_01", "dem/dem_06"});
  ASSERT_EQ(r.cases.size(), 2u) << r.table();
  EXPECT_EQ(r.cases[0].id, "case_01");
  EXPECT_EQ(r.cases[0].suite, ".");
  EXPECT_EQ(r.cases[1].id, "dem/dem_06");
  EXPECT_EQ(r.cases[1].suite, "dem");
  EXPECT_EQ(r.cases[1].truth, "floor");
  ASSERT_EQ(r.by_suite.size(), 2u);
  EXPECT_EQ(r.by_suite.at("dem").second, 1);
  EXPECT_NE(r.table().find("top-1 by suite: top level"), std::string::npos) << r.table();
  const BenchResult top = run_bench(concealed_dir(), {}, {"case_01", "dem/dem_06"}, false);
  EXPECT_EQ(top.cases.size(), 1u);
  // The summary of a case list is the same as the bench's own.
  const BenchResult again = summarise_bench(r.cases);
  EXPECT_EQ(again.top1, r.top1);
  EXPECT_EQ(again.confusion, r.confusion);
  EXPECT_EQ(summarise_bench({}).top1, 0.0);  // no cases: zero scores, not NaN
}

TEST(DiagnosisConcealed, TheBenchReadsAForeignKeyAndScoresAnUnreadablePairAsAMissWithItsReason) {
  // A hold-out suite is someone else's files: its key spells ids its own way, may name physics outside the
  // catalogue, and one pair may be broken. The bench reads the spellings, keeps going past the broken pair
  // (one row with its one-line reason, a miss but no false alarm) and scores the rest.
  const fs::path tmp = fs::temp_directory_path() / ("terrafit_foreign_" + std::to_string(::getpid()));
  fs::remove_all(tmp);
  for (const char* c : {"case_01", "case_02", "case_07"}) {
    fs::create_directories(tmp / c);
    for (const char* f : {"sim.csv", "real.csv"})
      fs::copy_file(fs::path(concealed_dir()) / "pairs" / c / f, tmp / c / f);
  }
  fs::create_directories(tmp / "broken");
  fs::copy_file(fs::path(concealed_dir()) / "pairs" / "case_02" / "sim.csv", tmp / "broken" / "sim.csv");
  io::write_file_atomic((tmp / "broken" / "real.csv").string(), "# foot: circular\ndepth_mm,force_N\n1,2\n2,abc\n");
  // case_07 is a null pair labelled with an effect outside the catalogue: it can only be missed.
  io::write_file_atomic((tmp / "answers.json").string(),
                        R"({"case_01": "Overburden", "case_02": {"effect": "NULL"}, "case_07": "humidity",
                            "broken": "no_effect"})");
  const BenchResult r = run_bench(tmp.string(), {});
  ASSERT_EQ(r.cases.size(), 4u) << r.table();
  std::map<std::string, BenchCase> by_id;
  for (const auto& c : r.cases) by_id[c.id] = c;
  EXPECT_EQ(by_id["case_01"].truth, "overburden");
  EXPECT_EQ(by_id["case_01"].score, 1.0) << r.table();
  EXPECT_EQ(by_id["case_02"].truth, "none");
  EXPECT_EQ(by_id["case_02"].verdict, "none");
  EXPECT_EQ(by_id["case_07"].truth, "humidity");
  EXPECT_EQ(by_id["case_07"].score, 0.0);
  const BenchCase& b = by_id["broken"];
  EXPECT_EQ(b.verdict, "error");
  EXPECT_EQ(b.score, 0.0);
  EXPECT_NE(b.error.find("real.csv:4"), std::string::npos) << b.error;
  EXPECT_NE(b.error.find("abc"), std::string::npos) << b.error;
  EXPECT_EQ(r.n_errors, 1);
  EXPECT_EQ(r.n_null, 2);              // case_02 and the broken pair
  EXPECT_EQ(r.false_alarm_rate, 0.0);  // the broken null pair is a miss, not an alarm
  EXPECT_DOUBLE_EQ(r.top1, 0.5);       // 2 of 4
  EXPECT_EQ(r.first.k, 2);
  EXPECT_EQ(r.first.n, 4);
  EXPECT_EQ(r.first_effects.k, 1);     // case_01 of the two effect pairs (humidity is outside the catalogue)
  EXPECT_EQ(r.false_alarms.k, 0);
  EXPECT_EQ(r.false_alarms.n, 2);
  ASSERT_EQ(r.labels.back(), "error");
  ASSERT_EQ(r.labels[r.labels.size() - 2], "other");
  EXPECT_EQ(r.confusion[r.labels.size() - 2][0], 1);      // humidity -> none
  EXPECT_EQ(r.confusion[0][r.labels.size() - 1], 1);      // none -> error
  EXPECT_NE(r.table().find("not diagnosed (scored as misses): 1 of 4 pairs"), std::string::npos) << r.table();
  EXPECT_EQ(r.to_json()["n_errors"], 1);
  // A suite none of whose pairs can be diagnosed is bad input, named by the first pair's reason.
  fs::remove_all(tmp / "case_01");
  fs::remove_all(tmp / "case_02");
  fs::remove_all(tmp / "case_07");
  try {
    run_bench(tmp.string(), {});
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("could be diagnosed"), std::string::npos) << e.what();
  }
  fs::remove_all(tmp);
}

TEST(DiagnosisConcealed, CiSubsetIsDiagnosedWithoutFalseAlarms) {
  // One pair of each of several effects and three null pairs of the checked-in suite (the full bench is
  // `terrafit diagnose-bench test_data/concealed`; its numbers are in docs/diagnosis.md).
  const nlohmann::json key = nlohmann::json::parse(io::read_file(concealed_dir() + "/answer_key.json"));
  std::vector<std::string> pick;
  std::map<std::string, int> seen;
  for (const auto& c : key["cases"]) {
    const std::string e = c["effect"];
    const int limit = e == "none" ? 3 : 1;
    if (c["magnitude"] == "small" || (seen[e] >= limit)) continue;
    ++seen[e];
    pick.push_back(c["case"]);
  }
  ASSERT_GE(pick.size(), 10u);
  const BenchResult r = run_bench(concealed_dir(), {}, pick);
  EXPECT_EQ(r.false_alarm_rate, 0.0) << r.table();
  EXPECT_GE(r.top1, 0.8) << r.table();
  EXPECT_GE(r.rmse_reduction, 0.5) << r.table();
  // The per-foot scores partition the pairs: each foot's pairs are those the key names it for, and their
  // pair-weighted mean is the overall top-1.
  std::map<std::string, int> feet;
  for (const auto& c : key["cases"])
    if (std::find(pick.begin(), pick.end(), c["case"].get<std::string>()) != pick.end()) ++feet[c["foot"].get<std::string>()];
  double weighted = 0;
  int total = 0;
  ASSERT_EQ(r.by_foot.size(), feet.size()) << r.table();
  for (const auto& [foot, v] : r.by_foot) {
    EXPECT_EQ(v.second, feet[foot]) << foot;
    weighted += v.first * v.second;
    total += v.second;
  }
  EXPECT_EQ(total, static_cast<int>(r.cases.size()));
  EXPECT_NEAR(weighted / total, r.top1, 1e-12);
}

TEST(DiagnosisConcealed, WilsonIntervalsMatchTheirClosedForms) {
  const double z2 = 1.959963984540054 * 1.959963984540054;
  // No successes: [0, z^2 / (n + z^2)]; all successes: [n / (n + z^2), 1] (Wilson 1927).
  const Proportion none = wilson(0, 30);
  EXPECT_DOUBLE_EQ(none.lo, 0.0);
  EXPECT_NEAR(none.hi, z2 / (30 + z2), 1e-15);
  EXPECT_NEAR(none.hi, 0.113513, 1e-6);
  const Proportion all = wilson(10, 10);
  EXPECT_NEAR(all.lo, 10 / (10 + z2), 1e-15);
  EXPECT_DOUBLE_EQ(all.hi, 1.0);
  // Otherwise the bounds are where the score test of p against k/n reaches z: |k/n - p| = z sqrt(p (1 - p) / n)
  // (the interval's definition, Wilson 1927), one below and one above k/n.
  const Proportion mid = wilson(8, 20);
  for (const double p : {mid.lo, mid.hi})
    EXPECT_NEAR(std::fabs(0.4 - p) / std::sqrt(p * (1 - p) / 20), 1.959963984540054, 1e-9) << p;
  EXPECT_LT(mid.lo, 0.4);
  EXPECT_GT(mid.hi, 0.4);
  EXPECT_EQ(mid.text(), "40.0 % [21.9–61.3] (8/20)");
  EXPECT_EQ(wilson(0, 0).hi, 0.0);  // no pairs: no interval, not NaN
}

TEST(DiagnosisConcealed, StrictCountsSeparateTheTruthNamedFirstFromTheTruthListed) {
  auto c = [](const char* truth, const char* verdict, std::vector<std::string> amb) {
    BenchCase b;
    b.id = truth + std::string("_") + verdict;
    b.truth = truth;
    b.verdict = verdict;
    b.ambiguous_with = std::move(amb);
    b.score = b.verdict == b.truth ? 1.0
              : std::find(b.ambiguous_with.begin(), b.ambiguous_with.end(), b.truth) != b.ambiguous_with.end() ? 0.5
                                                                                                                  : 0.0;
    return b;
  };
  const BenchResult r = summarise_bench({c("shape", "shape", {}), c("wall", "shape", {"wall"}),
                                         c("floor", "none", {}), c("none", "none", {}), c("none", "cohesion", {})});
  EXPECT_EQ(r.first.k, 2);   // shape, and the first null
  EXPECT_EQ(r.listed.k, 3);  // + wall listed
  EXPECT_EQ(r.first_effects.k, 1);
  EXPECT_EQ(r.first_effects.n, 3);
  EXPECT_EQ(r.false_alarms.k, 1);
  EXPECT_EQ(r.false_alarms.n, 2);
  EXPECT_DOUBLE_EQ(r.top1, 2.5 / 5);
  EXPECT_EQ(r.to_json()["named_or_listed"]["k"], 3);
}

TEST(DiagnosisConcealed, WhatTheEvidenceAllowsCountsTheTruthDetectableByTheGateAndSeparableByTwo) {
  auto c = [](const char* truth, double vs_none, double vs_other) {
    BenchCase b;
    b.id = truth;
    b.truth = truth;
    b.verdict = "none";
    b.truth_vs_none = vs_none;
    b.truth_vs_other = vs_other;
    return b;
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  // Detectable: vs none <= -10. Separable: detectable and at least 2 ahead of every other candidate (or alone).
  const BenchResult r = summarise_bench({c("shape", -50, -3), c("wall", -50, -1.9), c("floor", -9.9, -20),
                                         c("cohesion", -10, nan), c("inertia", nan, nan), c("none", nan, nan)});
  EXPECT_EQ(r.truth_detectable.n, 5);  // effect pairs only
  EXPECT_EQ(r.truth_detectable.k, 3);  // shape, wall, cohesion
  EXPECT_EQ(r.truth_separable.k, 2);   // shape, cohesion
  EXPECT_EQ(r.to_json()["truth_separable"]["k"], 2);
  EXPECT_TRUE(r.to_json()["cases"][4]["truth_vs_none"].is_null());
}

TEST(DiagnosisConcealed, TheTruthsOwnCandidateIsScoredAgainstNoneAndTheBestOther) {
  // dem/dem_06 of the bundled suite (a floor pair): the bench's two numbers against the candidates of the same
  // diagnosis run directly, recomputed here from its candidate list.
  const BenchResult r = run_bench(concealed_dir(), {}, {"dem/dem_06"});
  ASSERT_EQ(r.cases.size(), 1u);
  ASSERT_EQ(r.cases[0].truth, "floor");
  const std::string dir = concealed_dir() + "/dem/pairs/dem_06/";
  const Recording sim = io::read_curve_csv(dir + "sim.csv"), real = io::read_curve_csv(dir + "real.csv");
  const auto foot = geometry::Foot::paper(real.combined.meta.foot,
                                          geometry::foot_scale_from_metadata(real.combined.meta, 1.0, "real"));
  const diagnosis::Diagnosis d =
      diagnosis::diagnose(sim.combined, real.combined, foot, {},
                          diagnosis::ReplicateCurves{sim.replicates, real.replicates, diagnosis::rig_evidence(sim),
                                                     diagnosis::rig_evidence(real)});
  double none = 0, floor = 0, other = 1e300;
  for (const auto& c : d.candidates) {
    if (c.effects.empty()) none = c.aicc;
    else if (c.effects.size() == 1 && c.effects[0] == diagnosis::Effect::kFloor) floor = c.aicc;
  }
  for (const auto& c : d.candidates)
    if (c.converged && !c.effects.empty() && !(c.effects.size() == 1 && c.effects[0] == diagnosis::Effect::kFloor))
      other = std::min(other, c.aicc);
  EXPECT_NEAR(r.cases[0].truth_vs_none, floor - none, 1e-9);
  EXPECT_NEAR(r.cases[0].truth_vs_other, floor - other, 1e-9);
  EXPECT_LT(r.cases[0].truth_vs_none, -10.0);  // the bundled floor pair is detected (verdict floor)
}
