// Stage noise: the first-pass noise of D, the test conditions, SIM as a function of depth and its share of the
// noise (docs/diagnosis.md 1.3, 2 "Effective variance"); stage refine_noise: the final noise from the best
// candidate's residual or the replicates (docs/diagnosis.md 1.3, 1.5, 2 "Noise refinement").
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "diagnosis/pipeline.h"

namespace terrafit::diagnosis::pipeline {

using text::fmt;

namespace {

// Prior of the between-preparation level spread (SD of a bed's level factor) and its weight in degrees of
// freedom (docs/diagnosis.md 1.5): empirical, the centre of 1.5-6.5 % measured on the DEM and LIGGGHTS nulls.
constexpr double kPreparationPriorDof = 1.0;  // [-]

}  // namespace

void update_sim_sd(Pipeline& s) {
  const std::size_t n = s.d.grid.size();
  s.pb.sim_sd_grid.resize(n);
  for (std::size_t i = 0; i < n; ++i)
    s.pb.sim_sd_grid[i] = std::sqrt(s.pb.sim_share[i]) * s.d.noise.sigma_N[i];
}

void stage_noise(Pipeline& s) {
  const DiagnoseOptions& options = s.options;
  const geometry::Foot& foot = s.foot;
  const Curve& sim = s.sim;
  const Curve& real = s.real;
  const ReplicateCurves& replicates = s.replicates;
  Diagnosis& d = s.d;
  const std::size_t n = s.d.grid.size();
  std::vector<double>& known = s.known;
  ReplicateDeviations& rep_real = s.rep_real;
  ReplicateDeviations& rep_sim = s.rep_sim;
  Conditions& conditions = s.conditions;
  EffectContext& ctx = s.ctx;
  Problem& pb = s.pb;
  if (!d.grid.real_sd_N.empty() || !d.grid.sim_sd_N.empty()) {
    known.assign(n, 0.0);
    for (std::size_t i = 0; i < n; ++i) {
      const double a = d.grid.real_sd_N.empty() ? 0.0 : d.grid.real_sd_N[i];
      const double b = d.grid.sim_sd_N.empty() ? 0.0 : d.grid.sim_sd_N[i];
      known[i] = std::hypot(a, b);
    }
  }
  // Replicate deviations of each curve on the grid (pure noise; used by the noise refinement below).
  rep_real = replicate_deviations(replicates.real, d.grid.z_m);
  rep_sim = replicate_deviations(replicates.sim, d.grid.z_m);
  // First noise estimate from the high-passed difference; refined below from the best candidate's residual.
  d.noise = estimate_noise(d.difference_N, known);
  // Test conditions: REAL's from the options, else from its metadata; SIM's from its metadata (NaN = unknown).
  s.meta = options.use_curve_metadata;
  const bool meta = s.meta;
  auto from_meta = [&](double given, double in_real, const char* what, double unit, const char* unit_name) {
    if (std::isnan(given) && meta && in_real > 0) {
      d.warnings.push_back(std::string(what) + " taken from REAL's metadata: " + fmt(in_real * unit) + " " +
                           unit_name);
      return in_real;
    }
    return given;
  };
  auto sim_meta = [&](double v) { return meta && v > 0 ? v : std::numeric_limits<double>::quiet_NaN(); };
  d.speed_m_per_s = from_meta(options.speed_m_per_s, real.meta.speed_m_per_s, "speed", 1.0, "m/s");
  d.bed_depth_m = from_meta(options.bed_depth_m, real.meta.bed_depth_m, "bed depth", 1e3, "mm");
  d.container_width_m =
      from_meta(options.container_width_m, real.meta.container_width_m, "container width", 1e3, "mm");
  d.sim_speed_m_per_s = sim_meta(sim.meta.speed_m_per_s);
  // An unstated speed is measured from the time column where there is one (data, not metadata).
  if (std::isnan(d.speed_m_per_s) && std::isfinite(replicates.real_rig.speed_m_per_s)) {
    d.speed_m_per_s = replicates.real_rig.speed_m_per_s;
    d.warnings.push_back("speed measured from REAL's time column: " + fmt(d.speed_m_per_s) + " m/s");
  }
  if (std::isnan(d.sim_speed_m_per_s) && std::isfinite(replicates.sim_rig.speed_m_per_s))
    d.sim_speed_m_per_s = replicates.sim_rig.speed_m_per_s;
  d.sim_bed_depth_m = sim_meta(sim.meta.bed_depth_m);
  d.sim_container_width_m = sim_meta(sim.meta.container_width_m);
  d.bulk_density_kg_m3 =
      from_meta(options.bulk_density_kg_m3, real.meta.bulk_density_kg_m3, "bulk density", 1.0, "kg/m^3");
  d.sim_bulk_density_kg_m3 = sim_meta(sim.meta.bulk_density_kg_m3);
  conditions.speed = {d.speed_m_per_s, d.sim_speed_m_per_s};
  conditions.bed_depth = {d.bed_depth_m, d.sim_bed_depth_m};
  conditions.width = {d.container_width_m, d.sim_container_width_m};
  conditions.density = {d.bulk_density_kg_m3, d.sim_bulk_density_kg_m3};
  conditions.real_rig = &replicates.real_rig;
  conditions.sim_rig = &replicates.sim_rig;
  for (const std::string& note : replicates.real_rig.notes) d.rig_evidence.push_back("REAL: " + note);
  for (const std::string& note : replicates.sim_rig.notes) d.rig_evidence.push_back("SIM: " + note);

  // SIM as a function of depth: no force above the surface, monotone cubic on the grid, linear beyond.
  std::vector<double> zs = d.grid.z_m, fs = d.grid.sim_smooth_N;
  if (zs.front() > 1e-9 && zs.front() > 0.5 * d.grid.step_m()) {
    zs.insert(zs.begin(), 0.0);
    fs.insert(fs.begin(), 0.0);
  }
  s.sim_interp = MonotoneInterpolant(zs, fs);
  const MonotoneInterpolant& sim_interp = s.sim_interp;
  ctx = make_context(foot, d.grid.z_m, d.grid.sim_smooth_N);
  // REAL's clock (its time column, not a stated speed): what an effect in time needs.
  if (std::isfinite(replicates.real_rig.speed_m_per_s) && replicates.real_rig.speed_m_per_s > 0.0)
    ctx.time_per_depth_s_per_m = 1.0 / replicates.real_rig.speed_m_per_s;
  pb.grid = &d.grid;
  pb.noise = &d.noise;
  pb.ctx = &ctx;
  pb.sim = [&sim_interp](double z) { return z <= 0 ? 0.0 : sim_interp(z); };
  pb.n_eff = std::max(3.0, static_cast<double>(n) / d.noise.tau());
  pb.tau = d.noise.tau();
  pb.effective_variance = options.effective_variance;
  // Split of D's noise between the curves: both are records of the same kind of granular force fluctuation
  // (same white/correlated structure assumed), their levels differ; the level of each is read from its own
  // point-to-point fluctuation (or from the replicate SDs when both curves carry them).
  {
    std::vector<double> pr, ps;
    if (!d.grid.real_sd_N.empty() && !d.grid.sim_sd_N.empty()) {
      pr = d.grid.real_sd_N;
      ps = d.grid.sim_sd_N;
    } else {
      pr = local_second_difference_scale(d.grid.real_N);
      ps = local_second_difference_scale(d.grid.sim_N);
    }
    // SIM enters D smoothed: its noise variance is reduced by the smoother's factor under the noise model
    // (white share w, AR(1) rho of the first-pass estimate): r = w sum(k^2) + (1 - w) sum_jl k_j k_l rho^|j-l|,
    // k the smoother's equivalent kernel at an interior point.
    double r = 1.0;
    {
      std::vector<double> impulse(std::min<std::size_t>(n, 4 * s.sim_half_width + 1), 0.0);
      const std::size_t mid = impulse.size() / 2;
      std::vector<double> k(impulse.size());
      for (std::size_t j = 0; j < impulse.size(); ++j) {
        std::fill(impulse.begin(), impulse.end(), 0.0);
        impulse[j] = 1.0;
        k[j] = smooth_local_quadratic(impulse, s.sim_half_width)[mid];
      }
      double white = 0, corr = 0;
      for (std::size_t j = 0; j < k.size(); ++j) {
        white += k[j] * k[j];
        for (std::size_t l = 0; l < k.size(); ++l)
          corr +=
              k[j] * k[l] * std::pow(d.noise.rho, std::fabs(static_cast<double>(j) - static_cast<double>(l)));
      }
      r = std::clamp(d.noise.white_fraction * white + (1.0 - d.noise.white_fraction) * corr, 0.0, 1.0);
    }
    pb.sim_share.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      const double a = pr[i] * pr[i], b = r * ps[i] * ps[i];
      pb.sim_share[i] = a + b > 0 ? std::clamp(b / (a + b), 0.0, 1.0) : 0.5;
    }
  }
  d.sim_noise_share = pb.sim_share;
  update_sim_sd(s);
}

