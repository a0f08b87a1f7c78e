// Joint diagnosis over several test conditions (issue 17; docs/diagnosis.md, "Joint diagnosis"): one SIM/REAL
// pair per condition (three plate sizes, four feet, two bed depths, ...), every effect of the catalogue fitted
// to all of them at once with its physical parameters shared where the physics shares them
// (EffectModel::scaling: one value per material, per rig, per prepared bed, or free per condition/foot), and
// the verdict chosen on the summed evidence. A scale-up by grain shape, an overburden term and rig compliance
// look alike on one pair; across plate sizes they scale differently, and that is what this fit reads.
//
// Each entry is first diagnosed on its own by diagnose() (its grid, noise model and single-pair verdict are
// kept); the joint criterion is the sum of the entries' -2 ln L on those noise models plus 2K (K the shared
// fit's varying parameters) with the small-sample term on the summed effective sample size. SI units.
#pragma once

#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "terrafit/diagnosis/diagnosis.h"
#include "terrafit/io/csv.h"

namespace terrafit::diagnosis {

// One test condition: a SIM/REAL pair with the labels that say what it shares with the others.
struct JointEntry {
  std::string label;     // "60 mm plate" (default: "entry <i>")
  Curve sim, real;       // combined curves [m, N]
  ReplicateCurves replicates;
  geometry::Foot foot;
  // What the physics shares (SharedOver): a material parameter takes one value per `material`, a rig parameter
  // one per `rig`, a preparation parameter one per `preparation` (the bed preparation protocol: a systematic
  // packing or datum difference is the protocol's). Empty labels: one material, one rig and one preparation for
  // every entry.
  std::string material, rig, preparation;
  // The prepared beds this condition was pressed into: entries with the same `bed` label share those beds
  // (several plates pressed into one box, or a simulator's bed files reused for every foot), so their beds'
  // random level is one nuisance for them all. Empty: beds of its own.
  std::string bed;
  // REAL's stated test conditions (NaN = from its metadata or unknown), as DiagnoseOptions reads them.
  double speed_m_per_s = std::numeric_limits<double>::quiet_NaN();
  double bed_depth_m = std::numeric_limits<double>::quiet_NaN();
  double container_width_m = std::numeric_limits<double>::quiet_NaN();
  double bulk_density_kg_m3 = std::numeric_limits<double>::quiet_NaN();
  // SIM under another foot (depth [m], force [N]), for the next-experiment design only: a model SIM's law or a
  // DEM run of SIM's scenario with the foot changed. Empty: the design takes this entry's SIM pressure on the
  // new cross-section (docs/diagnosis.md 8, "The next experiment").
  std::function<Curve(const geometry::Foot&)> sim_at;
};

// One physical parameter of a joint candidate: one value for the entries of its group.
struct JointParameter {
  std::string name, unit;       // "q_c", "Pa"
  std::string shared_over;      // to_string(SharedOver): "material", "rig", ...
  std::string group;            // the label it is shared over ("sand-2", "rig-A", or the entry's label)
  std::vector<std::string> entries;  // labels of the entries that share it
  double value = 0.0, stderr_ = 0.0;  // physical units; stderr_ from the joint GLS covariance (0 = unknown)
  double ci95_low = 0.0, ci95_high = 0.0;
  bool fixed = false;           // held at its bound (the effect's sub-form), not fitted
};

struct JointCandidate {
  Effect effect = Effect::kNone;  // kNone for none
  std::string id;                 // "cohesion", "none"
  int k = 0;                      // varying parameters of the joint fit
  double criterion = 0.0;         // sum of -2 ln L over the entries + 2k + small-sample term
  double delta_none = 0.0;        // criterion - criterion(none) (negative = better than none)
  double delta_best = 0.0;        // criterion - criterion(best plausible)
  bool converged = false, plausible = true;
  // Some entry's stated conditions differ the way this effect needs (CandidateFit::documented) and none rules
  // it out; or corroborate it (CandidateFit::corroborated).
  bool documented = false, corroborated = false;
  double loglik = 0.0;             // sum of the entries' -2 ln L (the criterion without its parameter terms)
  std::vector<std::string> notes;  // "60 mm plate: implausible: ..."
  std::vector<JointParameter> parameters;
  std::vector<double> rmse_N;           // per entry: RMS(REAL - corrected) [N]
  std::vector<double> explained_rms_N;  // per entry: RMS(corrected - SIM) [N]
  std::vector<std::vector<double>> fitted_N;  // per entry: the corrected SIM on the entry's grid [N]
};

// The next test to run when the joint verdict still has look-alikes (issue 17 part 2): the foot size that
// separates the named candidate best from every look-alike, predicted with each candidate's fitted parameters.
struct ExperimentProposal {
  std::string condition;        // "a circular foot of r 15 mm (0.5 x '60 mm plate')"
  // What the test changes: "foot" (another foot size), or a stated condition matched to SIM's (REAL pressed at
  // SIM's value): "speed", "bed depth", "container width", "bulk density" (to_string(TestCondition)).
  std::string kind;
  // For a matched condition: the value REAL is to be tested at, SIM's [SI: m/s, m, m, kg/m^3]; else 0.
  double value = 0.0;
  geometry::Foot foot;          // the proposed foot (a matched condition: the reference entry's own)
  std::string reference;        // the entry it is derived from (its SIM and noise, scaled)
  double depth_m = 0.0;         // the depth the predictions are quoted at [m]
  std::vector<std::string> candidates;      // the named one first, then its look-alikes
  std::vector<double> predicted_N;          // each candidate's force at depth_m [N]
  // Per look-alike: the criterion difference expected between it and the named candidate once the proposed
  // condition is added to the entries, the smaller of the two ways round (the named one true and the look-alike
  // refitted to everything, and the reverse); each way is one simulated test: the true candidate's prediction
  // with the reference's own replicate scatter, diagnosed jointly with the entries [-].
  std::vector<double> expected_delta;
  // The look-alikes the proposed condition separates from the named candidate (expected_delta >= the ambiguity
  // threshold both ways) and those it does not: no proposed foot size tells them apart, and the catalogue's
  // separating measurement is what remains.
  std::vector<std::string> separates, inseparable;
};

struct JointVerdict {
  // The effect named first on the joint evidence; kNone: no mismatch beyond the noise under any condition;
  // kUnexplained: a mismatch some entry locates that no effect with shared parameters explains.
  Effect effect = Effect::kNone;
  std::vector<Effect> ambiguous_with;  // plausible candidates within ambiguity_delta_aicc of the best
  double delta_none = 0.0, delta_next = 0.0;
  // Accepted as a documented difference by the likelihood-ratio test against none (DiagnoseOptions::
  // documented_alpha) rather than the dAICc gate: its p-value (NaN otherwise).
  double documented_p = std::numeric_limits<double>::quiet_NaN();
  // Set when look-alikes remain and some foot size separates at least one of them from the named candidate;
  // empty condition otherwise.
  ExperimentProposal proposal;
  std::string best_candidate;  // for kUnexplained: the best candidate by the criterion, plausible or not
  std::string text;
};

struct JointDiagnosis {
  std::vector<std::string> labels;  // per entry
  std::vector<Diagnosis> single;    // each entry diagnosed on its own (the same noise models)
  std::vector<JointCandidate> candidates;  // sorted by criterion, none included
  JointVerdict verdict;
  double seconds = 0.0;
  const JointCandidate* chosen() const;  // the verdict's candidate (none's entry for none/unexplained)
};

// Throws InputError for fewer than one entry, unusable curves or options.
JointDiagnosis diagnose_joint(const std::vector<JointEntry>& entries, const DiagnoseOptions& options = {});

// Reads a PAIRS.json (docs/data-format.md, "Joint diagnosis pairs"): curve paths relative to the file's folder, a
// foot by a paper name (+ foot_scale, default the curves' metadata) or by its dimensions (geometry/foot_json.h).
// InputError naming the file, the entry and what was expected.
std::vector<JointEntry> read_joint_pairs(const std::string& path, const io::ReadOptions& read = {});

nlohmann::json to_json(const JointDiagnosis& d);
std::string summary_text(const JointDiagnosis& d);
// Self-contained HTML page (inline SVG, no scripts): the verdict, every condition's curves, the shared
// parameters, the candidates' joint scores, the proposed next test.
std::string render_html(const JointDiagnosis& d, const std::string& title);

}  // namespace terrafit::diagnosis
