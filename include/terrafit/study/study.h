// The seed paper's DEM studies as one call each (Han et al., Energies 2020, 13, 1867; docs/studies.md): one
// scenario swept over a condition, several bed seeds per level, and the statistic the paper's question needs.
//   speed      intrusion speed [m/s]        one-way ANOVA over the speeds (Fig. 5: "no significant difference")
//   size       the three sands (Table 1)     one-way ANOVA and the middle sand against each neighbour (Fig. 9)
//   compaction loose against compacted beds  the compacted - loose gap at the shallow and the deep third (Fig. 10-11)
//   shape      spheres against clumps        Welch's t on the two means (Fig. 13)
// Every run is cached in the study folder (the curve and its scenario): an interrupted study continues from its
// finished runs, and a cached run whose scenario differs from the plan's is run again, never reused.
//   terrafit::study::StudyOptions o{.kind = terrafit::study::StudyKind::kSpeed, .replicates = 3};
//   auto plan = terrafit::study::plan_study(terrafit::dem::Scenario::preset("circular", "quartz-sand-1"), o);
//   terrafit::study::StudyResult r = terrafit::study::run_study(plan, "study_speed");
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "terrafit/dem/scenario.h"
#include "terrafit/io/curve.h"

namespace terrafit::study {

enum class StudyKind { kSpeed, kSize, kCompaction, kShape };
std::string_view to_string(StudyKind k);
StudyKind study_kind_from_string(std::string_view s);  // "speed", "size", "compaction", "shape"; else InputError

struct StudyOptions {
  StudyKind kind = StudyKind::kSpeed;
  int replicates = 3;        // bed seeds per level, 2..20 [-]
  std::uint64_t seed = 1;    // replicate r of every level uses bed seed seed + r: the levels meet the same beds
  // The levels swept (empty = the defaults of docs/studies.md): speeds [m/s] for speed, compaction pressures [Pa]
  // for compaction (the loose bed is always the first level). Not used by size and shape.
  std::vector<double> levels;
  double alpha = 0.05;       // level of every test [-]
};

struct StudyLevel {
  std::string label;         // "v0.05", "quartz-sand-2", "loose", "5kPa", "spheres"
  double value = 0.0;        // the condition's number (speed [m/s], mean grain diameter [m], pressure [Pa], 0/1)
  std::string unit;          // "m/s", "m", "Pa", ""
  dem::Scenario scenario;    // replicate 0's scenario; replicate r differs only in bed.seed
};

struct StudyPlan {
  StudyOptions options;
  std::vector<StudyLevel> levels;
  std::string runs_key(std::size_t level, int replicate) const;  // "<label>_r<k>", the cache's file stem
  dem::Scenario scenario(std::size_t level, int replicate) const;
};
// Throws InputError for an invalid option or scenario (a level of the plan must be a valid scenario).
StudyPlan plan_study(const dem::Scenario& base, const StudyOptions& options);

// One level's runs: the response of each (the depth-averaged force over the common stroke [N]) and its mean with
// the 95 % t-interval; the mean curve and its replicate SD on the common depth grid.
struct LevelSummary {
  std::string label;
  double value = 0.0;
  std::string unit;
  std::vector<double> response_N;  // per replicate [N]
  double mean_N = 0.0, sd_N = 0.0, ci95_low_N = 0.0, ci95_high_N = 0.0;
  std::vector<double> depth_m, mean_force_N, sd_force_N;  // common grid [m], [N]
};

// One test of the study: its statistic, degrees of freedom and p-value.
struct StudyTest {
  std::string name;          // "one-way ANOVA over the speeds", "Welch t: quartz-sand-2 > quartz-sand-1", ...
  double statistic = 0.0;    // F or t [-]
  double dof1 = 0.0, dof2 = 0.0;  // F: between, within; t: Welch dof (dof2 unused)
  double p_value = 1.0;
  double effect = 0.0;       // effect size: omega^2 (ANOVA), the difference of means [N] (t)
  std::string effect_name;   // "omega^2", "difference [N]"
  double effect_low = 0.0, effect_high = 0.0;  // 95 % interval of the difference (t tests; 0 for ANOVA)
};

struct StudyResult {
  StudyKind kind = StudyKind::kSpeed;
  std::vector<LevelSummary> levels;
  std::vector<StudyTest> tests;
  // The paper's conclusion this study judges, its verdict (yes / no / partly) and why, from the numbers.
  std::string conclusion_id, conclusion, verdict, evidence;
  int runs_done = 0, runs_cached = 0;  // runs made now, runs taken from the study folder
  double cpu_seconds = 0.0;            // of the intrusions run now, bed preparation not counted [s]
  nlohmann::json to_json() const;      // docs/studies.md
};

// The statistics alone, from each level's replicate curves (runs[level][replicate]); the core of run_study and
// what the tests check against closed forms. Throws InputError when a level has fewer than 2 curves or the
// curves share no depth range.
StudyResult analyse_study(const StudyPlan& plan, const std::vector<std::vector<Curve>>& runs);

// Progress of a study: runs finished (made or cached) of the total, and the run just finished.
using StudyProgressFn = std::function<void(int done, int total, const std::string& run, bool cached)>;
// Runs every (level, replicate) of the plan not yet in `dir`/runs/ (curve CSV + scenario JSON, written
// atomically), then analyse_study. A DEM failure propagates (SolverError) with the finished runs kept.
StudyResult run_study(const StudyPlan& plan, const std::string& dir, const StudyProgressFn& progress = {});

// The statistics used (one definition each; docs/studies.md gives the formulas).
struct Anova {
  double F = 0.0, df_between = 0.0, df_within = 0.0, p = 1.0, eta2 = 0.0, omega2 = 0.0;
};
Anova one_way_anova(const std::vector<std::vector<double>>& groups);  // each group >= 2 values
// Welch's t for mean(a) - mean(b) > 0 (one-sided p) with the two-sided 95 % interval of the difference.
StudyTest welch_greater(const std::vector<double>& a, const std::vector<double>& b, const std::string& name);
// Mean, sample SD and the 95 % Student-t interval mean +- t(0.975, n - 1) SD / sqrt(n) of the finite values
// (the replicates of a level, a bulk test, a calibration's confirmation); sd, lo, hi NaN for fewer than 2.
struct MeanInterval {
  double mean = std::numeric_limits<double>::quiet_NaN(), sd = std::numeric_limits<double>::quiet_NaN();
  double lo = std::numeric_limits<double>::quiet_NaN(), hi = std::numeric_limits<double>::quiet_NaN();
  int n = 0;
};
MeanInterval mean_t_interval(const std::vector<double>& values);

}  // namespace terrafit::study
