// Experiment design for the joint diagnosis (private to src/diagnosis): which further foot size would separate
// the named candidate from its look-alikes. docs/diagnosis.md, 8.
#pragma once

#include <vector>

#include "terrafit/diagnosis/joint.h"

namespace terrafit::diagnosis::detail {

// From the fitted candidates of `d` (its verdict's candidate and the look-alikes it is ambiguous with): for a
// foot 0.5x the smallest and 2x the largest of the entries (same shape), each candidate's curve predicted with
// its fitted parameters (shared ones as fitted, per-condition ones from the reference entry), SIM taken at the
// reference's pressure times the new cross-section; returns the proposal with the largest smallest expected
// difference, or an empty one when no look-alike remains or none reaches ambiguity_delta_aicc.
ExperimentProposal propose_experiment(const JointDiagnosis& d, const std::vector<JointEntry>& entries,
                                      const DiagnoseOptions& options);

}  // namespace terrafit::diagnosis::detail
