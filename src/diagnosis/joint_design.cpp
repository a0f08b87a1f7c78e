// Experiment design for the joint diagnosis: the foot size that would separate the look-alikes best.
// Method and assumptions: docs/diagnosis.md, 8 ("The next experiment").
#include "diagnosis/joint_design.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "diagnosis/text_format.h"

namespace terrafit::diagnosis::detail {
namespace {

geometry::Foot scaled(const geometry::Foot& f, double k) {
  geometry::Foot g = f;
  g.radius_m *= k;
  g.length_m *= k;
  g.width_m *= k;
  g.thickness_m *= k;
  return g;
}

// Physical values of candidate c's parameters under entry `label` (shared ones and that entry's own).
std::vector<std::pair<std::string, double>> values_for(const JointCandidate& c, const std::string& label) {
  std::vector<std::pair<std::string, double>> v;
  for (const auto& p : c.parameters)
    if (std::find(p.entries.begin(), p.entries.end(), label) != p.entries.end()) v.emplace_back(p.name, p.value);
  return v;
}

// Candidate c's curve on grid z for the proposed foot, SIM `sim` [N] on that grid.
std::vector<double> predict(const JointCandidate& c, const std::string& label, const EffectContext& ctx,
                            const std::vector<double>& z, const BaseFn& sim) {
  std::vector<double> out(z.size());
  if (c.effect == Effect::kNone || !applies_to(c.effect, *ctx.foot)) {
    for (std::size_t i = 0; i < z.size(); ++i) out[i] = sim(z[i]);
    return out;
  }
  const auto vals = values_for(c, label);
  const std::vector<ParameterSpec> specs = parameters(c.effect, ctx);
  std::vector<double> p(specs.size());
  for (std::size_t j = 0; j < specs.size(); ++j) {
    double phys = specs[j].offset + specs[j].scale * specs[j].starts.front();
    for (const auto& [name, value] : vals)
      if (name == specs[j].name) phys = value;
    p[j] = std::clamp((phys - specs[j].offset) / specs[j].scale, std::min(specs[j].lo, specs[j].hi),
                      std::max(specs[j].lo, specs[j].hi));
  }
  for (std::size_t i = 0; i < z.size(); ++i) out[i] = apply(c.effect, ctx, p.data(), z[i], sim);
  return out;
}

}  // namespace

ExperimentProposal propose_experiment(const JointDiagnosis& d, const std::vector<JointEntry>& entries,
                                      const DiagnoseOptions& options) {
  ExperimentProposal best;
  const JointCandidate* named = d.chosen();
  if (!named || named->effect == Effect::kNone || d.verdict.ambiguous_with.empty()) return best;
  std::vector<const JointCandidate*> others;
  for (Effect e : d.verdict.ambiguous_with)
    for (const auto& c : d.candidates)
      if (c.effect == e) others.push_back(&c);
  if (others.empty()) return best;
  // The smallest and the largest foot (by full cross-section) as references.
  std::size_t small = 0, large = 0;
  for (std::size_t i = 1; i < entries.size(); ++i) {
    if (entries[i].foot.full_area_m2() < entries[small].foot.full_area_m2()) small = i;
    if (entries[i].foot.full_area_m2() > entries[large].foot.full_area_m2()) large = i;
  }
  double best_score = -1.0;
  for (const auto& [ref, k] : {std::pair<std::size_t, double>{small, 0.5}, {large, 2.0}}) {
    const Diagnosis& rd = d.single[ref];
    const auto& z = rd.grid.z_m;
    if (z.size() < 2 || rd.grid.sim_smooth_N.size() != z.size()) continue;
    const geometry::Foot foot = scaled(entries[ref].foot, k);
    // SIM under the new foot: the reference's pressure on the new cross-section (an assumption of the design
    // only; the test itself will say what the simulation gives).
    const double ratio = foot.full_area_m2() / entries[ref].foot.full_area_m2();
    std::vector<double> s(z.size()), sigma(z.size());
    for (std::size_t i = 0; i < z.size(); ++i) {
      s[i] = rd.grid.sim_smooth_N[i] * ratio;
      sigma[i] = rd.noise.sigma_N[i] * ratio;  // the same relative noise
    }
    const BaseFn sim = [&z, &s](double zz) {
      if (zz <= 0) return 0.0;
      if (zz <= z.front()) return s.front() * zz / z.front();
      if (zz >= z.back()) return s.back();
      const std::size_t i = static_cast<std::size_t>(std::upper_bound(z.begin(), z.end(), zz) - z.begin());
      const double t = (zz - z[i - 1]) / (z[i] - z[i - 1]);
      return s[i - 1] + t * (s[i] - s[i - 1]);
    };
    EffectContext ctx = make_context(foot, z, s);
    const std::string& label = d.labels[ref];
    const std::vector<double> mb = predict(*named, label, ctx, z, sim);
    ExperimentProposal prop;
    prop.foot = foot;
    prop.reference = label;
    prop.depth_m = z.back();
    prop.condition = "a " + foot.name() + " foot " + text::fmt(k, 2) + " x that of '" + label + "'";
    prop.candidates.push_back(named->id);
    prop.predicted_N.push_back(mb.back());
    double worst = std::numeric_limits<double>::infinity();
    const double tau = std::max(1.0, rd.noise.tau());
    for (const JointCandidate* o : others) {
      const std::vector<double> mo = predict(*o, label, ctx, z, sim);
      double chi2 = 0;
      for (std::size_t i = 0; i < z.size(); ++i) chi2 += std::pow((mb[i] - mo[i]) / sigma[i], 2);
      chi2 /= tau;
      prop.candidates.push_back(o->id);
      prop.predicted_N.push_back(mo.back());
      prop.expected_delta.push_back(chi2);
      worst = std::min(worst, chi2);
    }
    if (worst > best_score && worst >= options.ambiguity_delta_aicc) {
      best_score = worst;
      best = prop;
    }
  }
  return best;
}

}  // namespace terrafit::diagnosis::detail