void stage_refine_noise(Pipeline& s) {
  Diagnosis& d = s.d;
  const std::size_t n = s.d.grid.size();
  const std::vector<double>& known = s.known;
  const ReplicateDeviations& rep_real = s.rep_real;
  const ReplicateDeviations& rep_sim = s.rep_sim;
  Problem& pb = s.pb;
  std::vector<CandidateFit>& cands = s.cands;
  // Noise refinement (feasible GLS in spirit): the residual of the best single candidate by the first AICc
  // contains the whole noise, including fluctuations correlated over longer depths than the high-pass keeps;
  // its variogram gives the level and correlation used for every decision. When `none` is best the
  // difference itself is used (any signal in it then only makes the test more conservative). Plausibility is
  // not asked here: it judges the physical reading of a candidate's parameters, not whether its residual is
  // noise, and the difference of a mismatch no plausible form explains (a 6x scale-up) is no noise estimate.
  {
    const CandidateFit* b0 = &cands[0];
    for (const auto& c : cands)
      if (c.converged && c.aicc < b0->aicc) b0 = &c;
    std::vector<double> res(n);
    for (std::size_t i = 0; i < n; ++i) res[i] = d.grid.real_N[i] - b0->fitted_N[i];
    const double tau_old = d.noise.tau();
    NoiseModel refined = estimate_noise(res, known, /*high_pass=*/false);
    refined.method += " of the residual of '" + b0->id + "'";
    // That residual's noise is b0's effective variance; the noise of D (`none`) follows by the same ratio,
    // and so does every candidate's effective variance.
    std::vector<double> ratio(n);
    for (std::size_t i = 0; i < n; ++i) ratio[i] = refined.sigma_N[i] / b0->sd_N[i];
    for (std::size_t i = 0; i < n; ++i) refined.sigma_N[i] = d.noise.sigma_N[i] * ratio[i];
    // Replicates: their deviations from each curve's mean are pure bed-to-bed noise, with no signal or model
    // misfit in them. The SD of REAL - SIM is sqrt(SE_real^2 + SE_sim^2) (SE = replicate SD / sqrt(n_rep));
    // without SIM replicates SIM's part is its share of the estimate above. White share and rho come from
    // the pooled variogram of the replicate deviations.
    if (rep_real.usable()) {
      std::vector<double> sig(n);
      for (std::size_t i = 0; i < n; ++i) {
        const double a = rep_real.se_N[i];
        const double b = rep_sim.usable() ? rep_sim.se_N[i] : std::sqrt(pb.sim_share[i]) * refined.sigma_N[i];
        sig[i] = std::hypot(a, b);
      }
      std::vector<const ReplicateDeviations*> devs{&rep_real};
      if (rep_sim.usable()) devs.push_back(&rep_sim);
      NoiseModel rn = replicate_noise(devs, sig);
      if (!rep_sim.usable())
        rn.method += "; SIM's part from its share of the residual variogram (SIM has no replicates)";
      for (std::size_t i = 0; i < n; ++i) ratio[i] = rn.sigma_N[i] / d.noise.sigma_N[i];
      refined = rn;
      pb.known_level = true;
    } else if (!d.grid.real_sd_N.empty()) {
      // Mean +- SD curves without their runs (the paper's form: five repeats as mean +- SD): the level is the
      // stated SD of the mean (SD / sqrt(n), n from `# n_replicates`, else 1: conservative), SIM's part its own
      // SD of the mean when it has one, else its share of the residual's estimate; the correlation is the
      // residual's (the only estimate without the runs; misfit in it makes it conservative). Measured on
      // every DEM-made and LIGGGHTS suite turned into mean +- SD files: top-1 35.7-56.2 % with the level
      // profiled out, 75.0-93.8 % with it known, 0 false alarms (docs/diagnosis.md, decision 28).
      std::vector<double> sig(n);
      for (std::size_t i = 0; i < n; ++i) {
        const double a = d.grid.real_sd_N[i];
        const double b =
            !d.grid.sim_sd_N.empty() ? d.grid.sim_sd_N[i] : std::sqrt(pb.sim_share[i]) * refined.sigma_N[i];
        sig[i] = std::max(std::hypot(a, b), 1e-12);
      }
      sig = smoothed_sd_profile(sig);  // an SD from a few runs has few degrees of freedom
      for (std::size_t i = 0; i < n; ++i) ratio[i] = sig[i] / d.noise.sigma_N[i];
      refined.sigma_N = sig;
      refined.from_replicates = true;
      refined.method = "stated SD of each mean curve; correlation from the residual of '" + b0->id + "'";
      pb.known_level = true;
    }
    for (auto& c : cands)
      for (std::size_t i = 0; i < n; ++i) c.sd_N[i] *= ratio[i];
    // A recording of one bed against replicated beds: that bed's own level and surface datum are a draw
    // from the spread the replicates show, correlated over the whole curve, which no within-curve noise
    // estimate sees (docs/diagnosis.md 1.5). Both replicated: their SEs carry it; neither: the prior alone,
    // below, when SIM is a bed too. An unreplicated SIM is otherwise the model under test (an analytic curve
    // has no preparation; its level is what the comparison questions): no term for it.
    const ReplicateDeviations* spread = nullptr;
    if (rep_sim.usable() && !rep_real.usable() && d.grid.real_sd_N.empty()) spread = &rep_sim;
    // One bed against one bed: nothing in the data measures the two preparations' level spread, so the prior
    // stands alone, as a known variance (itself a measurement over many beds: run means of one preparation
    // differ by 1.5-6.5 % on terrafit's DEM and the LIGGGHTS nulls, and the 288 bed-vs-bed nulls of the four
    // random draws differ in level by 6.2 % RMS, 4.4 % per bed; docs/diagnosis.md 1.5). SIM counts as a bed
    // when it is a simulation run or a measurement (CurveMetadata::from_prepared_bed); a model's curve, or one
    // of unknown provenance, is the model under test and gets no term.
    if (s.sim.meta.from_prepared_bed() && !rep_real.usable() && !rep_sim.usable() && d.grid.real_sd_N.empty() &&
        d.grid.sim_sd_N.empty() && known.empty()) {
      pb.prep_level_var = 2.0 * kPreparationLevelSd * kPreparationLevelSd;
      pb.prep_level_dof = std::numeric_limits<double>::infinity();
      refined.prep_level_sd = std::sqrt(pb.prep_level_var);
      refined.method += "; two single beds: between-preparation level SD " + fmt(100 * refined.prep_level_sd, 2) +
                        " % of their difference (the prior; no replicates to measure it)";
    }
    if (spread) {
      // The level's variance from R - 1 degrees of freedom, pooled with one degree of freedom of prior
      // knowledge: run means of one preparation differ by 1.5-6.5 % (SD) on terrafit's DEM and the LIGGGHTS
      // null pairs, kPreparationLevelSd = 4 % their centre (an empirical value, from data other than the
      // measured plate trials it is checked on; docs/diagnosis.md 1.5). The datum has no such prior.
      const double nu = static_cast<double>(spread->replicates - 1);
      pb.prep_level_var =
          (nu * spread->level_var + kPreparationPriorDof * kPreparationLevelSd * kPreparationLevelSd) /
          (nu + kPreparationPriorDof);
      pb.prep_level_dof = nu + kPreparationPriorDof;
      pb.prep_datum_var = spread->datum_var_m2;
      pb.prep_datum_dof = nu;
      refined.prep_level_sd = std::sqrt(pb.prep_level_var);
      refined.prep_datum_sd_m = std::sqrt(spread->datum_var_m2);
      refined.method += "; " + std::string(spread == &rep_sim ? "REAL" : "SIM") +
                        "'s single bed: between-preparation level SD " + fmt(100 * refined.prep_level_sd, 2) +
                        " % and datum SD " + fmt(1e3 * refined.prep_datum_sd_m, 2) + " mm from " +
                        (spread == &rep_sim ? "SIM" : "REAL") + "'s " + std::to_string(spread->replicates) +
                        " replicates";
    }
    d.noise = refined;
    update_sim_sd(s);
    pb.n_eff = std::max(3.0, static_cast<double>(n) / d.noise.tau());
    pb.tau = d.noise.tau();
    const double inflate = std::sqrt(d.noise.tau() / tau_old);
    for (auto& c : cands) {
      c.rss_std = criterion_rss(pb, c.fitted_N, c.sd_N);
      c.chi2_per_dof =
          c.rss_std / static_cast<double>(std::max<std::size_t>(1, n - static_cast<std::size_t>(c.k)));
    }
    // With sigma known from replicates, misfit of every form shows as chi^2/dof > 1 of even the best one
    // (overdispersion against the noise). Comparing forms by chi^2 would then overstate their differences
    // by that factor: the quasi-likelihood criterion QAIC = chi^2 / (tau c-hat) + 2k with c-hat the chi^2/dof
    // of the best-fitting (most general) candidate, at least 1 (Burnham & Anderson 2002, 6.2).
    if (pb.known_level) {
      double c_hat = std::numeric_limits<double>::infinity();
      for (const auto& c : cands)
        if (c.converged) c_hat = std::min(c_hat, c.chi2_per_dof);
      pb.c_hat = std::isfinite(c_hat) ? std::max(1.0, c_hat) : 1.0;
    }
    for (auto& c : cands) {
      c.aicc = criterion(pb, c.rss_std, n, c.k);
      for (auto& q : c.parameters) {
        q.stderr_ *= inflate;
        q.ci95_low = q.value - 1.96 * q.stderr_;
        q.ci95_high = q.value + 1.96 * q.stderr_;
      }
    }
  }
  keep_better_forms(cands);  // full or sub-form of each candidate, by the final criterion
}

}  // namespace terrafit::diagnosis::pipeline
