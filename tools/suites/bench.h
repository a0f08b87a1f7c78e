// The scorer of the concealed benchmark (`terrafit diagnose-bench`): runs the diagnosis on every pair of a suite
// and scores it against the suite's answer key. Part of terrafit::suites (not installed). docs/diagnosis.md.
#pragma once

#include <limits>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "terrafit/diagnosis/diagnosis.h"

namespace terrafit::suites {

struct BenchCase {
  std::string id;                  // "<sub-suite>/<case>" for a sub-suite's case
  std::string suite;               // "." (the folder's own key) or the sub-suite folder's name
  std::string truth;               // effect id from the answer key (a label outside the catalogue is kept as given)
  std::string foot;                // the foot diagnosed with (from the curves' metadata, else the key)
  std::string verdict;             // diagnosed effect; "error" when the pair could not be read or diagnosed
  std::string error;               // that one-line reason (empty otherwise)
  std::vector<std::string> ambiguous_with;
  double score = 0.0;              // 1 correct, 0.5 truth listed as ambiguous alternative, 0 wrong
  double rmse_before_N = 0.0, rmse_after_N = 0.0;
  double seconds = 0.0;
  // What the evidence allows, from the truth's own candidate (the single effect the key names), NaN when the
  // catalogue has no such candidate or it did not converge: its criterion against none, and against the best
  // other converged candidate (plausible or not). A truth within 2 of another candidate (Burnham & Anderson
  // 2002: Delta < 2 = substantial support for both) cannot be preferred by any rule that selects among these
  // fits on this evidence; one above -10 against none is not detected by the none gate.
  double truth_vs_none = std::numeric_limits<double>::quiet_NaN();   // [-]
  double truth_vs_other = std::numeric_limits<double>::quiet_NaN();  // [-] (negative: the truth is best)
};
// A binomial proportion k / n with its 95 % Wilson score interval (Wilson 1927; Agresti & Coull 1998: close to
// nominal coverage down to n of a few tens, and never outside [0, 1], unlike the Wald interval).
struct Proportion {
  int k = 0, n = 0;
  double value() const { return n ? static_cast<double>(k) / n : 0.0; }
  double lo = 0.0, hi = 0.0;  // the interval's bounds (0, 0 for n = 0)
  std::string text() const;   // "40.0 % [21.9–61.3] (8/20)"
};
Proportion wilson(int k, int n, double z = 1.959963984540054);

struct BenchResult {
  std::vector<BenchCase> cases;
  std::vector<std::string> labels;              // row/column order of the confusion matrix
  std::vector<std::vector<int>> confusion;      // [truth][verdict]
  double top1 = 0.0;                            // mean score over all pairs (1 named first, 0.5 listed)
  double top1_effects = 0.0;                    // mean score over non-null pairs
  // Strict counts, each a binomial proportion with its 95 % interval: the truth named first; the truth named
  // first or listed among the look-alikes; nulls given an effect (pairs not diagnosed are misses, not alarms).
  Proportion first, first_effects, listed, false_alarms;
  // Over effect pairs: the truth's candidate detectable (beats none by the gate, Delta <= -10) and separable
  // (detectable and ahead of every other candidate by more than 2): the share a selection among the catalogue's
  // fits could name first on this evidence. Not a score of the method: a bound on what its forms can tell.
  Proportion truth_detectable, truth_separable;
  double false_alarm_rate = 0.0;                // nulls diagnosed as an effect
  int n_null = 0;
  int n_errors = 0;                             // pairs not read or not diagnosed (scored 0, not false alarms)
  double rmse_reduction = 0.0;                  // mean (1 - after/before) over true positives
  double max_seconds = 0.0;
  std::map<std::string, std::pair<double, int>> by_foot;   // foot -> (mean score, pairs)
  std::map<std::string, std::pair<double, int>> by_suite;  // "." or sub-suite -> (mean score, pairs)
  // Joint cases (a case folder with pairs.json, diagnosed by diagnose_joint): each of their conditions
  // diagnosed on its own and scored against the same truth (null without joint cases).
  std::shared_ptr<BenchResult> one_by_one;
  std::string table() const;                    // printable summary
  nlohmann::json to_json() const;
};
// Runs the diagnosis on every case of `dir`'s answer key (answer_key.json, key.json or answers.json: a
// {"cases": [{"case", "effect"}]} document, a bare array, or {id: effect}) and scores it. Pairs may be laid out
// as pairs/<id>_sim.csv + pairs/<id>_real.csv (terrafit conceal), <id>_sim.csv + <id>_real.csv, <id>/sim.csv +
// <id>/real.csv or pairs/<id>/{sim,real}.csv. The foot comes from the curves' `# foot` / `# foot_scale` metadata
// (else the key's "foot" / "foot_scale"); the key's effect is used only for scoring. With `subsuites`, every
// folder directly under `dir` that holds its own answer key (test_data/concealed/dem) is scored too, its case
// ids prefixed "<folder>/": the suite is scored as a whole, and by sub-suite. `only` (may be empty) restricts
// the run to these case ids.
BenchResult run_bench(const std::string& dir, const diagnosis::DiagnoseOptions& options = {},
                      const std::vector<std::string>& only = {}, bool subsuites = true);
// The scores of a list of diagnosed cases (confusion matrix, top-1 overall, by foot and by sub-suite, ...).
BenchResult summarise_bench(std::vector<BenchCase> cases);

}  // namespace terrafit::suites
