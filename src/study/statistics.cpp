// The tests of the studies (docs/studies.md, "Statistics"): one-way ANOVA with its effect sizes, and Welch's
// unequal-variance t for a one-sided difference of means. Distributions from GSL.
#include <gsl/gsl_cdf.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>
#include <vector>

#include "terrafit/error.h"
#include "terrafit/study/study.h"
#include "sample.h"

namespace terrafit::study {
using detail::mean_of;
using detail::ss_of;

// F = (SS_between / (k - 1)) / (SS_within / (N - k)), p = Q_F(F; k - 1, N - k); eta^2 = SS_between / SS_total;
// omega^2 = (SS_between - (k - 1) MS_within) / (SS_total + MS_within) (Hays 1963; Olejnik & Algina 2003), the
// less biased of the two, floored at 0.
Anova one_way_anova(const std::vector<std::vector<double>>& groups) {
  if (groups.size() < 2) throw InputError("one-way ANOVA: expected at least 2 groups, found " + std::to_string(groups.size()));
  double n = 0, grand = 0, ssw = 0;
  for (const auto& g : groups) {
    if (g.size() < 2) throw InputError("one-way ANOVA: expected at least 2 values per group, found " + std::to_string(g.size()));
    n += static_cast<double>(g.size());
    grand += std::accumulate(g.begin(), g.end(), 0.0);
    ssw += ss_of(g);
  }
  grand /= n;
  double ssb = 0;
  for (const auto& g : groups) ssb += static_cast<double>(g.size()) * std::pow(mean_of(g) - grand, 2);
  Anova a;
  a.df_between = static_cast<double>(groups.size()) - 1.0;
  a.df_within = n - static_cast<double>(groups.size());
  const double msw = ssw / a.df_within, sst = ssb + ssw;
  a.F = msw > 0 ? (ssb / a.df_between) / msw : (ssb > 0 ? INFINITY : 0.0);
  a.p = std::isfinite(a.F) ? gsl_cdf_fdist_Q(a.F, a.df_between, a.df_within) : 0.0;
  a.eta2 = sst > 0 ? ssb / sst : 0.0;
  a.omega2 = sst + msw > 0 ? std::max(0.0, (ssb - a.df_between * msw) / (sst + msw)) : 0.0;
  return a;
}

// t = (mean_a - mean_b) / sqrt(s_a^2 / n_a + s_b^2 / n_b), Welch-Satterthwaite dof
// (s_a^2/n_a + s_b^2/n_b)^2 / ((s_a^2/n_a)^2/(n_a - 1) + (s_b^2/n_b)^2/(n_b - 1)) (Welch 1947); p = Q_t(t; dof)
// one-sided (a > b); the 95 % interval of the difference +- t_{0.975, dof} SE.
StudyTest welch_greater(const std::vector<double>& a, const std::vector<double>& b, const std::string& name) {
  if (a.size() < 2 || b.size() < 2)
    throw InputError("Welch t: expected at least 2 values per group, found " + std::to_string(a.size()) + " and " +
                     std::to_string(b.size()));
  const double na = static_cast<double>(a.size()), nb = static_cast<double>(b.size());
  const double va = ss_of(a) / (na - 1) / na, vb = ss_of(b) / (nb - 1) / nb;
  StudyTest t;
  t.name = name;
  t.effect = mean_of(a) - mean_of(b);
  t.effect_name = "difference [N]";
  const double se = std::sqrt(va + vb);
  if (!(se > 0)) {  // no scatter at all: the sign decides
    t.statistic = t.effect > 0 ? INFINITY : (t.effect < 0 ? -INFINITY : 0.0);
    t.dof1 = na + nb - 2;
    t.p_value = t.effect > 0 ? 0.0 : 1.0;
    t.effect_low = t.effect_high = t.effect;
    return t;
  }
  t.statistic = t.effect / se;
  t.dof1 = (va + vb) * (va + vb) / (va * va / (na - 1) + vb * vb / (nb - 1));
  t.p_value = gsl_cdf_tdist_Q(t.statistic, t.dof1);
  const double q = gsl_cdf_tdist_Pinv(0.975, t.dof1);
  t.effect_low = t.effect - q * se;
  t.effect_high = t.effect + q * se;
  return t;
}

MeanInterval mean_t_interval(const std::vector<double>& values) {
  std::vector<double> v;
  for (double a : values)
    if (std::isfinite(a)) v.push_back(a);
  MeanInterval r;
  r.n = static_cast<int>(v.size());
  if (v.empty()) return r;
  r.mean = mean_of(v);
  if (v.size() < 2) return r;
  r.sd = detail::sd_of(v);
  const double h = gsl_cdf_tdist_Pinv(0.975, static_cast<double>(v.size() - 1)) * r.sd / std::sqrt(static_cast<double>(v.size()));
  r.lo = r.mean - h;
  r.hi = r.mean + h;
  return r;
}

}  // namespace terrafit::study
