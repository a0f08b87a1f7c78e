// diagnose(): the pipeline of named stages (src/diagnosis/pipeline.h, one translation unit each), the options'
// validator and Diagnosis::chosen(). Method: docs/diagnosis.md.
#include <chrono>
#include <cmath>

#include "diagnosis/pipeline.h"
#include "terrafit/diagnosis/diagnosis.h"
#include "terrafit/error.h"

namespace terrafit::diagnosis {

using calibration::Parameter;

bool DiagnoseOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  auto opt_pos = [](double v) { return std::isnan(v) || (v > 0 && std::isfinite(v)); };
  if (!opt_pos(speed_m_per_s)) return fail("speed_m_per_s must be positive (or unset)");
  if (!opt_pos(bed_depth_m)) return fail("bed_depth_m must be positive (or unset)");
  if (!opt_pos(container_width_m)) return fail("container_width_m must be positive (or unset)");
  if (!opt_pos(bulk_density_kg_m3)) return fail("bulk_density_kg_m3 must be positive (or unset)");
  if (max_grid_points < 20) return fail("max_grid_points must be >= 20");
  if (!(min_delta_aicc >= 0) || !std::isfinite(min_delta_aicc)) return fail("min_delta_aicc must be >= 0");
  if (!(explained_rms_ratio >= 0) || !std::isfinite(explained_rms_ratio))
    return fail("explained_rms_ratio must be >= 0");
  if (!(min_relative_effect >= 0) || !(min_relative_effect < 1))
    return fail("min_relative_effect must lie in [0, 1)");
  if (!(documented_alpha >= 0) || !(documented_alpha < 1)) return fail("documented_alpha must lie in [0, 1)");
  if (!(ambiguity_delta_aicc >= 0) || !std::isfinite(ambiguity_delta_aicc))
    return fail("ambiguity_delta_aicc must be >= 0");
  if (cv_blocks < 2 || cv_blocks > 20) return fail("cv_blocks must lie in 2..20");
  if (cv_top < 0) return fail("cv_top must be >= 0");
  if (max_iterations < 1) return fail("max_iterations must be >= 1");
  std::string e;
  if (!segmentation.IsValid(&e)) return fail("segmentation: " + e);
  for (Effect x : effects)
    if (x == Effect::kNone) return fail("effects: 'none' is always tried and must not be listed");
  return true;
}

const CandidateFit* Diagnosis::chosen() const {
  const std::string want = verdict.effects.empty() ? std::string("none") : [&] {
    std::string s;
    for (Effect e : verdict.effects) s += (s.empty() ? "" : "+") + std::string(to_string(e));
    return s;
  }();
  for (const auto& c : candidates)
    if (c.id == want) return &c;
  return nullptr;
}
Diagnosis diagnose(const Curve& sim, const Curve& real, const geometry::Foot& foot,
                   const DiagnoseOptions& options) {
  return diagnose(sim, real, foot, options, ReplicateCurves{});
}

Diagnosis diagnose(const Recording& sim, const Recording& real, const geometry::Foot& foot,
                   const DiagnoseOptions& options) {
  Curve rc = real.combined, sc = sim.combined;
  if (rc.meta.foot.empty() && !real.replicates.empty()) rc.meta = real.replicates.front().meta;
  if (sc.meta.foot.empty() && !sim.replicates.empty()) sc.meta = sim.replicates.front().meta;
  return diagnose(sc, rc, foot, options,
                  ReplicateCurves{sim.replicates, real.replicates, rig_evidence(sim), rig_evidence(real)});
}

namespace pipeline {
void run_stages(Pipeline& s) {
  stage_grid(s);          // common grid, SIM smoothed, D = REAL - SIM
  stage_noise(s);         // first-pass noise of D, test conditions, SIM's share of the noise
  stage_candidates(s);    // none and every applicable single effect, in each of its forms
  stage_refine_noise(s);  // the final noise; every criterion recomputed, one form per candidate
  stage_locate(s);        // the located mismatch intervals
  stage_select(s);        // ranking, blocked CV, ambiguity group, the candidate named first
  stage_verdict(s);       // the gates against none, open verdicts, pairs, the corrected residual
  stage_text(s);          // the sentence and its evidence
  s.d.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - s.t0).count();
}
}  // namespace pipeline

Diagnosis diagnose(const Curve& sim, const Curve& real, const geometry::Foot& foot,
                   const DiagnoseOptions& options, const ReplicateCurves& replicates) {
  pipeline::Pipeline s(sim, real, foot, options, replicates);
  pipeline::run_stages(s);
  return std::move(s.d);
}

}  // namespace terrafit::diagnosis
