// diagnose_joint(): every effect fitted to several test conditions at once, its parameters shared as the
// physics shares them (EffectModel::scaling). Method: docs/diagnosis.md, "Joint diagnosis".
#include "terrafit/diagnosis/joint.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <memory>
#include <numeric>

#include "diagnosis/joint_design.h"
#include "diagnosis/pipeline.h"
#include "terrafit/diagnosis/effect_model.h"
#include "terrafit/error.h"
#include "terrafit/geometry/foot_json.h"

namespace terrafit::diagnosis {

using calibration::Parameter;

namespace {

// The per-entry state the joint fit reads: the single-pair pipeline after its last stage (grid, final noise,
// context, SIM as a function, conditions).
struct EntryState {
  DiagnoseOptions options;
  // The single-pair pipeline; shared with the design's reruns, which reuse the entries' own (it holds
  // references to the entry's curves and to `options` above, which outlive those reruns).
  std::shared_ptr<pipeline::Pipeline> s;
  std::string label;
  std::vector<double> sd;  // the fit's weights: sigma sqrt(tau c_hat) on the grid [N]
  double rms_sim = 0.0;    // RMS(SIM_smooth) [N]
  // The bed level this entry's curves carry (a nuisance parameter of every fit): -1 none; else the index of a
  // level shared with the other entries pressed into the same beds (JointEntry::bed), or of its own.
  long level = -1;
  // The entry's Problem for the criterion: its own, or with its level term removed when a shared level
  // (profiled in the fit, penalised once per group) stands for it.
  pipeline::Problem pb;
};

// A bed level nuisance eps: M -> (1 + eps) M for its entries, prior eps ~ N(0, var) (t with dof when finite).
struct Level {
  std::vector<std::size_t> entries;
  double var = 0.0, dof = std::numeric_limits<double>::infinity();
  bool shared = false;  // several entries: profiled in the fit and penalised in the criterion here
};

// One global parameter of a joint form: internal units of its group's reference entry.
struct Global {
  std::size_t spec = 0;           // index in the effect's parameters()
  std::size_t ref = 0;            // reference entry
  std::vector<std::size_t> members;
  SharedOver shared = SharedOver::kCondition;
  std::string group;              // label of what it is shared over
  double lo = 0.0, hi = 1.0;      // internal (ref) bounds
  std::vector<double> starts;
};

struct JointForm {
  Effect effect = Effect::kNone;
  // Per entry: the effect acts there (applies to its foot, its recordings allow it); elsewhere the correction
  // is the identity (variable-area on a flat foot) and the entry adds no parameter.
  std::vector<bool> active;
  std::vector<std::vector<ParameterSpec>> specs;  // per entry
  std::vector<std::vector<bool>> held;            // per entry, per spec: held at held_value
  std::vector<std::vector<double>> held_value;    // internal
  std::vector<Global> globals;
  std::vector<std::vector<long>> slot;            // per entry, per spec: global index, -1 = held
};

// "the circular foot (r 30 mm)": the geometry a foot parameter is shared over.
std::string foot_label(const geometry::Foot& f) {
  auto mm = [](double v) { return text::fmt(v * 1e3, 3) + " mm"; };
  std::string dims;
  switch (f.shape) {
    case geometry::FootShape::kCircular:
      dims = "r " + mm(f.radius_m);
      break;
    case geometry::FootShape::kRectangular:
      dims = mm(f.length_m) + " x " + mm(f.width_m);
      break;
    case geometry::FootShape::kHemispherical:
      dims = "R " + mm(f.radius_m) + ", h " + mm(f.thickness_m);
      break;
    case geometry::FootShape::kSemicylindrical:
      dims = "R " + mm(f.radius_m) + ", L " + mm(f.length_m);
      break;
  }
  return "the " + f.name() + " foot (" + dims + ")";
}

SharedOver shared_over(const EffectModel& m, const std::string& name) {
  for (const auto& s : m.scaling)
    if (name == s.parameter) return s.shared;
  return SharedOver::kCondition;  // not declared: free per condition
}

// The key and label of what parameter `name` of entry i is shared over.
std::pair<std::string, std::string> share_key(SharedOver how, const JointEntry& e, std::size_t i,
                                              const std::string& label) {
  switch (how) {
    case SharedOver::kMaterial:
      return {"material:" + e.material, e.material.empty() ? "the material" : e.material};
    case SharedOver::kRig:
      return {"rig:" + e.rig, e.rig.empty() ? "the rig" : e.rig};
    case SharedOver::kPreparation:  // the preparation protocol: one for every entry unless labelled
      return {"preparation:" + e.preparation, e.preparation.empty() ? "the bed preparation" : e.preparation};
    case SharedOver::kFoot:  // the foot's geometry, whatever the sand
      return {"foot:" + geometry::foot_to_json(e.foot).dump(), foot_label(e.foot)};
    case SharedOver::kCondition:
      break;
  }
  return {"entry:" + std::to_string(i), label};
}

// Whether effect e acts under entry i: it applies to the foot, the recordings allow it, and the stated condition
// it is a difference in (EffectModel::condition) is not known to be the same on both sides -- REAL pressed at
// SIM's speed has no rate effect to show, whatever the law (docs/diagnosis.md, "Joint diagnosis").
bool acts_on(Effect e, const JointEntry& entry, const EntryState& s) {
  return applies_to(e, entry.foot) && available(e, s.s->ctx) &&
         !same_condition(effect_model(e).condition, s.s->conditions);
}

double phys(const ParameterSpec& s, double internal) { return s.offset + s.scale * internal; }
double internal_of(const ParameterSpec& s, double physical) { return (physical - s.offset) / s.scale; }

// The joint form of effect `e` with the per-entry `held` rule (sub-form or further form).
JointForm make_form(Effect e, const std::vector<JointEntry>& entries, const std::vector<EntryState>& st,
                    const std::function<bool(const ParameterSpec&, double*)>& held_rule) {
  const EffectModel& m = effect_model(e);
  JointForm f;
  f.effect = e;
  const std::size_t N = entries.size();
  std::map<std::string, std::size_t> index;  // key -> global
  f.specs.resize(N);
  f.held.resize(N);
  f.held_value.resize(N);
  f.slot.resize(N);
  for (std::size_t i = 0; i < N; ++i) {
    f.active.push_back(acts_on(e, entries[i], st[i]));
    if (!f.active[i]) continue;
    f.specs[i] = parameters(e, st[i].s->ctx);
    for (std::size_t j = 0; j < f.specs[i].size(); ++j) {
      double v = 0.0;
      const bool h = held_rule(f.specs[i][j], &v);
      f.held[i].push_back(h);
      f.held_value[i].push_back(v);
      if (h) {
        f.slot[i].push_back(-1);
        continue;
      }
      const SharedOver how = shared_over(m, f.specs[i][j].name);
      const auto [key, group] = share_key(how, entries[i], i, st[i].label);
      const std::string k = f.specs[i][j].name + "@" + key;
      auto it = index.find(k);
      if (it == index.end()) {
        Global g;
        g.spec = j;
        g.ref = i;
        g.shared = how;
        g.group = group;
        it = index.emplace(k, f.globals.size()).first;
        f.globals.push_back(g);
      }
      f.globals[it->second].members.push_back(i);
      f.slot[i].push_back(static_cast<long>(it->second));
    }
  }
  // Bounds: the intersection of the members' physical bounds (a shared value must be allowed everywhere),
  // the reference entry's own when they do not overlap; starts: the reference entry's.
  for (Global& g : f.globals) {
    const ParameterSpec& r = f.specs[g.ref][g.spec];
    double plo = -INFINITY, phi = INFINITY;
    for (std::size_t i : g.members) {
      const ParameterSpec& s = f.specs[i][g.spec];
      const double a = phys(s, s.lo), b = phys(s, s.hi);
      plo = std::max(plo, std::min(a, b));
      phi = std::min(phi, std::max(a, b));
    }
    double lo = internal_of(r, plo), hi = internal_of(r, phi);
    if (lo > hi) std::swap(lo, hi);
    if (!(lo <= hi) || !std::isfinite(lo) || !std::isfinite(hi)) {
      lo = r.lo;
      hi = r.hi;
    }
    g.lo = lo;
    g.hi = hi;
    for (double v : r.starts) g.starts.push_back(std::clamp(v, lo, hi));
    if (g.starts.empty()) g.starts.push_back(0.5 * (lo + hi));
  }
  return f;
}

// Entry i's internal parameters from the global vector theta.
void entry_params(const JointForm& f, std::size_t i, const double* theta, std::vector<double>& p) {
  const auto& sp = f.specs[i];
  p.resize(sp.size());
  for (std::size_t j = 0; j < sp.size(); ++j) {
    const long g = f.slot[i][j];
    if (g < 0) {
      p[j] = f.held_value[i][j];
    } else {
      const Global& G = f.globals[static_cast<std::size_t>(g)];
      p[j] = internal_of(sp[j], phys(f.specs[G.ref][G.spec], theta[g]));
    }
  }
}

std::vector<double> entry_curve(const JointForm& f, std::size_t i, const EntryState& e, const double* theta) {
  std::vector<double> p;
  entry_params(f, i, theta, p);
  const auto& z = e.s->d.grid.z_m;
  std::vector<double> out(z.size());
  for (std::size_t k = 0; k < z.size(); ++k) {
    out[k] = f.effect == Effect::kNone || !f.active[i] ? e.s->pb.sim(z[k])
                                                       : apply(f.effect, e.s->ctx, p.data(), z[k], e.s->pb.sim);
    if (!std::isfinite(out[k])) out[k] = 0.0;
  }
  return out;
}

double weighted_rss(const EntryState& e, const std::vector<double>& f) {
  double r = 0;
  const auto& y = e.s->d.grid.real_N;
  for (std::size_t k = 0; k < f.size(); ++k) {
    const double w = (y[k] - f[k]) / e.sd[k];
    r += w * w;
  }
  return r;
}

// Multi-start: for every combination of the starts of the parameters shared by several entries, each entry's
// own parameters take their best combination (they change that entry's curve only).
std::vector<double> best_start(const JointForm& f, const std::vector<EntryState>& st) {
  std::vector<double> theta(f.globals.size());
  for (std::size_t g = 0; g < theta.size(); ++g) theta[g] = f.globals[g].starts.front();
  std::vector<std::size_t> shared, local;
  for (std::size_t g = 0; g < f.globals.size(); ++g) (f.globals[g].members.size() > 1 ? shared : local).push_back(g);
  auto product = [&](const std::vector<std::size_t>& which, const std::function<double()>& score) {
    std::vector<std::size_t> idx(which.size(), 0);
    double best = INFINITY;
    std::vector<double> arg;
    for (;;) {
      for (std::size_t u = 0; u < which.size(); ++u) theta[which[u]] = f.globals[which[u]].starts[idx[u]];
      const double r = score();
      if (r < best) {
        best = r;
        arg.clear();
        for (std::size_t g : which) arg.push_back(theta[g]);
      }
      std::size_t u = 0;
      while (u < idx.size() && ++idx[u] == f.globals[which[u]].starts.size()) idx[u++] = 0;
      if (u == idx.size()) break;
    }
    for (std::size_t u = 0; u < which.size() && !arg.empty(); ++u) theta[which[u]] = arg[u];
    return best;
  };
  auto choose_locals = [&]() {
    double total = 0;
    for (std::size_t i = 0; i < st.size(); ++i) {
      std::vector<std::size_t> mine;
      for (std::size_t g : local)
        if (f.globals[g].members.front() == i) mine.push_back(g);
      total += product(mine, [&] { return weighted_rss(st[i], entry_curve(f, i, st[i], theta.data())); });
    }
    return total;
  };
  product(shared, choose_locals);
  choose_locals();
  return theta;
}

struct JointFit {
  std::vector<double> theta;
  std::vector<double> eps;  // per Level: its fitted value
  calibration::FitResult fit;
  bool ok = false;
  std::string message;
};

// The fit: one weighted least-squares problem over every entry's grid points. An entry whose noise model carries
// a preparation level term (docs/diagnosis.md 1.5: one bed against another, or a few replicates) gets that
// level eps_e as a nuisance parameter, M_e -> (1 + eps_e) M_e, with its prior as one pseudo-observation
// eps_e ~ 0 +- sqrt(v) (normal for a known variance; the Student-t prior by one reweighting, weight
// (nu + 1) / (nu v + eps^2)): the shared parameters' estimates and covariance then carry the uncertainty of
// the beds' levels instead of ignoring it. The criterion re-profiles eps itself (criterion_rss).
JointFit fit_form(const JointForm& f, const std::vector<EntryState>& st, const std::vector<Level>& levels,
                  std::vector<double> start, int max_iterations) {
  JointFit out;
  out.theta = start;
  out.eps.assign(levels.size(), 0.0);
  bool shared = false;
  for (const Level& l : levels) shared = shared || l.shared;
  if (f.globals.empty() && !shared) {  // nothing to fit: none's own levels are profiled by the criterion
    out.ok = true;
    return out;
  }
  const std::size_t G = f.globals.size();
  std::vector<long> level(st.size(), -1);  // entry -> index of its eps among the fit's parameters
  for (std::size_t i = 0; i < st.size(); ++i)
    if (st[i].level >= 0) level[i] = static_cast<long>(G) + st[i].level;
  const std::size_t P = G + levels.size();
  calibration::DataSet data;
  std::vector<std::pair<std::size_t, std::size_t>> where;  // data point -> (entry, grid index)
  for (std::size_t i = 0; i < st.size(); ++i)
    for (std::size_t k = 0; k < st[i].s->d.grid.size(); ++k) {
      data.x.push_back(static_cast<double>(where.size()));
      data.y.push_back(st[i].s->d.grid.real_N[k]);
      data.sigma.push_back(st[i].sd[k]);
      where.emplace_back(i, k);
    }
  const std::size_t n_points = where.size();
  // The prior's SD on the fit's scale (data weighted by 1 / (sigma^2 tau c_hat)): sqrt(v c_hat) for a known
  // variance, sqrt((nu v + eps^2) c_hat / (nu + 1)) for the t prior at eps (c_hat of the level's first entry).
  auto prior_sd = [&](std::size_t u, double eps) {
    const pipeline::Problem& pb = st[levels[u].entries.front()].s->pb;
    const double c = pb.known_level ? std::max(pb.c_hat, 1.0) : 1.0, v = levels[u].var, nu = levels[u].dof;
    return std::sqrt(std::isfinite(nu) ? (nu * v + eps * eps) * c / (nu + 1.0) : v * c);
  };
  for (std::size_t u = 0; u < levels.size(); ++u) {
    data.x.push_back(static_cast<double>(n_points + u));
    data.y.push_back(0.0);
    data.sigma.push_back(prior_sd(u, 0.0));
  }
  auto effect_value = [&](std::size_t i, double z, std::vector<double>& p) {
    const EntryState& e = st[i];
    return f.active[i] ? apply(f.effect, e.s->ctx, p.data(), z, e.s->pb.sim) : e.s->pb.sim(z);
  };
  calibration::ModelValue value = [&](double x, int, const double* theta) {
    const std::size_t idx = static_cast<std::size_t>(x);
    if (idx >= n_points) return theta[G + (idx - n_points)];
    const auto [i, k] = where[idx];
    thread_local std::vector<double> p;
    entry_params(f, i, theta, p);
    const double m = effect_value(i, st[i].s->d.grid.z_m[k], p);
    return level[i] >= 0 ? (1.0 + theta[level[i]]) * m : m;
  };
  // d value / d theta: only the parameters of the point's own entry act on it (central differences on the
  // entry's internal parameter, chained through theta's change of units).
  calibration::ModelGradient gradient = [&](double x, int, const double* theta, double* d) {
    std::fill(d, d + P, 0.0);
    const std::size_t idx = static_cast<std::size_t>(x);
    if (idx >= n_points) {
      d[G + (idx - n_points)] = 1.0;
      return;
    }
    const auto [i, k] = where[idx];
    const EntryState& e = st[i];
    thread_local std::vector<double> p;
    entry_params(f, i, theta, p);
    const double z = e.s->d.grid.z_m[k];
    const double gain = level[i] >= 0 ? 1.0 + theta[level[i]] : 1.0;
    if (level[i] >= 0) d[level[i]] = effect_value(i, z, p);
    if (!f.active[i]) return;
    for (std::size_t j = 0; j < p.size(); ++j) {
      const long g = f.slot[i][j];
      if (g < 0) continue;
      const double p0 = p[j], h = 1e-6 * std::max(1.0, std::fabs(p0));
      p[j] = p0 + h;
      const double up = apply(f.effect, e.s->ctx, p.data(), z, e.s->pb.sim);
      p[j] = p0 - h;
      const double dn = apply(f.effect, e.s->ctx, p.data(), z, e.s->pb.sim);
      p[j] = p0;
      const Global& Gl = f.globals[static_cast<std::size_t>(g)];
      d[g] += gain * (up - dn) / (2 * h) * f.specs[Gl.ref][Gl.spec].scale / f.specs[i][j].scale;
    }
  };
  std::vector<Parameter> params;
  for (std::size_t g = 0; g < G; ++g) {
    Parameter q;
    q.name = f.specs[f.globals[g].ref][f.globals[g].spec].name + "@" + f.globals[g].group;
    q.value = std::clamp(start[g], f.globals[g].lo, f.globals[g].hi);
    q.min = f.globals[g].lo;
    q.max = f.globals[g].hi;
    q.unit = "internal";
    params.push_back(q);
  }
  for (const Level& l : levels) {
    Parameter q;
    q.name = "level@" + st[l.entries.front()].label;
    q.value = 0.0;
    q.min = -0.9;  // a bed cannot resist 10x less or more than another of its preparation
    q.max = 9.0;
    q.unit = "-";
    params.push_back(q);
  }
  const calibration::FitOptions fo = pipeline::fit_options(max_iterations);
  const std::string name = "joint " + std::string(to_string(f.effect));
  try {
    out.fit = calibration::fit_generic(name, params, data, value, gradient, fo);
    // The t prior's weight at the fitted levels, once (iteratively reweighted least squares).
    bool reweight = false;
    for (std::size_t u = 0; u < levels.size(); ++u) {
      reweight = reweight || std::isfinite(levels[u].dof);
      data.sigma[n_points + u] = prior_sd(u, out.fit.parameters[G + u].value);
    }
    if (reweight) {
      for (std::size_t j = 0; j < P; ++j) params[j].value = std::clamp(out.fit.parameters[j].value, params[j].min, params[j].max);
      out.fit = calibration::fit_generic(name, params, data, value, gradient, fo);
    }
    for (std::size_t g = 0; g < G; ++g) out.theta[g] = out.fit.parameters[g].value;
    for (std::size_t u = 0; u < levels.size(); ++u) out.eps[u] = out.fit.parameters[G + u].value;
    out.ok = true;
  } catch (const std::exception& e) {
    out.message = e.what();
  }
  return out;
}

// -2 ln L of entry i's curve f on its own noise model (pipeline::criterion with no parameter), with the
// preparation term when the single-pair diagnosis models one.
double entry_loglik(const EntryState& e, const std::vector<double>& f) {
  return pipeline::criterion(e.pb, pipeline::criterion_rss(e.pb, f, e.s->d.noise.sigma_N), f.size(), 0);
}

// Sum of the entries' -2 ln L: each entry's curve f with its shared bed level applied, plus each shared level's
// prior -2 ln p(eps) = eps^2 / var (own levels are profiled inside criterion_rss).
double joint_loglik(const std::vector<EntryState>& st, const std::vector<Level>& levels,
                    const std::vector<std::vector<double>>& f, const std::vector<double>& eps) {
  double c = 0;
  for (std::size_t i = 0; i < st.size(); ++i) {
    const long l = st[i].level;
    if (l >= 0 && levels[static_cast<std::size_t>(l)].shared) {
      std::vector<double> g = f[i];
      for (double& v : g) v *= 1.0 + eps[static_cast<std::size_t>(l)];
      c += entry_loglik(st[i], g);
    } else {
      c += entry_loglik(st[i], f[i]);
    }
  }
  for (std::size_t u = 0; u < levels.size(); ++u)
    if (levels[u].shared) c += eps[u] * eps[u] / levels[u].var;
  return c;
}

double joint_criterion(const std::vector<EntryState>& st, double loglik, int k) {
  double c = loglik, n_eff = 0;
  bool estimated = false;
  for (const auto& e : st) {
    n_eff += e.pb.n_eff;
    estimated = estimated || !e.pb.known_level;
  }
  c += 2.0 * k;
  // AICc's small-sample term (Hurvich & Tsai 1989) on the summed effective sample size, when any entry's
  // noise level is estimated from its own residual.
  if (estimated) c += n_eff - k - 1 > 0 ? 2.0 * k * (k + 1) / (n_eff - k - 1) : 2.0 * k * (k + 1);
  return c;
}

JointCandidate evaluate(const JointForm& f, std::vector<EntryState>& st, const std::vector<Level>& levels, const DiagnoseOptions& o) {
  JointCandidate c;
  c.effect = f.effect;
  c.id = std::string(to_string(f.effect));
  JointFit jf = fit_form(f, st, levels, best_start(f, st), o.max_iterations);
  if (jf.ok && !f.globals.empty() && jf.fit.statistics.termination == calibration::Termination::kIterationLimit) {
    JointFit again = fit_form(f, st, levels, jf.theta, o.max_iterations);
    if (again.ok) jf = std::move(again);
  }
  c.converged = jf.ok && (f.globals.empty() || jf.fit.statistics.converged);
  if (!jf.ok) c.notes.push_back("fit failed: " + jf.message);
  c.k = static_cast<int>(f.globals.size());
  for (std::size_t i = 0; i < st.size(); ++i) {
    c.fitted_N.push_back(entry_curve(f, i, st[i], jf.theta.data()));
    const auto& g = st[i].s->d.grid;
    std::vector<double> res(g.size()), expl(g.size());
    for (std::size_t k = 0; k < g.size(); ++k) {
      res[k] = g.real_N[k] - c.fitted_N[i][k];
      expl[k] = c.fitted_N[i][k] - g.sim_smooth_N[k];
    }
    c.rmse_N.push_back(pipeline::rms(res));
    c.explained_rms_N.push_back(pipeline::rms(expl));
  }
  c.loglik = joint_loglik(st, levels, c.fitted_N, jf.eps);
  c.criterion = joint_criterion(st, c.loglik, c.k);
  // Shared parameters in physical units, SEs from the joint covariance (weights already carry tau).
  for (std::size_t g = 0; g < f.globals.size(); ++g) {
    const Global& G = f.globals[g];
    const ParameterSpec& r = f.specs[G.ref][G.spec];
    JointParameter p;
    p.name = r.name;
    p.unit = r.unit;
    p.shared_over = to_string(G.shared);
    p.group = G.group;
    for (std::size_t i : G.members) p.entries.push_back(st[i].label);
    p.value = phys(r, jf.theta[g]);
    if (jf.ok && g < jf.fit.parameters.size()) p.stderr_ = std::fabs(r.scale) * jf.fit.parameters[g].stderr_;
    p.ci95_low = p.value - 1.96 * p.stderr_;
    p.ci95_high = p.value + 1.96 * p.stderr_;
    c.parameters.push_back(p);
  }
  // Held parameters (sub-forms), once per entry.
  for (std::size_t i = 0; i < st.size(); ++i)
    for (std::size_t j = 0; j < f.specs[i].size(); ++j)
      if (f.held[i][j]) {
        JointParameter p;
        p.name = f.specs[i][j].name;
        p.unit = f.specs[i][j].unit;
        p.shared_over = "held";
        p.group = st[i].label;
        p.entries = {st[i].label};
        p.value = p.ci95_low = p.ci95_high = phys(f.specs[i][j], f.held_value[i][j]);
        p.fixed = true;
        c.parameters.push_back(p);
      }
  // Plausibility: the effect's checks under every condition, with the entry's own parameter values.
  if (f.effect != Effect::kNone) {
    const double explained = *std::max_element(c.explained_rms_N.begin(), c.explained_rms_N.end());
    for (std::size_t i = 0; i < st.size(); ++i) {
      if (!f.active[i]) continue;
      CandidateFit one;
      one.effects = {f.effect};
      one.id = c.id;
      one.converged = c.converged;
      one.explained_rms_N = explained;
      one.fitted_N = c.fitted_N[i];
      one.sd_N = st[i].s->d.noise.sigma_N;
      std::vector<double> p;
      entry_params(f, i, jf.theta.data(), p);
      for (std::size_t j = 0; j < f.specs[i].size(); ++j) {
        const ParameterSpec& s = f.specs[i][j];
        Parameter q;
        q.name = s.name;
        q.unit = s.unit;
        q.value = phys(s, p[j]);
        q.min = phys(s, s.lo);
        q.max = phys(s, s.hi);
        const long g = f.slot[i][j];
        if (g >= 0) {
          const double se = c.parameters[static_cast<std::size_t>(g)].stderr_;
          q.stderr_ = se;  // the physical value is shared, and so is its SE
          q.ci95_low = q.value - 1.96 * q.stderr_;
          q.ci95_high = q.value + 1.96 * q.stderr_;
        }
        one.parameters.push_back(q);
        one.fixed.push_back(f.held[i][j]);
      }
      pipeline::check_plausibility(one, st[i].s->ctx, st[i].s->conditions);
      if (!one.plausible) c.plausible = false;
      c.documented = c.documented || one.documented;
      c.corroborated = c.corroborated || one.corroborated;
      for (const auto& n : one.notes) c.notes.push_back(st[i].label + ": " + n);
    }
  }
  return c;
}

// The forms of effect e: full, the sub-form (sub_form parameters at their lower bound) and the further forms.
std::vector<JointForm> forms_of(Effect e, const std::vector<JointEntry>& entries,
                                const std::vector<EntryState>& st) {
  std::vector<JointForm> out;
  out.push_back(make_form(e, entries, st, [](const ParameterSpec&, double*) { return false; }));
  bool has_sub = false;
  for (const auto& specs : out.front().specs)
    for (const auto& s : specs) has_sub = has_sub || s.sub_form;
  if (has_sub)
    out.push_back(make_form(e, entries, st, [](const ParameterSpec& s, double* v) {
      *v = s.lo;
      return s.sub_form;
    }));
  for (const HeldForm& h : further_forms(e))
    out.push_back(make_form(e, entries, st, [&h](const ParameterSpec& s, double* v) {
      for (const auto& [name, value] : h.held)
        if (name == s.name) {
          *v = value;
          return true;
        }
      return false;
    }));
  return out;
}

bool visible(const JointCandidate& c, const std::vector<EntryState>& st, const DiagnoseOptions& o) {
  for (std::size_t i = 0; i < st.size(); ++i)
    if (c.explained_rms_N[i] >= o.explained_rms_ratio * st[i].s->d.noise.rms_sigma_N() &&
        c.explained_rms_N[i] >= o.min_relative_effect * st[i].rms_sim)
      return true;
  return false;
}

std::string fmt_param(const JointParameter& p) {
  return p.name + " = " + text::fmt(p.value) + (p.stderr_ > 0 ? " ± " + text::fmt(p.stderr_) : std::string()) +
         (p.unit == "-" || p.unit.empty() ? std::string() : " " + p.unit) + " (" + p.shared_over + ": " + p.group + ")";
}

struct Selection {
  std::vector<const JointCandidate*> plausible;  // converged and plausible, not none, best first
  std::vector<const JointCandidate*> group;      // those the joint data cannot tell from the best
  const JointCandidate* best = nullptr;          // the one named first
};

// The same rules as one pair's stage_select (docs/diagnosis.md, 3), on the joint criterion: ambiguity (|d| < 2,
// or < min_delta_aicc while the corrected curves differ by less than the noise under every condition), a
// candidate containing a simpler near-tie gives way to it, an instrument to its physical look-alike, a
// documented candidate named first unless the curves favour another by min_delta_aicc, a corroborated one
// first among the indistinguishable. (Blocked CV among near-ties is not computed jointly.)
Selection select(const std::vector<JointCandidate>& cands, const std::vector<EntryState>& st,
                 const std::vector<JointEntry>& entries, const DiagnoseOptions& o) {
  Selection s;
  for (const auto& c : cands)
    if (c.effect != Effect::kNone && c.converged && c.plausible) s.plausible.push_back(&c);
  if (s.plausible.empty()) return s;
  const JointCandidate* top = s.plausible.front();
  auto indistinguishable = [&](const JointCandidate* a, const JointCandidate* b) {
    const double dd = std::fabs(a->criterion - b->criterion);
    if (dd < o.ambiguity_delta_aicc) return true;
    if (dd >= o.min_delta_aicc) return false;
    for (std::size_t i = 0; i < st.size(); ++i) {
      std::vector<double> diff(a->fitted_N[i].size());
      for (std::size_t k = 0; k < diff.size(); ++k) diff[k] = a->fitted_N[i][k] - b->fitted_N[i][k];
      if (pipeline::rms(diff) >= st[i].s->d.noise.rms_sigma_N()) return false;
    }
    return true;
  };
  s.group.push_back(top);
  for (const JointCandidate* c : s.plausible)
    if (c != top && indistinguishable(c, top)) s.group.push_back(c);
  const JointCandidate* best = top;
  auto held = [](const JointCandidate* c) {
    return [c](const char* name) {
      for (const auto& p : c->parameters)
        if (p.fixed && p.name == name) return true;
      return false;
    };
  };
  for (bool changed = true; changed;) {
    changed = false;
    for (const JointCandidate* c : s.plausible)
      if (c != best && pipeline::nests({best->effect}, {c->effect}, held(c)) &&
          c->criterion - best->criterion < o.ambiguity_delta_aicc) {
        best = c;
        changed = true;
        break;
      }
  }
  if (is_instrument(best->effect)) {
    const auto alikes = look_alikes(best->effect, entries.front().foot);
    for (const JointCandidate* c : s.group)
      if (std::find(alikes.begin(), alikes.end(), c->effect) != alikes.end()) {
        best = c;
        break;
      }
  }
  if (!best->documented)
    for (const JointCandidate* c : s.plausible)
      if (c->documented && c->criterion - top->criterion < o.min_delta_aicc) {
        if (std::find(s.group.begin(), s.group.end(), c) == s.group.end()) s.group.push_back(c);
        best = c;
        break;
      }
  if (!best->corroborated)
    for (const JointCandidate* c : s.group)
      if (c->corroborated) {
        best = c;
        break;
      }
  s.best = best;
  return s;
}

// Whether the curves want a correction: the best converged candidate, plausible or not, beats none by
// min_delta_aicc and is visible (the single pair's `wanted`).
bool wanted(const std::vector<JointCandidate>& cands, const std::vector<EntryState>& st, const DiagnoseOptions& o) {
  for (const auto& c : cands)
    if (c.effect != Effect::kNone && c.converged) return c.delta_none <= -o.min_delta_aicc && visible(c, st, o);
  return false;
}

// The bed levels (docs/diagnosis.md 8, "Bed levels"): entries with the same `bed` label were pressed into the
// same beds, so the beds' random level is one for them: one shared nuisance, its prior the largest of the
// members' own (a single bed against another, or a few replicates: stage_noise) or, when both sides are
// replicated (their SEs carry the level, but not its being common to the entries), the difference of two means
// of n beds, 2 s_b^2 / n with s_b the between-preparation level SD. An entry of its own keeps its own level
// term, if its noise model has one. Sets each entry's `level` and its criterion's Problem.
std::vector<Level> bed_levels(const std::vector<JointEntry>& entries, std::vector<EntryState>& st) {
  std::vector<Level> out;
  std::map<std::string, std::vector<std::size_t>> by_bed;
  for (std::size_t i = 0; i < entries.size(); ++i)
    if (!entries[i].bed.empty()) by_bed[entries[i].bed].push_back(i);
  for (std::size_t i = 0; i < st.size(); ++i) st[i].pb = st[i].s->pb;
  for (const auto& [bed, members] : by_bed) {
    if (members.size() < 2) continue;
    Level l;
    l.entries = members;
    l.shared = true;
    for (std::size_t i : members) {
      const pipeline::Problem& pb = st[i].s->pb;
      const auto& rep = entries[i].replicates;
      const double n = static_cast<double>(std::max<std::size_t>(1, std::min(rep.sim.size(), rep.real.size())));
      const double v = pb.prep_level_var > 0 ? pb.prep_level_var
                                             : 2.0 * pipeline::kPreparationLevelSd * pipeline::kPreparationLevelSd / n;
      l.var = std::max(l.var, v);
      st[i].level = static_cast<long>(out.size());
      st[i].pb.prep_level_var = 0.0;  // the shared level stands for it
    }
    out.push_back(l);
  }
  for (std::size_t i = 0; i < st.size(); ++i)
    if (st[i].level < 0 && st[i].s->pb.prep_level_var > 0) {
      Level l;
      l.entries = {i};
      l.var = st[i].s->pb.prep_level_var;
      l.dof = st[i].s->pb.prep_level_dof;
      st[i].level = static_cast<long>(out.size());
      out.push_back(l);
    }
  return out;
}

}  // namespace

const JointCandidate* JointDiagnosis::chosen() const {
  const std::string want =
      verdict.effect == Effect::kNone || verdict.effect == Effect::kUnexplained ? "none"
                                                                                : std::string(to_string(verdict.effect));
  for (const auto& c : candidates)
    if (c.id == want) return &c;
  return nullptr;
}

namespace {

std::string join_ids(const std::vector<std::string>& ids) {
  std::string s;
  for (std::size_t u = 0; u < ids.size(); ++u) s += (u ? (u + 1 == ids.size() ? " and " : ", ") : "") + ids[u];
  return s;
}

// diagnose_joint() with or without the next-experiment design (the design reruns the diagnosis without it, on
// the entries plus a simulated test, reusing the entries' single-pair pipelines: `known`, one per leading entry).
JointDiagnosis run_joint(const std::vector<JointEntry>& entries, const DiagnoseOptions& options, bool design,
                         const std::vector<std::shared_ptr<pipeline::Pipeline>>& known = {}) {
  const auto t0 = std::chrono::steady_clock::now();
  if (entries.empty()) throw InputError("diagnose_joint: expected at least one SIM/REAL pair");
  std::string err;
  if (!options.IsValid(&err)) throw InputError("diagnose_joint: " + err);
  JointDiagnosis out;
  std::vector<EntryState> st(entries.size());
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const JointEntry& e = entries[i];
    EntryState& s = st[i];
    s.label = e.label.empty() ? "entry " + std::to_string(i + 1) : e.label;
    for (std::size_t j = 0; j < i; ++j)
      if (st[j].label == s.label) throw InputError("diagnose_joint: two entries are labelled '" + s.label + "'");
    s.options = options;
    if (!std::isnan(e.speed_m_per_s)) s.options.speed_m_per_s = e.speed_m_per_s;
    if (!std::isnan(e.bed_depth_m)) s.options.bed_depth_m = e.bed_depth_m;
    if (!std::isnan(e.container_width_m)) s.options.container_width_m = e.container_width_m;
    if (!std::isnan(e.bulk_density_kg_m3)) s.options.bulk_density_kg_m3 = e.bulk_density_kg_m3;
    if (!s.options.IsValid(&err)) throw InputError("diagnose_joint: " + s.label + ": " + err);
    if (i < known.size()) {
      s.s = known[i];
    } else {
      s.s = std::make_shared<pipeline::Pipeline>(e.sim, e.real, e.foot, s.options, e.replicates);
      pipeline::run_stages(*s.s);
    }
    const pipeline::Problem& pb = s.s->pb;
    const double w = std::sqrt(std::max(pb.tau, 1.0) * (pb.known_level ? std::max(pb.c_hat, 1.0) : 1.0));
    for (double sg : s.s->d.noise.sigma_N) s.sd.push_back(sg * w);
    s.rms_sim = pipeline::rms(s.s->d.grid.sim_smooth_N);
    out.labels.push_back(s.label);
    out.single.push_back(s.s->d);
  }
  const std::vector<Level> levels = bed_levels(entries, st);
  // none, then every effect that applies to every entry's foot and recordings.
  {
    JointForm none;
    none.effect = Effect::kNone;
    none.specs.resize(st.size());
    none.held.resize(st.size());
    none.held_value.resize(st.size());
    none.slot.resize(st.size());
    none.active.assign(st.size(), false);
    out.candidates.push_back(evaluate(none, st, levels, options));
  }
  const std::vector<Effect> effects = options.effects.empty() ? catalogue() : options.effects;
  for (Effect e : effects) {
    bool any = false;  // acts under at least one condition
    for (std::size_t i = 0; i < st.size(); ++i) any = any || acts_on(e, entries[i], st[i]);
    if (!any) continue;
    std::vector<JointCandidate> forms;
    for (const JointForm& f : forms_of(e, entries, st)) forms.push_back(evaluate(f, st, levels, options));
    // The converged, plausible form with the lower criterion (an implausible one only when every form is).
    auto rank = [](const JointCandidate& x) { return (x.converged ? 0 : 2) + (x.plausible ? 0 : 1); };
    std::size_t b = 0;
    for (std::size_t u = 1; u < forms.size(); ++u)
      if (rank(forms[u]) < rank(forms[b]) || (rank(forms[u]) == rank(forms[b]) && forms[u].criterion < forms[b].criterion))
        b = u;
    out.candidates.push_back(std::move(forms[b]));
  }
  std::stable_sort(out.candidates.begin(), out.candidates.end(),
                   [](const JointCandidate& a, const JointCandidate& b) { return a.criterion < b.criterion; });
  double c_none = 0;
  for (const auto& c : out.candidates)
    if (c.effect == Effect::kNone) c_none = c.criterion;
  const JointCandidate* none_c = nullptr;
  for (auto& c : out.candidates) {
    c.delta_none = c.criterion - c_none;
    if (c.effect == Effect::kNone) none_c = &c;
  }
  JointVerdict& v = out.verdict;
  const Selection sel = select(out.candidates, st, entries, options);
  const JointCandidate* best = sel.best;
  const bool shows = best && visible(*best, st, options);
  bool located = false;  // some condition's mismatch is located (its single-pair segmentation)
  for (const auto& d : out.single) located = located || !d.intervals.empty();
  bool accept = shows && located && best->delta_none <= -options.min_delta_aicc;
  // A documented difference is one pre-specified hypothesis: the likelihood-ratio test against none at
  // documented_alpha (2 ln LR summed over the conditions, chi^2 with the candidate's k degrees of freedom).
  if (shows && !accept && best->documented && options.documented_alpha > 0 && none_c) {
    const double lr = none_c->loglik - best->loglik;
    if (best->k > 0 && lr > 0) v.documented_p = pipeline::chi2_upper_tail(lr, best->k);
    accept = v.documented_p < options.documented_alpha;
  }
  if (!accept) {
    best = nullptr;
    v.documented_p = std::numeric_limits<double>::quiet_NaN();
  }
  std::string singles;
  bool any_single = false;
  for (std::size_t i = 0; i < out.single.size(); ++i) {
    const Effect se = out.single[i].verdict.effect;
    any_single = any_single || se != Effect::kNone;
    singles += (i ? ", " : "") + st[i].label + ": " + std::string(to_string(se));
  }
  if (best) {
    v.effect = best->effect;
    v.delta_none = best->delta_none;
    for (auto& c : out.candidates) c.delta_best = c.criterion - best->criterion;
    for (bool instrument : {false, true})  // instrument look-alikes last
      for (const JointCandidate* c : sel.group)
        if (c != best && is_instrument(c->effect) == instrument) v.ambiguous_with.push_back(c->effect);
    for (const JointCandidate* c : sel.plausible)
      if (c != best) {
        v.delta_next = best->criterion - c->criterion;
        break;
      }
    std::string params;
    for (const auto& p : best->parameters)
      if (!p.fixed) params += (params.empty() ? "" : "; ") + fmt_param(p);
    v.text = "Over " + std::to_string(st.size()) + (st.size() == 1 ? " condition" : " conditions") + " the recordings differ from the simulations by " +
             std::string(to_string(best->effect)) + " with its parameters shared as the physics shares them (" +
             params + "); criterion " + text::fmt(best->delta_none, 4) + " against none" +
             (std::isnan(v.documented_p) ? std::string(".")
                                         : ", a documented difference in the stated conditions (p = " +
                                               text::fmt(v.documented_p, 2) + ").");
    if (!v.ambiguous_with.empty()) {
      v.text += " The joint data cannot tell it from";
      for (std::size_t u = 0; u < v.ambiguous_with.size(); ++u)
        v.text += std::string(u ? "," : "") + " " + std::string(to_string(v.ambiguous_with[u]));
      v.text += ": " + separating_measurement(best->effect, v.ambiguous_with.front()) + ".";
    }
  } else if (located && (any_single || wanted(out.candidates, st, options))) {
    v.effect = Effect::kUnexplained;
    for (const auto& c : out.candidates)
      if (c.effect != Effect::kNone && c.converged) {
        v.best_candidate = c.id;
        v.delta_none = c.delta_none;
        break;
      }
    v.text = "Single pairs locate a mismatch, but no effect of the catalogue with its parameters shared over the " +
             std::to_string(st.size()) + " conditions explains it beyond the noise" +
             (v.best_candidate.empty() ? std::string() : " (best: " + v.best_candidate + ")") +
             ": the mismatch does not scale across the conditions as any one effect does.";
  } else {
    v.text = "No mismatch beyond the noise under any of the " + std::to_string(st.size()) + " conditions.";
  }
  if (design && v.effect != Effect::kNone && v.effect != Effect::kUnexplained && !v.ambiguous_with.empty()) {
    std::vector<std::shared_ptr<pipeline::Pipeline>> own;
    for (const auto& x : st) own.push_back(x.s);
    v.proposal = detail::propose_experiment(out, entries, options,
                                            [&own](const std::vector<JointEntry>& e, const DiagnoseOptions& o) {
                                              return run_joint(e, o, false, own);
                                            });
    const ExperimentProposal& p = v.proposal;
    if (!p.condition.empty()) {
      v.text += " Next test: press " + p.condition + " as well; at " + text::fmt(p.depth_m * 1e3, 3) + " mm";
      for (std::size_t u = 0; u < p.candidates.size(); ++u)
        v.text += std::string(u ? "," : "") + " " + p.candidates[u] + " predicts " + text::fmt(p.predicted_N[u], 3) +
                  " N" + (u ? " (expected difference " + text::fmt(p.expected_delta[u - 1], 2) + ")" : std::string());
      v.text += "; it separates " + join_ids(p.separates) + " from " + p.candidates.front();
      if (!p.inseparable.empty())
        v.text += ", not " + join_ids(p.inseparable) + " (alike under every condition proposed: " +
                  separating_measurement(v.effect, effect_from_string(p.inseparable.front())) + ")";
      v.text += ".";
    }
  }
  v.text += " One by one: " + singles + ".";
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace

JointDiagnosis diagnose_joint(const std::vector<JointEntry>& entries, const DiagnoseOptions& options) {
  return run_joint(entries, options, true);
}

}  // namespace terrafit::diagnosis
