// Stage candidates: none and every single effect of the catalogue that applies to the foot and that the
// recordings allow (drift needs REAL's time column), each fitted in each of its forms (docs/diagnosis.md, 2).
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "diagnosis/pipeline.h"

namespace terrafit::diagnosis::pipeline {

void stage_candidates(Pipeline& s) {
  const DiagnoseOptions& options = s.options;
  const geometry::Foot& foot = s.foot;
  const Conditions& conditions = s.conditions;
  const Problem& pb = s.pb;
  std::vector<CandidateFit>& cands = s.cands;
  // Singles.
  std::vector<Effect> effects = options.effects.empty() ? catalogue() : options.effects;
  cands.push_back(evaluate_candidate(pb, {}, options, conditions));
  for (Effect e : effects)
    if (applies_to(e, foot) && available(e, s.ctx))
      for (auto& f : evaluate_forms(pb, {e}, options, conditions)) cands.push_back(std::move(f));
}

}  // namespace terrafit::diagnosis::pipeline
