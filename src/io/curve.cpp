#include "terrafit/io/curve.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "terrafit/error.h"

namespace terrafit {

namespace {
void check_column(const std::vector<double>& v, std::size_t n, const std::string& what, const char* name) {
  if (v.empty()) return;
  if (v.size() != n)
    throw InputError(what + ": column " + name + " has " + std::to_string(v.size()) + " values, depth has " +
                     std::to_string(n));
  for (std::size_t i = 0; i < v.size(); ++i)
    if (!std::isfinite(v[i]))
      throw InputError(what + ": " + name + "[" + std::to_string(i) + "] is not finite");
}
}  // namespace

void Curve::validate(const std::string& what) const {
  const std::size_t n = depth_m.size();
  if (n == 0) throw InputError(what + ": no points");
  if (force_N.empty() && pressure_Pa.empty()) throw InputError(what + ": neither force nor pressure given");
  check_column(depth_m, n, what, "depth_m");
  check_column(force_N, n, what, "force_N");
  check_column(pressure_Pa, n, what, "pressure_Pa");
  check_column(sd_N, n, what, "sd_N");
  check_column(sd_Pa, n, what, "sd_Pa");
  check_column(time_s, n, what, "time_s");
  for (std::size_t i = 0; i < n; ++i) {
    if (depth_m[i] < 0.0)
      throw InputError(what + ": depth must be >= 0 m, got " + std::to_string(depth_m[i]) + " m at point " +
                       std::to_string(i));
    if (i > 0 && !(depth_m[i] > depth_m[i - 1]))
      throw InputError(what + ": depth must increase, but point " + std::to_string(i) + " (" +
                       std::to_string(depth_m[i]) + " m) follows " + std::to_string(depth_m[i - 1]) + " m");
  }
  for (double s : sd_N)
    if (s < 0.0) throw InputError(what + ": sd_N must be >= 0");
  for (double s : sd_Pa)
    if (s < 0.0) throw InputError(what + ": sd_Pa must be >= 0");
}

const char* to_string(BranchKind kind) {
  switch (kind) {
    case BranchKind::kLoading: return "loading";
    case BranchKind::kUnloading: return "unloading";
    case BranchKind::kReloading: return "reloading";
  }
  return "loading";
}

double interpolate_linear(const std::vector<double>& x, const std::vector<double>& y, double xq) {
  if (x.empty()) return std::nan("");
  if (xq <= x.front()) return y.front();
  if (xq >= x.back()) return y.back();
  const auto it = std::upper_bound(x.begin(), x.end(), xq);
  const std::size_t i = static_cast<std::size_t>(it - x.begin());
  const double t = (xq - x[i - 1]) / (x[i] - x[i - 1]);
  return y[i - 1] + t * (y[i] - y[i - 1]);
}

Curve combine_replicates(const std::vector<Curve>& reps, std::size_t n_points) {
  if (reps.empty()) throw InputError("combine_replicates: no replicates");
  if (reps.size() == 1) return reps.front();
  double lo = 0.0, hi = 1e300;
  std::vector<std::size_t> lengths;
  const bool force = reps.front().has_force();
  const bool pressure = reps.front().has_pressure();
  for (const Curve& c : reps) {
    if (c.size() < 2) throw InputError("combine_replicates: replicate '" + c.replicate + "' has < 2 points");
    if (c.has_force() != force || c.has_pressure() != pressure)
      throw InputError("combine_replicates: replicates do not carry the same columns");
    lo = std::max(lo, c.depth_m.front());
    hi = std::min(hi, c.depth_m.back());
    lengths.push_back(c.size());
  }
  if (!(hi > lo))
    throw InputError("combine_replicates: the replicates share no depth range (common range [" +
                     std::to_string(lo) + ", " + std::to_string(hi) + "] m)");
  if (n_points == 0) {
    std::nth_element(lengths.begin(), lengths.begin() + lengths.size() / 2, lengths.end());
    n_points = std::max<std::size_t>(lengths[lengths.size() / 2], 2);
  }
  Curve out;
  out.meta = reps.front().meta;
  out.n_replicates = static_cast<int>(reps.size());
  const double m = static_cast<double>(reps.size());
  auto mean_sd = [&](auto column, std::vector<double>& mean, std::vector<double>& sd, const char* what) {
    mean.resize(n_points);
    sd.resize(n_points);
    for (std::size_t i = 0; i < n_points; ++i) {
      const double z = out.depth_m[i];
      std::vector<double> v;
      for (const Curve& c : reps) v.push_back(interpolate_linear(c.depth_m, column(c), z));
      // Sums of values scaled by the largest magnitude, so that finite values near the largest double do not
      // overflow the mean or the squared deviations (a fuzzed 9.4e307 N did).
      double a = 0.0;
      for (double x : v) a = std::max(a, std::fabs(x));
      if (a == 0.0) a = 1.0;  // all zero: any scale
      double s = 0.0, s2 = 0.0;
      for (double x : v) s += x / a;
      const double mu = s / m;
      for (double x : v) s2 += (x / a - mu) * (x / a - mu);
      mean[i] = a * mu;
      sd[i] = a * std::sqrt(s2 / (m - 1.0));  // sample SD, as the paper's mean +/- SD of 5 repeats
      if (!std::isfinite(mean[i]) || !std::isfinite(sd[i]))
        throw InputError(std::string("combine_replicates: the replicates' ") + what + " at depth " +
                         std::to_string(z) + " m are too large to combine (their mean or SD exceeds the largest "
                         "number); expected forces and pressures of a test");
    }
  };
  out.depth_m.resize(n_points);
  for (std::size_t i = 0; i < n_points; ++i)
    out.depth_m[i] = lo + (hi - lo) * static_cast<double>(i) / static_cast<double>(n_points - 1);
  if (force)
    mean_sd([](const Curve& c) -> const std::vector<double>& { return c.force_N; }, out.force_N, out.sd_N, "forces");
  if (pressure)
    mean_sd([](const Curve& c) -> const std::vector<double>& { return c.pressure_Pa; }, out.pressure_Pa, out.sd_Pa,
            "pressures");
  return out;
}

}  // namespace terrafit
