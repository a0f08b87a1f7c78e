// Error metrics and two-curve comparison (see include/terrafit/report/metrics.h).
#include "terrafit/report/metrics.h"

#include <algorithm>
#include <cmath>

#include "terrafit/error.h"

namespace terrafit::report {
namespace {

void check_lengths(const std::vector<double>& x, const std::vector<double>& o, const std::vector<double>& p) {
  if (x.size() != o.size() || x.size() != p.size())
    throw InputError("error metrics: x, observed and predicted must have the same length, got " +
                     std::to_string(x.size()) + ", " + std::to_string(o.size()) + ", " +
                     std::to_string(p.size()));
}

ErrorMetrics metrics_where(const std::vector<double>& x, const std::vector<double>& o,
                           const std::vector<double>& p, double lo, double hi, bool closed_hi) {
  ErrorMetrics m;
  double sum_e = 0, sum_ae = 0, sum_e2 = 0, sum_o = 0, max_abs_o = 0;
  double max_ae = -1.0, x_max = std::nan("");
  std::vector<double> obs;
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (!std::isfinite(x[i]) || !std::isfinite(o[i]) || !std::isfinite(p[i])) continue;
    if (x[i] < lo || x[i] > hi || (!closed_hi && x[i] == hi)) continue;
    const double e = p[i] - o[i];
    ++m.n;
    sum_e += e;
    sum_ae += std::fabs(e);
    sum_e2 += e * e;
    sum_o += o[i];
    max_abs_o = std::max(max_abs_o, std::fabs(o[i]));
    if (std::fabs(e) > max_ae) {
      max_ae = std::fabs(e);
      x_max = x[i];
    }
    obs.push_back(o[i]);
  }
  if (m.n == 0) return m;
  const double n = static_cast<double>(m.n);
  m.rmse = std::sqrt(sum_e2 / n);
  m.mae = sum_ae / n;
  m.bias = sum_e / n;
  m.max_abs_error = max_ae;
  m.x_at_max_error = x_max;
  if (max_abs_o > 0) m.nrmse = m.rmse / max_abs_o;
  if (m.n >= 2) {
    const double mean = sum_o / n;
    double ss_tot = 0;
    for (double v : obs) ss_tot += (v - mean) * (v - mean);
    if (ss_tot > 0) m.r2 = 1.0 - sum_e2 / ss_tot;
  }
  return m;
}

}  // namespace

ErrorMetrics error_metrics(const std::vector<double>& x, const std::vector<double>& observed,
                           const std::vector<double>& predicted) {
  check_lengths(x, observed, predicted);
  return metrics_where(x, observed, predicted, -std::numeric_limits<double>::infinity(),
                       std::numeric_limits<double>::infinity(), true);
}

std::vector<DepthBandMetrics> metrics_by_depth_band(const std::vector<double>& x,
                                                    const std::vector<double>& observed,
                                                    const std::vector<double>& predicted,
                                                    const std::vector<double>& edges_m) {
  check_lengths(x, observed, predicted);
  if (edges_m.size() < 2)
    throw InputError("depth bands: need at least 2 edges, got " + std::to_string(edges_m.size()));
  for (std::size_t i = 0; i + 1 < edges_m.size(); ++i)
    if (!(edges_m[i + 1] > edges_m[i]) || std::isnan(edges_m[i]))
      throw InputError("depth bands: edges must be strictly increasing, got " + std::to_string(edges_m[i]) +
                       " then " + std::to_string(edges_m[i + 1]) + " m");
  std::vector<DepthBandMetrics> out;
  for (std::size_t i = 0; i + 1 < edges_m.size(); ++i) {
    DepthBandMetrics b;
    b.low_m = edges_m[i];
    b.high_m = edges_m[i + 1];
    b.metrics = metrics_where(x, observed, predicted, b.low_m, b.high_m, i + 2 == edges_m.size());
    out.push_back(b);
  }
  return out;
}

bool CompareOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (depth_band_edges_m.size() < 2) return fail("depth_band_edges_m needs at least 2 edges");
  for (std::size_t i = 0; i + 1 < depth_band_edges_m.size(); ++i)
    if (!(depth_band_edges_m[i + 1] > depth_band_edges_m[i]))
      return fail("depth_band_edges_m must be strictly increasing");
  if (!(depth_band_edges_m.front() >= 0.0)) return fail("depth_band_edges_m must start at >= 0 m");
  if (!(ratio_floor_N >= 0.0) || !std::isfinite(ratio_floor_N))
    return fail("ratio_floor_N must be finite and >= 0 N");
  return true;
}

CurveComparison compare_curves(const Curve& a, const Curve& b, const CompareOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw InputError("compare options: " + why);
  a.validate("compare: curve A");
  b.validate("compare: curve B");
  if (!a.has_force() || a.size() < 2)
    throw InputError("compare: curve A has no force column (force_N) or < 2 points");
  if (!b.has_force() || b.size() < 2)
    throw InputError("compare: curve B has no force column (force_N) or < 2 points");
  CurveComparison c;
  c.overlap_low_m = std::max(a.depth_m.front(), b.depth_m.front());
  c.overlap_high_m = std::min(a.depth_m.back(), b.depth_m.back());
  const bool b_sd = b.has_sd() && b.sd_N.size() == b.size();
  for (std::size_t i = 0; i < b.size(); ++i) {
    const double z = b.depth_m[i];
    if (z < c.overlap_low_m || z > c.overlap_high_m) continue;
    const double fa = interpolate_linear(a.depth_m, a.force_N, z);
    const double fb = b.force_N[i];
    c.depth_m.push_back(z);
    c.a_N.push_back(fa);
    c.b_N.push_back(fb);
    if (b_sd) c.b_sd_N.push_back(b.sd_N[i]);
    c.difference_N.push_back(fa - fb);
    c.ratio.push_back(std::fabs(fb) >= std::max(options.ratio_floor_N, 1e-300) ? fa / fb : std::nan(""));
  }
  if (c.depth_m.size() < 2)
    throw InputError("compare: the curves share no depth range (A covers " +
                     std::to_string(a.depth_m.front()) + ".." + std::to_string(a.depth_m.back()) +
                     " m, B covers " + std::to_string(b.depth_m.front()) + ".." +
                     std::to_string(b.depth_m.back()) + " m)");
  c.metrics = error_metrics(c.depth_m, c.b_N, c.a_N);
  c.bands = metrics_by_depth_band(c.depth_m, c.b_N, c.a_N, options.depth_band_edges_m);
  std::vector<double> r;
  for (double v : c.ratio)
    if (std::isfinite(v)) r.push_back(v);
  if (!r.empty()) {
    std::sort(r.begin(), r.end());
    const std::size_t m = r.size() / 2;
    c.median_ratio = r.size() % 2 ? r[m] : 0.5 * (r[m - 1] + r[m]);
  }
  if (b_sd) {
    std::size_t inside = 0;
    for (std::size_t i = 0; i < c.depth_m.size(); ++i)
      if (std::fabs(c.difference_N[i]) <= c.b_sd_N[i]) ++inside;
    c.within_sd_fraction = static_cast<double>(inside) / static_cast<double>(c.depth_m.size());
  }
  return c;
}

}  // namespace terrafit::report
