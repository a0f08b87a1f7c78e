// Experiment design for the joint diagnosis: the foot size that would separate the look-alikes best.
// Method and assumptions: docs/diagnosis.md, 8 ("The next experiment").
#include "diagnosis/joint_design.h"

#include <gsl/gsl_cdf.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "diagnosis/effects/sub_model.h"
#include "diagnosis/text_format.h"
#include "terrafit/error.h"
#include "terrafit/io/curve.h"

namespace terrafit::diagnosis::detail {
namespace {

constexpr double kDesignPower = 0.8;  // chance that the proposed test separates what it is proposed for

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

// SIM under the proposed foot on the reference's grid [N]: the entry's own simulator when it has one, else the
// reference's smoothed SIM pressure on the new cross-section.
std::vector<double> sim_under(const JointEntry& ref, const Diagnosis& rd, const geometry::Foot& foot) {
  const auto& z = rd.grid.z_m;
  std::vector<double> s(z.size());
  if (ref.sim_at) {
    const Curve c = ref.sim_at(foot);
    if (c.size() < 2 || !c.has_force() || c.depth_m.back() < z.back() * (1.0 - 1e-9))
      throw InputError("experiment design: SIM under " + foot.name() + " foot does not reach " +
                       text::fmt(z.back() * 1e3, 3) + " mm");
    for (std::size_t i = 0; i < z.size(); ++i) s[i] = interpolate_linear(c.depth_m, c.force_N, z[i]);
    return s;
  }
  const double ratio = foot.full_area_m2() / ref.foot.full_area_m2();
  for (std::size_t i = 0; i < z.size(); ++i) s[i] = rd.grid.sim_smooth_N[i] * ratio;
  return s;
}

// The factor by which each replicate of `reps` departs from their mean at z (1 when the mean vanishes).
std::vector<std::vector<double>> scatter(const std::vector<Curve>& reps, const Curve& mean, const std::vector<double>& z) {
  std::vector<std::vector<double>> out;
  double top = 0;
  for (double f : mean.force_N) top = std::max(top, std::fabs(f));
  for (const Curve& r : reps) {
    if (r.size() < 2 || !r.has_force()) continue;
    std::vector<double> k(z.size(), 1.0);
    for (std::size_t i = 0; i < z.size(); ++i) {
      const double m = interpolate_linear(mean.depth_m, mean.force_N, z[i]);
      if (std::fabs(m) > 1e-6 * top) k[i] = interpolate_linear(r.depth_m, r.force_N, z[i]) / m;
    }
    out.push_back(std::move(k));
  }
  return out;
}

Curve on_grid(const std::vector<double>& z, const std::vector<double>& f, const CurveMetadata& meta) {
  Curve c;
  c.depth_m = z;
  c.force_N = f;
  c.meta = meta;
  return c;
}

// The proposed test as it would come out if candidate `truth` were right: SIM under the new foot and REAL =
// truth's prediction on it, each with the reference's own scatter (its replicates' departures from their mean;
// a single run's residual from the reference's fitted curve, all on the REAL side).
JointEntry simulated_test(const JointEntry& ref, const Diagnosis& rd, const geometry::Foot& foot,
                          const std::vector<double>& sim, const std::vector<double>& real, const std::string& label) {
  const auto& z = rd.grid.z_m;
  JointEntry e;
  e.label = label;
  e.foot = foot;
  e.material = ref.material;
  e.rig = ref.rig;
  e.preparation = ref.preparation;
  e.bed = ref.bed;
  e.speed_m_per_s = ref.speed_m_per_s;
  e.bed_depth_m = ref.bed_depth_m;
  e.container_width_m = ref.container_width_m;
  e.bulk_density_kg_m3 = ref.bulk_density_kg_m3;
  const auto ks = scatter(ref.replicates.sim, ref.sim, z), kr = scatter(ref.replicates.real, ref.real, z);
  if (ks.size() >= 2 && kr.size() >= 2) {
    for (const auto& k : ks) {
      std::vector<double> f(z.size());
      for (std::size_t i = 0; i < z.size(); ++i) f[i] = sim[i] * k[i];
      e.replicates.sim.push_back(on_grid(z, f, ref.sim.meta));
    }
    for (const auto& k : kr) {
      std::vector<double> f(z.size());
      for (std::size_t i = 0; i < z.size(); ++i) f[i] = real[i] * k[i];
      e.replicates.real.push_back(on_grid(z, f, ref.real.meta));
    }
    e.sim = combine_replicates(e.replicates.sim);
    e.real = combine_replicates(e.replicates.real);
    return e;
  }
  // One run a side: the reference's residual REAL - fitted, scaled to the new forces.
  const CandidateFit* c = rd.chosen();
  const std::vector<double>& fitted = c && c->fitted_N.size() == z.size() ? c->fitted_N : rd.grid.sim_N;
  std::vector<double> f(z.size());
  for (std::size_t i = 0; i < z.size(); ++i) {
    const double fit = fitted[i];
    const double scale = std::fabs(fit) > 1e-12 ? std::fabs(real[i] / fit) : 1.0;
    f[i] = real[i] + (rd.grid.real_N[i] - fit) * scale;
  }
  e.sim = on_grid(z, sim, ref.sim.meta);
  e.real = on_grid(z, f, ref.real.meta);
  return e;
}

// REAL's and SIM's stated value of condition `which` as diagnosis `d` used them [SI; NaN = unknown].
std::pair<double, double> stated(const Diagnosis& d, TestCondition which) {
  switch (which) {
    case TestCondition::kSpeed:
      return {d.speed_m_per_s, d.sim_speed_m_per_s};
    case TestCondition::kBedDepth:
      return {d.bed_depth_m, d.sim_bed_depth_m};
    case TestCondition::kContainerWidth:
      return {d.container_width_m, d.sim_container_width_m};
    case TestCondition::kBulkDensity:
      return {d.bulk_density_kg_m3, d.sim_bulk_density_kg_m3};
    case TestCondition::kNone:
      break;
  }
  return {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN()};
}

// Entry e's stated REAL value of condition `which` (JointEntry's field).
double& stated_field(JointEntry& e, TestCondition which) {
  switch (which) {
    case TestCondition::kSpeed:
      return e.speed_m_per_s;
    case TestCondition::kBedDepth:
      return e.bed_depth_m;
    case TestCondition::kContainerWidth:
      return e.container_width_m;
    case TestCondition::kBulkDensity:
    case TestCondition::kNone:
      break;
  }
  return e.bulk_density_kg_m3;
}

// "0.1 m/s", "30 mm", "1295 kg/m^3".
std::string with_unit(TestCondition which, double v) {
  switch (which) {
    case TestCondition::kSpeed:
      return text::fmt(v) + " m/s";
    case TestCondition::kBedDepth:
    case TestCondition::kContainerWidth:
      return text::fmt(v * 1e3) + " mm";
    case TestCondition::kBulkDensity:
    case TestCondition::kNone:
      break;
  }
  return text::fmt(v, 4) + " kg/m^3";
}

}  // namespace

ExperimentProposal propose_experiment(const JointDiagnosis& d, const std::vector<JointEntry>& entries,
                                      const DiagnoseOptions& options, const JointRun& rerun) {
  ExperimentProposal best;
  const JointCandidate* named = d.chosen();
  if (!named || named->effect == Effect::kNone || d.verdict.ambiguous_with.empty()) return best;
  // The hypotheses: the named candidate first, then its look-alikes.
  std::vector<const JointCandidate*> hyp{named};
  for (Effect e : d.verdict.ambiguous_with)
    for (const auto& c : d.candidates)
      if (c.effect == e) hyp.push_back(&c);
  if (hyp.size() < 2) return best;
  DiagnoseOptions inner = options;
  inner.effects.clear();
  for (const JointCandidate* h : hyp) inner.effects.push_back(h->effect);
  // The smallest and the largest foot (by full cross-section) as references.
  std::size_t small = 0, large = 0;
  for (std::size_t i = 1; i < entries.size(); ++i) {
    if (entries[i].foot.full_area_m2() < entries[small].foot.full_area_m2()) small = i;
    if (entries[i].foot.full_area_m2() > entries[large].foot.full_area_m2()) large = i;
  }
  // A look-alike counts as separated when the test is expected to leave it beyond the ambiguity threshold with
  // 80 % power (the usual design power, Cohen 1988): the criterion difference of one contrast behaves as
  // (sqrt(lambda) + Z)^2 with Z standard normal, so lambda >= (sqrt(threshold) + z_0.8)^2 (= 5.1 for 2).
  const double needed = std::pow(std::sqrt(options.ambiguity_delta_aicc) + gsl_cdf_ugaussian_Pinv(kDesignPower), 2);
  std::size_t best_count = 0;
  double best_min = -1.0;
  // One proposed condition on reference entry `ref`: SIM `s` under it [N on the reference's grid], the entry that
  // condition makes given REAL's curve, and each hypothesis's REAL curve under it. Scores it and keeps the best.
  using MakeEntry = std::function<JointEntry(const std::vector<double>& sim, const std::vector<double>& real,
                                             const std::string& label)>;
  using Predict = std::function<std::vector<double>(std::size_t a, const EffectContext& ctx, const BaseFn& sim)>;
  auto consider = [&](ExperimentProposal prop, std::size_t ref, const geometry::Foot& foot, const std::vector<double>& s,
                      const MakeEntry& make, const Predict& real_of) {
    const Diagnosis& rd = d.single[ref];
    const auto& z = rd.grid.z_m;
    const BaseFn sim = [&z, &s](double zz) {
      if (zz <= 0) return 0.0;
      if (zz <= z.front()) return s.front() * zz / z.front();
      return interpolate_linear(z, s, zz);
    };
    const EffectContext ctx = make_context(foot, z, s);
    // delta[a][b]: criterion of b minus that of a when a is true.
    const std::size_t H = hyp.size();
    std::vector<std::vector<double>> delta(H, std::vector<double>(H, std::numeric_limits<double>::infinity()));
    std::vector<double> predicted(H);
    for (std::size_t a = 0; a < H; ++a) {
      const std::vector<double> m = real_of(a, ctx, sim);
      predicted[a] = m.back();
      std::vector<JointEntry> more = entries;
      more.push_back(make(s, m, "proposed test (" + hyp[a]->id + " true)"));
      const JointDiagnosis out = rerun(more, inner);
      double ca = std::numeric_limits<double>::quiet_NaN();
      for (const auto& c : out.candidates)
        if (c.effect == hyp[a]->effect) ca = c.criterion;
      for (std::size_t b = 0; b < H; ++b)
        for (const auto& c : out.candidates)
          if (b != a && c.effect == hyp[b]->effect && c.converged && std::isfinite(ca)) delta[a][b] = c.criterion - ca;
    }
    prop.foot = foot;
    prop.reference = d.labels[ref];
    prop.depth_m = z.back();
    prop.candidates.push_back(named->id);
    prop.predicted_N.push_back(predicted[0]);
    double min_sep = std::numeric_limits<double>::infinity();
    for (std::size_t b = 1; b < H; ++b) {
      const double e = std::min(delta[0][b], delta[b][0]);
      prop.candidates.push_back(hyp[b]->id);
      prop.predicted_N.push_back(predicted[b]);
      prop.expected_delta.push_back(e);
      if (e >= needed) {
        prop.separates.push_back(hyp[b]->id);
        min_sep = std::min(min_sep, e);
      } else {
        prop.inseparable.push_back(hyp[b]->id);
      }
    }
    // The condition that separates the most look-alikes, then the one whose weakest separation is strongest.
    const std::size_t count = prop.separates.size();
    if (count > 0 && (count > best_count || (count == best_count && min_sep > best_min))) {
      best_count = count;
      best_min = min_sep;
      best = prop;
    }
  };
  // Another foot size: 0.5 x the smallest or 2 x the largest, SIM under it as sim_under() says.
  for (const auto& [ref, k] : {std::pair<std::size_t, double>{small, 0.5}, {large, 2.0}}) {
    const Diagnosis& rd = d.single[ref];
    if (rd.grid.z_m.size() < 2 || rd.grid.sim_smooth_N.size() != rd.grid.z_m.size()) continue;
    const geometry::Foot foot = scaled(entries[ref].foot, k);
    const std::string& label = d.labels[ref];
    ExperimentProposal prop;
    prop.kind = "foot";
    prop.condition = "a " + foot.name() + " foot " + text::fmt(k, 2) + " x that of '" + label + "'";
    consider(
        prop, ref, foot, sim_under(entries[ref], rd, foot),
        [&, ref = ref](const std::vector<double>& s, const std::vector<double>& m, const std::string& l) {
          return simulated_test(entries[ref], rd, foot, s, m, l);
        },
        [&](std::size_t a, const EffectContext& ctx, const BaseFn& sim) {
          return predict(*hyp[a], label, ctx, rd.grid.z_m, sim);
        });
  }
  // A stated condition matched: REAL pressed under SIM's value of a condition some hypothesis is a difference in
  // (EffectModel::condition), on the largest entry where both values are known and differ. Under that hypothesis
  // the mismatch vanishes there (the effect has nothing to act on, whatever its law); every other hypothesis keeps
  // its fitted correction (their laws do not depend on that condition); SIM is the entry's own.
  std::vector<TestCondition> knobs;
  for (const JointCandidate* h : hyp) {
    const TestCondition c = effect_model(h->effect).condition;
    if (c != TestCondition::kNone && std::find(knobs.begin(), knobs.end(), c) == knobs.end()) knobs.push_back(c);
  }
  for (TestCondition which : knobs) {
    std::size_t ref = entries.size();
    for (std::size_t i = 0; i < entries.size(); ++i) {
      const auto [real, simv] = stated(d.single[i], which);
      if (std::isnan(real) || std::isnan(simv) || d.single[i].grid.z_m.size() < 2 ||
          d.single[i].grid.sim_smooth_N.size() != d.single[i].grid.z_m.size())
        continue;
      Conditions one;
      *one.of(which) = {real, simv};
      if (same_condition(which, one)) continue;
      if (ref == entries.size() || entries[i].foot.full_area_m2() > entries[ref].foot.full_area_m2()) ref = i;
    }
    if (ref == entries.size()) continue;
    const Diagnosis& rd = d.single[ref];
    const auto [real, simv] = stated(rd, which);
    const std::string& label = d.labels[ref];
    ExperimentProposal prop;
    prop.kind = to_string(which);
    prop.value = simv;
    prop.condition = "'" + label + "' again with REAL at SIM's " + to_string(which) + " (" + with_unit(which, simv) +
                     " instead of " + with_unit(which, real) + "; or SIM re-run at REAL's)";
    consider(
        prop, ref, entries[ref].foot, rd.grid.sim_smooth_N,
        [&, ref, which, simv = simv](const std::vector<double>& s, const std::vector<double>& m, const std::string& l) {
          JointEntry e = simulated_test(entries[ref], rd, entries[ref].foot, s, m, l);
          stated_field(e, which) = simv;
          return e;
        },
        [&, which](std::size_t a, const EffectContext& ctx, const BaseFn& sim) {
          if (effect_model(hyp[a]->effect).condition == which) return rd.grid.sim_smooth_N;
          return predict(*hyp[a], label, ctx, rd.grid.z_m, sim);
        });
  }
  return best;
}

}  // namespace terrafit::diagnosis::detail
