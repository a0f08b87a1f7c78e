// Stage select: candidates ranked by the criterion, blocked CV, the ambiguity group of the best plausible
// candidate and the one named first (docs/diagnosis.md, 3: near-ties, look-alikes, metadata).
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "diagnosis/pipeline.h"
#include "terrafit/diagnosis/effect_model.h"

namespace terrafit::diagnosis::pipeline {

namespace {

bool nests(const CandidateFit& a, const CandidateFit& b) {
  return pipeline::nests(a.effects, b.effects, [&b](const char* name) { return held_at_bound(b, name); });
}

// Whether a's blocked out-of-sample error is lower than b's by more than its standard error (the paired
// difference over the depth blocks; the one-standard-error rule, Hastie, Tibshirani & Friedman 2009, 7.10).
bool cv_clearly_better(const CandidateFit& a, const CandidateFit& b) {
  const std::size_t K = a.cv_block_scores.size();
  if (K < 2 || b.cv_block_scores.size() != K) return false;
  double m = 0, s2 = 0;
  for (std::size_t j = 0; j < K; ++j) m += a.cv_block_scores[j] - b.cv_block_scores[j];
  m /= static_cast<double>(K);
  for (std::size_t j = 0; j < K; ++j) s2 += std::pow(a.cv_block_scores[j] - b.cv_block_scores[j] - m, 2);
  const double se = std::sqrt(s2 / static_cast<double>(K - 1) / static_cast<double>(K));
  return m < -se;
}

// The candidate named first among near-ties of the AICc-best (|dAICc| < tie):
//  1. uninformative parameters (Burnham & Anderson 2002, 2.6; Arnold 2010, J. Wildl. Manage. 74, 1175): a
//     candidate that contains a simpler one and does not beat it by dAICc >= tie gives way to the simpler one;
//  2. between candidates that do not nest, the blocked out-of-sample error decides when it disagrees with AICc
//     by more than its standard error.
const CandidateFit* select_among_near_ties(const std::vector<const CandidateFit*>& plaus,
                                           const CandidateFit* best, double tie) {
  for (bool changed = true; changed;) {
    changed = false;
    for (const CandidateFit* c : plaus)
      if (c != best && nests(*best, *c) && c->aicc - best->aicc < tie) {
        best = c;
        changed = true;
        break;
      }
  }
  const CandidateFit* pick = best;
  for (const CandidateFit* c : plaus) {
    if (c == best || std::fabs(c->aicc - best->aicc) >= tie || nests(*c, *best) || nests(*best, *c)) continue;
    if (cv_clearly_better(*c, *best) && (pick == best || c->cv_score < pick->cv_score)) pick = c;
  }
  return pick;
}

}  // namespace

void stage_select(Pipeline& s) {
  const DiagnoseOptions& options = s.options;
  const geometry::Foot& foot = s.foot;
  const Diagnosis& d = s.d;
  const std::size_t n = s.d.grid.size();
  const Problem& pb = s.pb;
  std::vector<CandidateFit>& cands = s.cands;
  double& aicc_none = s.aicc_none;
  double& rss_none = s.rss_none;
  int& k_none = s.k_none;
  double& rms_sigma = s.rms_sigma;
  std::vector<const CandidateFit*>& plaus = s.plaus;
  std::vector<const CandidateFit*>& group = s.group;
  const CandidateFit*& best = s.best;
  aicc_none = cands[0].aicc;
  rss_none = cands[0].rss_std;
  k_none = cands[0].k;
  sort_by_aicc(cands);
  // Blocked CV for none, the best few and every plausible candidate not strongly separated from the best.
  {
    int done = 0;
    double a0 = std::numeric_limits<double>::infinity();
    for (const auto& c : cands)
      if (c.plausible && !c.effects.empty()) a0 = std::min(a0, c.aicc);
    for (auto& c : cands) {
      if (c.effects.empty() ||
          (c.plausible && (done < options.cv_top || c.aicc - a0 < options.min_delta_aicc))) {
        blocked_cv(pb, c, options);
        if (!c.effects.empty()) ++done;
      }
    }
  }
  rms_sigma = d.noise.rms_sigma_N();
  // The best plausible single effect, near-ties (< ambiguity) ordered by out-of-sample error.
  plaus.clear();
  for (const auto& c : cands)
    if (!c.effects.empty() && c.plausible) plaus.push_back(&c);
  // Ambiguous with the AICc-best: about equal evidence (|dAICc| < 2), or not strongly separated
  // (< min_delta_aicc) while the two corrected curves differ by less than the noise (this data cannot tell them
  // apart). Among the near-ties (|dAICc| < 2) select_among_near_ties decides which is named first.
  auto indistinguishable = [&](const CandidateFit* a, const CandidateFit* b) {
    const double dd = std::fabs(a->aicc - b->aicc);
    std::vector<double> diff(n);
    for (std::size_t i = 0; i < n; ++i) diff[i] = a->fitted_N[i] - b->fitted_N[i];
    return dd < options.ambiguity_delta_aicc || (dd < options.min_delta_aicc && rms(diff) < rms_sigma);
  };
  best = plaus.empty() ? nullptr : plaus[0];
  group.clear();
  if (best) {
    group.push_back(best);
    for (const CandidateFit* c : plaus)
      if (c != plaus[0] && indistinguishable(c, plaus[0])) group.push_back(c);
    best = select_among_near_ties(plaus, best, options.ambiguity_delta_aicc);
    // An instrument error and the physical effect it looks like on these curves (look_alikes): when the data
    // cannot tell them apart the physical one is named and the instrument one listed with the measurement that
    // separates them (a rig's load cell is calibrated before a test series; the simulated physics is what the
    // comparison questions). The instrument is named when the curves favour it or its look-alike is implausible.
    if (best->effects.size() == 1 && is_instrument(best->effects[0]))
      for (Effect alike : look_alikes(best->effects[0], foot)) {
        const auto it = std::find_if(group.begin(), group.end(), [&](const CandidateFit* c) {
          return c->effects.size() == 1 && c->effects[0] == alike;
        });
        if (it != group.end()) {
          best = *it;
          break;
        }
      }
    // Among candidates this data cannot tell apart, one whose cause the metadata documents (a known difference
    // in the test conditions, CandidateFit::corroborated) is named first: the evidence of the curves is equal,
    // the metadata is not. The others stay listed as ambiguous.
    // A documented difference (CandidateFit::documented) weighs more: its candidate is named first unless the
    // curves strongly favour another (dAICc >= min_delta_aicc, Burnham & Anderson 2002: essentially no support
    // left); the AICc-best stays listed as ambiguous.
    if (!best->documented)
      for (const CandidateFit* c : plaus)
        if (c->documented && c->effects.size() == 1 && c->aicc - plaus[0]->aicc < options.min_delta_aicc) {
          if (std::find(group.begin(), group.end(), c) == group.end()) group.push_back(c);
          best = c;
          break;
        }
    if (!best->corroborated)
      for (const CandidateFit* c : group)
        if (c->corroborated && c->effects.size() == 1) {
          best = c;
          break;
        }
  }
}

}  // namespace terrafit::diagnosis::pipeline
