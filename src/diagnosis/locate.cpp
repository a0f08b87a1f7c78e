// Locate: common grid, noise model, PELT segmentation of REAL - SIM. Equations: docs/diagnosis.md.
#include "terrafit/diagnosis/locate.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "terrafit/error.h"
#include "terrafit/io/reading.h"

namespace terrafit::diagnosis {
namespace {

// The median (io::median, written once) with 0 for no values: every caller here scales a noise or floor level
// by it, and an empty window contributes no level.
double median_of(std::vector<double> v) { return v.empty() ? 0.0 : io::median(std::move(v)); }

double sgn(double v) { return (v > 0) - (v < 0); }

}  // namespace

// ---- MonotoneInterpolant (Steffen 1990) -------------------------------------------------------------------
MonotoneInterpolant::MonotoneInterpolant(std::vector<double> x, std::vector<double> y)
    : x_(std::move(x)), y_(std::move(y)) {
  const std::size_t n = x_.size();
  if (n < 2 || y_.size() != n) throw InputError("interpolation: need at least 2 points and equal lengths");
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isfinite(x_[i]) || !std::isfinite(y_[i]) || (i > 0 && !(x_[i] > x_[i - 1])))
      throw InputError("interpolation: abscissae must be finite and strictly increasing (point " +
                       std::to_string(i) + ")");
  std::vector<double> h(n - 1), s(n - 1), yp(n, 0.0);
  for (std::size_t i = 0; i + 1 < n; ++i) {
    h[i] = x_[i + 1] - x_[i];
    s[i] = (y_[i + 1] - y_[i]) / h[i];
  }
  if (n == 2) {
    yp[0] = yp[1] = s[0];
  } else {
    for (std::size_t i = 1; i + 1 < n; ++i) {
      const double p = (s[i - 1] * h[i] + s[i] * h[i - 1]) / (h[i - 1] + h[i]);
      yp[i] = (sgn(s[i - 1]) + sgn(s[i])) * std::min({std::fabs(s[i - 1]), std::fabs(s[i]), 0.5 * std::fabs(p)});
    }
    auto end_slope = [](double s0, double s1, double h0, double h1) {
      const double p = s0 * (1.0 + h0 / (h0 + h1)) - s1 * h0 / (h0 + h1);
      if (p * s0 <= 0) return 0.0;
      if (std::fabs(p) > 2.0 * std::fabs(s0)) return 2.0 * s0;
      return p;
    };
    yp[0] = end_slope(s[0], s[1], h[0], h[1]);
    yp[n - 1] = end_slope(s[n - 2], s[n - 3], h[n - 2], h[n - 3]);
  }
  b_.resize(n - 1);
  c_.resize(n - 1);
  d_.resize(n - 1);
  for (std::size_t i = 0; i + 1 < n; ++i) {
    b_[i] = yp[i];
    c_[i] = (3.0 * s[i] - 2.0 * yp[i] - yp[i + 1]) / h[i];
    d_[i] = (yp[i] + yp[i + 1] - 2.0 * s[i]) / (h[i] * h[i]);
  }
  const std::size_t k = std::max<std::size_t>(1, (n - 1) / 20);
  slope_lo_ = (y_[k] - y_[0]) / (x_[k] - x_[0]);
  slope_hi_ = (y_[n - 1] - y_[n - 1 - k]) / (x_[n - 1] - x_[n - 1 - k]);
}

double MonotoneInterpolant::operator()(double xq) const {
  if (x_.empty()) return 0.0;
  if (!(xq > x_.front())) return y_.front() + slope_lo_ * (xq - x_.front());
  if (!(xq < x_.back())) return y_.back() + slope_hi_ * (xq - x_.back());
  const std::size_t i =
      static_cast<std::size_t>(std::upper_bound(x_.begin(), x_.end(), xq) - x_.begin()) - 1;
  const double dx = xq - x_[i];
  return y_[i] + dx * (b_[i] + dx * (c_[i] + dx * d_[i]));
}

// ---- Grid -------------------------------------------------------------------------------------------------
Grid common_grid(const Curve& sim, const Curve& real, std::size_t max_points) {
  auto check = [](const Curve& c, const std::string& what) {
    if (!c.has_force()) throw InputError(what + ": expected a force column (force_N), found none");
    if (c.size() < 5) throw InputError(what + ": expected at least 5 points, found " + std::to_string(c.size()));
    c.validate(what);
  };
  check(sim, "SIM curve");
  check(real, "REAL curve");
  if (max_points < 20) throw InputError("diagnosis grid: expected at least 20 grid points");
  const double lo = std::max(sim.depth_m.front(), real.depth_m.front());
  const double hi = std::min(sim.depth_m.back(), real.depth_m.back());
  const double span = std::max(sim.depth_m.back() - sim.depth_m.front(), real.depth_m.back() - real.depth_m.front());
  if (!(hi - lo > 0.05 * span))
    throw InputError("SIM and REAL: expected overlapping depth ranges, found SIM " +
                     std::to_string(sim.depth_m.front() * 1e3) + "-" + std::to_string(sim.depth_m.back() * 1e3) +
                     " mm and REAL " + std::to_string(real.depth_m.front() * 1e3) + "-" +
                     std::to_string(real.depth_m.back() * 1e3) + " mm");
  const std::size_t n = std::clamp<std::size_t>(std::max(sim.size(), real.size()), 20, max_points);
  Grid g;
  g.z_m.resize(n);
  for (std::size_t i = 0; i < n; ++i) g.z_m[i] = lo + (hi - lo) * static_cast<double>(i) / static_cast<double>(n - 1);
  MonotoneInterpolant fs(sim.depth_m, sim.force_N), fr(real.depth_m, real.force_N);
  g.sim_N.resize(n);
  g.real_N.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    g.sim_N[i] = fs(g.z_m[i]);
    g.real_N[i] = fr(g.z_m[i]);
  }
  auto sd_on_grid = [&](const Curve& c) {
    std::vector<double> out;
    if (!c.has_sd()) return out;
    const double k = 1.0 / std::sqrt(std::max(1, c.n_replicates));
    out.resize(n);
    for (std::size_t i = 0; i < n; ++i) out[i] = k * std::max(0.0, interpolate_linear(c.depth_m, c.sd_N, g.z_m[i]));
    return out;
  };
  g.sim_sd_N = sd_on_grid(sim);
  g.real_sd_N = sd_on_grid(real);
  return g;
}

std::vector<double> smooth_local_quadratic(const std::vector<double>& y, std::size_t h) {
  const std::size_t n = y.size();
  if (h == 0 || n < 5) return y;
  std::vector<double> out(n);
  for (std::size_t i = 0; i < n; ++i) {
    std::size_t a = i > h ? i - h : 0, b = std::min(n - 1, i + h);
    // Keep the window 2h+1 wide at the ends (one-sided), within the series.
    if (b - a < 2 * h) {
      if (a == 0) b = std::min(n - 1, 2 * h);
      else a = b >= 2 * h ? b - 2 * h : 0;
    }
    const double span = static_cast<double>(std::max(i - a, b - i)) + 1.0;
    double S[5] = {0, 0, 0, 0, 0}, T[3] = {0, 0, 0};
    for (std::size_t j = a; j <= b; ++j) {
      const double x = (static_cast<double>(j) - static_cast<double>(i)) / span;
      const double t = 1.0 - std::pow(std::fabs(x), 3);
      const double w = t * t * t;
      double xp = 1.0;
      for (int k = 0; k < 5; ++k) {
        S[k] += w * xp;
        if (k < 3) T[k] += w * xp * y[j];
        xp *= x;
      }
    }
    // Solve the 3x3 normal equations for the local quadratic; its value at x = 0 is the smooth.
    const double M[3][3] = {{S[0], S[1], S[2]}, {S[1], S[2], S[3]}, {S[2], S[3], S[4]}};
    const double det = M[0][0] * (M[1][1] * M[2][2] - M[1][2] * M[2][1]) -
                       M[0][1] * (M[1][0] * M[2][2] - M[1][2] * M[2][0]) +
                       M[0][2] * (M[1][0] * M[2][1] - M[1][1] * M[2][0]);
    if (!(std::fabs(det) > 1e-300)) {
      out[i] = y[i];
      continue;
    }
    const double d0 = T[0] * (M[1][1] * M[2][2] - M[1][2] * M[2][1]) - M[0][1] * (T[1] * M[2][2] - M[1][2] * T[2]) +
                      M[0][2] * (T[1] * M[2][1] - M[1][1] * T[2]);
    out[i] = d0 / det;
  }
  return out;
}

// ---- Noise ------------------------------------------------------------------------------------------------
double second_difference_sigma(const std::vector<double>& y, std::size_t lag) {
  if (lag == 0 || y.size() < 2 * lag + 3) return 0.0;
  std::vector<double> d;
  d.reserve(y.size() - 2 * lag);
  for (std::size_t i = 0; i + 2 * lag < y.size(); ++i) d.push_back(y[i + 2 * lag] - 2.0 * y[i + lag] + y[i]);
  const double med = median_of(d);
  for (double& v : d) v = std::fabs(v - med);
  return 1.4826 * median_of(d) / std::sqrt(6.0);
}

// Mean of y over the window i - w .. i + w (cut at the ends), for every i.
static std::vector<double> moving_mean(const std::vector<double>& y, std::size_t w) {
  const std::size_t n = y.size();
  std::vector<double> out(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t a = i > w ? i - w : 0, b = std::min(n, i + w + 1);
    double s = 0.0;
    for (std::size_t j = a; j < b; ++j) s += y[j];
    out[i] = s / static_cast<double>(b - a);
  }
  return out;
}

std::vector<double> local_second_difference_scale(const std::vector<double>& y) {
  const std::size_t n = y.size();
  std::vector<double> out(n, 0.0);
  if (n < 3) return out;
  std::vector<double> dd(n, 0.0);
  for (std::size_t i = 1; i + 1 < n; ++i) dd[i] = std::fabs(y[i + 1] - 2.0 * y[i] + y[i - 1]);
  dd[0] = dd[1];
  dd[n - 1] = dd[n - 2];
  const std::size_t w = std::max<std::size_t>(10, n / 12);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t a = i > w ? i - w : 0, b = std::min(n, i + w + 1);
    out[i] = median_of(std::vector<double>(dd.begin() + static_cast<long>(a), dd.begin() + static_cast<long>(b)));
  }
  return out;
}

double NoiseModel::rms_sigma_N() const {
  if (sigma_N.empty()) return 0.0;
  double s = 0.0;
  for (double v : sigma_N) s += v * v;
  return std::sqrt(s / static_cast<double>(sigma_N.size()));
}

// Fits gamma(h) = s_w^2 + s_c^2 (1 - rho^h) to variogram estimates v at lags (least squares on relative errors),
// rho on a grid in [0, rho_max]. plateau >= 0 fixes s_w^2 + s_c^2 = plateau (only the split and rho are fitted).
static void fit_variogram(const std::vector<double>& lags, const std::vector<double>& v, double plateau, double rho_max,
                   double* w_out, double* c_out, double* rho_out) {
  double best_cost = std::numeric_limits<double>::infinity(), best_w = 0.0, best_c = 0.0, best_rho = 0.0;
  for (int k = 0; k <= 200; ++k) {
    const double rho = rho_max * k / 200.0;
    double a11 = 0, a12 = 0, a22 = 0, b1 = 0, b2 = 0;
    std::vector<double> g(lags.size());
    for (std::size_t j = 0; j < lags.size(); ++j) {
      g[j] = 1.0 - std::pow(rho, lags[j]);
      const double w = 1.0 / std::max(v[j] * v[j], 1e-300);
      a11 += w;
      a12 += w * g[j];
      a22 += w * g[j] * g[j];
      b1 += w * v[j];
      b2 += w * g[j] * v[j];
    }
    double sw = 0, sc = 0;
    const double det = a11 * a22 - a12 * a12;
    if (det > 1e-300 * a11 * a22) {
      sw = (b1 * a22 - b2 * a12) / det;
      sc = (a11 * b2 - a12 * b1) / det;
    }
    if (!(sw >= 0) || !(sc >= 0) || !std::isfinite(sw) || !std::isfinite(sc)) {
      // Boundary solutions: white only, or correlated only.
      const double w_only = b1 / a11;
      const double c_only = a22 > 0 ? b2 / a22 : 0.0;
      double cw = 0, cc = 0;
      for (std::size_t j = 0; j < lags.size(); ++j) {
        cw += std::pow((v[j] - w_only) / v[j], 2);
        cc += std::pow((v[j] - c_only * g[j]) / v[j], 2);
      }
      if (cw <= cc) { sw = w_only; sc = 0; } else { sw = 0; sc = c_only; }
    }
    if (plateau >= 0) {
      // A model residual has mean ~0: its sample variance fixes the plateau s_w^2 + s_c^2 = mean(u^2);
      // only the split and rho are fitted (extrapolating an unfinished variogram would overstate sigma).
      double num = 0, den = 0;
      for (std::size_t j = 0; j < lags.size(); ++j) {
        const double w = 1.0 / std::max(v[j] * v[j], 1e-300);
        // v = s2 (f + (1 - f) g) -> v - s2 g = s2 f (1 - g)
        num += w * (v[j] - plateau * g[j]) * plateau * (1.0 - g[j]);
        den += w * std::pow(plateau * (1.0 - g[j]), 2);
      }
      const double f = den > 0 ? std::clamp(num / den, 0.0, 1.0) : 1.0;
      sw = plateau * f;
      sc = plateau * (1.0 - f);
    }
    double cost = 0;
    for (std::size_t j = 0; j < lags.size(); ++j) cost += std::pow((v[j] - sw - sc * g[j]) / v[j], 2);
    if (cost < best_cost) {
      best_cost = cost;
      best_w = sw;
      best_c = sc;
      best_rho = rho;
    }
  }
  *w_out = best_w;
  *c_out = best_c;
  *rho_out = best_rho;
}

NoiseModel estimate_noise(const std::vector<double>& d, const std::vector<double>& known_sd, bool high_pass) {
  const std::size_t n = d.size();
  if (n < 20) throw InputError("noise estimate: expected at least 20 points, found " + std::to_string(n));
  NoiseModel nm;
  const bool have_known = known_sd.size() == n &&
                          std::any_of(known_sd.begin(), known_sd.end(), [](double v) { return v > 0; });
  // 1. Shape of the SD over depth.
  std::vector<double> profile = have_known ? known_sd : local_second_difference_scale(d);
  // Smooth the profile and keep it away from zero (a zero SD would make any residual infinitely significant).
  {
    const std::vector<double> sm = moving_mean(profile, std::max<std::size_t>(3, n / 40));
    const double floor = 0.1 * median_of(sm);
    const double fallback = std::max(1e-12, floor);
    for (std::size_t i = 0; i < n; ++i) profile[i] = std::max(sm[i], fallback);
  }
  std::vector<double> u(n);
  for (std::size_t i = 0; i < n; ++i) u[i] = d[i] / profile[i];
  // 2. High-pass: remove the smooth part (physical effects vary over >= ~10 % of the depth range), keep the
  //    fluctuation. Then fit white + AR(1) to the first-difference variogram of the fluctuation:
  //    gamma(h) = 1/2 E[(r_{i+h} - r_i)^2] = s_w^2 + s_c^2 (1 - rho^h),  h >= 1.
  // Without the high-pass (the input is already a model's residual) lags reach n / 6 and correlation
  // lengths up to n / 8 are resolved.
  const std::size_t hs = high_pass ? std::max<std::size_t>(10, n / 10) : std::max<std::size_t>(10, n / 4);
  std::vector<double> r = u;
  if (high_pass) {
    const std::vector<double> smooth = smooth_local_quadratic(u, hs);
    for (std::size_t i = 0; i < n; ++i) r[i] = u[i] - smooth[i];
  }
  std::vector<double> lags, v;
  const std::size_t max_lag = high_pass ? std::max<std::size_t>(3, hs / 2) : std::max<std::size_t>(3, n / 6);
  for (std::size_t h = 1; h <= max_lag; h = std::max(h + 1, static_cast<std::size_t>(std::lround(h * 1.3)))) {
    std::vector<double> sq;
    for (std::size_t i = 0; i + h < n; ++i) {
      const double e = r[i + h] - r[i];
      sq.push_back(0.5 * e * e);
    }
    if (sq.size() < 10) break;
    lags.push_back(static_cast<double>(h));
    v.push_back(median_of(sq) / 0.454936);  // median of chi^2_1 -> mean
  }
  // rho limited so that the correlation length stays below half the high-pass scale (longer correlations
  // cannot be told from signal).
  const double ell_max = high_pass ? 0.5 * static_cast<double>(hs) : std::max(1.0, static_cast<double>(n) / 8.0);
  const double rho_max = std::exp(-1.0 / ell_max);
  double sample_var = 0.0;
  for (double x : r) sample_var += x * x;
  sample_var /= static_cast<double>(n);
  double best_w = 0.0, best_c = 0.0, best_rho = 0.0;
  fit_variogram(lags, v, high_pass ? -1.0 : sample_var, rho_max, &best_w, &best_c, &best_rho);
  const double total = best_w + best_c;
  double s_u = std::sqrt(std::max(total, 0.0));
  if (have_known) s_u = std::max(s_u, 1.0);  // the replicate SD is a floor of the noise, never shrunk
  if (!(s_u > 0)) {
    // Exactly smooth difference (noise-free analytic curves): fall back to a tiny relative noise so that the
    // statistics stay defined.
    double m = 0;
    for (double x : d) m = std::max(m, std::fabs(x));
    s_u = std::max(1e-9, 1e-6 * m) / profile[0];
  }
  nm.rho = best_rho;
  nm.white_fraction = total > 0 ? best_w / total : 1.0;
  nm.sigma_N.resize(n);
  for (std::size_t i = 0; i < n; ++i) nm.sigma_N[i] = s_u * profile[i];
  const std::string what = high_pass ? "white/AR(1) variogram of the high-passed difference"
                                     : "white/AR(1) variogram, plateau = sample variance";
  nm.method = have_known ? "replicate SD profile + " + what : what;
  return nm;
}

// ---- Noise from replicates --------------------------------------------------------------------------------
std::vector<double> smoothed_sd_profile(const std::vector<double>& sd) {
  const std::size_t n = sd.size();
  if (n == 0) return {};
  std::vector<double> var(n);
  for (std::size_t i = 0; i < n; ++i) var[i] = sd[i] * sd[i];
  std::vector<double> sm = moving_mean(var, std::max<std::size_t>(3, n / 40));
  for (double& x : sm) x = std::sqrt(x);
  const double floor = 0.1 * median_of(sm);
  for (double& x : sm) x = std::max(x, floor);
  return sm;
}

ReplicateDeviations replicate_deviations(const std::vector<Curve>& reps, const std::vector<double>& z) {
  ReplicateDeviations out;
  const std::size_t n = z.size();
  std::vector<const Curve*> use;
  for (const Curve& c : reps)
    if (c.has_force() && c.size() >= 2) use.push_back(&c);
  if (use.size() < 2 || n < 3) return out;
  const std::size_t R = use.size();
  std::vector<std::vector<double>> y(R, std::vector<double>(n));
  for (std::size_t r = 0; r < R; ++r)
    for (std::size_t i = 0; i < n; ++i) y[r][i] = interpolate_linear(use[r]->depth_m, use[r]->force_N, z[i]);
  std::vector<double> var(n, 0.0), level(n, 0.0);
  std::vector<std::vector<double>> e(R, std::vector<double>(n));
  for (std::size_t i = 0; i < n; ++i) {
    double m = 0;
    for (std::size_t r = 0; r < R; ++r) m += y[r][i];
    m /= static_cast<double>(R);
    level[i] = std::fabs(m);
    for (std::size_t r = 0; r < R; ++r) {
      e[r][i] = y[r][i] - m;
      var[i] += e[r][i] * e[r][i];
    }
    var[i] /= static_cast<double>(R - 1);
  }
  for (double& x : var) x = std::sqrt(x);
  const std::vector<double> sm = smoothed_sd_profile(var);
  // Replicates that do not scatter (copies of one curve) carry no noise information: not usable.
  if (!(median_of(sm) > 1e-9 * median_of(level))) return out;
  out.replicates = static_cast<int>(R);
  out.sd_N = sm;
  out.se_N.resize(n);
  for (std::size_t i = 0; i < n; ++i) out.se_N[i] = out.sd_N[i] / std::sqrt(static_cast<double>(R));
  const double k = std::sqrt(static_cast<double>(R) / static_cast<double>(R - 1));
  out.u.assign(R, std::vector<double>(n));
  for (std::size_t r = 0; r < R; ++r)
    for (std::size_t i = 0; i < n; ++i) out.u[r][i] = k * e[r][i] / out.sd_N[i];
  // Level and datum of each preparation: least squares of e_r on [ybar, -ybar'] over the points inside every
  // replicate's own depth range (outside it a replicate is clamped, not measured).
  double zlo = z.front(), zhi = z.back();
  for (const Curve* c : use) {
    zlo = std::max(zlo, c->depth_m.front());
    zhi = std::min(zhi, c->depth_m.back());
  }
  std::vector<double> mean(n), slope(n);
  for (std::size_t i = 0; i < n; ++i) mean[i] = y[0][i] - e[0][i];
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t a = i == 0 ? 0 : i - 1, b = std::min(n - 1, i + 1);
    slope[i] = (mean[b] - mean[a]) / (z[b] - z[a]);
  }
  double saa = 0, sab = 0, sbb = 0;
  std::vector<double> ra(R, 0.0), rb(R, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    if (z[i] < zlo || z[i] > zhi) continue;
    saa += mean[i] * mean[i];
    sab -= mean[i] * slope[i];
    sbb += slope[i] * slope[i];
    for (std::size_t r = 0; r < R; ++r) {
      ra[r] += e[r][i] * mean[i];
      rb[r] -= e[r][i] * slope[i];
    }
  }
  const double det = saa * sbb - sab * sab;
  if (det > 1e-12 * saa * sbb) {
    for (std::size_t r = 0; r < R; ++r) {
      const double eps = (sbb * ra[r] - sab * rb[r]) / det, delta = (saa * rb[r] - sab * ra[r]) / det;
      out.level_var += eps * eps / static_cast<double>(R - 1);
      out.datum_var_m2 += delta * delta / static_cast<double>(R - 1);
    }
  }
  return out;
}

namespace {
// Integrated autocorrelation time tau = 1 + 2 sum_k rho_k of stationary series (in grid points), estimated by
// Geyer's initial monotone sequence (Geyer 1992, Statist. Sci. 7, 473): the sums Gamma_m = gamma_{2m} +
// gamma_{2m+1} of the pooled autocovariances are kept while positive and made non-increasing. Model-free:
// the same physical correlation gives the same tau x spacing at any sampling.
double integrated_autocorrelation_time(const std::vector<const std::vector<double>*>& series, std::size_t n) {
  auto gamma = [&](std::size_t k) {
    double s = 0;
    std::size_t cnt = 0;
    for (const auto* u : series)
      for (std::size_t i = 0; i + k < n; ++i) {
        s += (*u)[i] * (*u)[i + k];
        ++cnt;
      }
    return cnt ? s / static_cast<double>(cnt) : 0.0;
  };
  const double g0 = gamma(0);
  if (!(g0 > 0)) return 1.0;
  double sum = 0, prev = std::numeric_limits<double>::infinity();
  for (std::size_t m = 0; 2 * m + 1 < n / 2; ++m) {
    double G = gamma(2 * m) + gamma(2 * m + 1);
    if (!(G > 0)) break;
    G = std::min(G, prev);
    prev = G;
    sum += G;
  }
  return std::max(1.0, (2.0 * sum - g0) / g0);
}
}  // namespace

NoiseModel replicate_noise(const std::vector<const ReplicateDeviations*>& curves, const std::vector<double>& sigma_N) {
  const std::size_t n = sigma_N.size();
  NoiseModel nm;
  nm.sigma_N = sigma_N;
  nm.from_replicates = true;
  std::vector<const std::vector<double>*> series;
  for (const ReplicateDeviations* c : curves)
    if (c && c->usable())
      for (const auto& u : c->u)
        if (u.size() == n) series.push_back(&u);
  if (series.empty() || n < 20) throw InputError("replicate noise: expected replicate deviations on a grid of >= 20 points");
  double sample_var = 0;
  std::size_t cnt = 0;
  for (const auto* u : series)
    for (double x : *u) {
      sample_var += x * x;
      ++cnt;
    }
  sample_var /= static_cast<double>(cnt);
  std::vector<double> lags, v;
  const std::size_t max_lag = std::max<std::size_t>(3, n / 3);
  for (std::size_t h = 1; h <= max_lag; h = std::max(h + 1, static_cast<std::size_t>(std::lround(h * 1.3)))) {
    std::vector<double> sq;
    for (const auto* u : series)
      for (std::size_t i = 0; i + h < n; ++i) {
        const double d = (*u)[i + h] - (*u)[i];
        sq.push_back(0.5 * d * d);
      }
    if (sq.size() < 10) break;
    lags.push_back(static_cast<double>(h));
    v.push_back(median_of(sq) / 0.454936);  // median of chi^2_1 -> mean
  }
  const double rho_max = std::exp(-1.0 / std::max(1.0, static_cast<double>(n) / 4.0));
  double w = 0, c = 0, rho = 0;
  fit_variogram(lags, v, sample_var, rho_max, &w, &c, &rho);
  nm.white_fraction = w + c > 0 ? w / (w + c) : 1.0;
  // The correlation time is the integrated one of the deviations themselves (model-free): the force
  // fluctuation of a granular bed is smooth at the origin and has a negative lobe (a force chain builds up and
  // collapses over about a grain's travel), which an exponential fitted to the variogram reads as a longer
  // correlation the finer the sampling (LIGGGHTS draw 0 at 0.25 and 0.0625 mm: rho 0.73 and 0.97, i.e. 1.6 and
  // 4.1 mm; Geyer's tau: 1.0 mm at both; docs/diagnosis.md). rho is then the AR(1) value with that tau and the
  // variogram's white share, for the uses that need a correlation per step.
  // (A variogram that saw no correlated part cannot carry a tau > 1: the share is then given to it.)
  const double tau = integrated_autocorrelation_time(series, n);
  if (tau > 1.0 && nm.white_fraction > 0.999) nm.white_fraction = 0.0;
  const double wf = nm.white_fraction;
  nm.rho = 0.0;
  if (tau > 1.0) {
    const double tc = std::max(1.0, (tau - wf) / (1.0 - wf));
    nm.rho = std::clamp((tc - 1.0) / (tc + 1.0), 0.0, rho_max);
  }
  nm.method = "replicate SD of each mean curve; integrated correlation time (Geyer's initial monotone sequence) "
              "and white share (variogram) of the within-curve replicate deviations (" +
              std::to_string(series.size()) + " series)";
  return nm;
}

// ---- Segmentation -----------------------------------------------------------------------------------------
bool SegmentOptions::IsValid(std::string* error) const {
  if (!(penalty_factor > 0) || !std::isfinite(penalty_factor)) {
    if (error) *error = "penalty_factor must be positive";
    return false;
  }
  if (!(alpha > 0 && alpha < 1)) {
    if (error) *error = "alpha must lie in (0, 1)";
    return false;
  }
  return true;
}

std::vector<Segment> segment_residual(const std::vector<double>& d, const NoiseModel& noise,
                                      const SegmentOptions& options) {
  std::string err;
  if (!options.IsValid(&err)) throw InputError("segmentation options: " + err);
  const std::size_t n = d.size();
  if (noise.sigma_N.size() != n) throw InputError("segmentation: noise model and residual differ in length");
  const double tau = noise.tau();
  std::vector<double> u(n);
  for (std::size_t i = 0; i < n; ++i) u[i] = d[i] / noise.sigma_N[i];
  // Prefix sums for O(1) linear-regression cost of any segment.
  std::vector<double> S1(n + 1, 0), Sx(n + 1, 0), Sxx(n + 1, 0), Sy(n + 1, 0), Sxy(n + 1, 0), Syy(n + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const double x = static_cast<double>(i) / static_cast<double>(n);
    S1[i + 1] = S1[i] + 1;
    Sx[i + 1] = Sx[i] + x;
    Sxx[i + 1] = Sxx[i] + x * x;
    Sy[i + 1] = Sy[i] + u[i];
    Sxy[i + 1] = Sxy[i] + x * u[i];
    Syy[i + 1] = Syy[i] + u[i] * u[i];
  }
  // Returns {residual SS of the line, SS explained by the line (fitted^2 summed)}.
  auto fit = [&](std::size_t a, std::size_t b) {
    const double m = S1[b] - S1[a], sx = Sx[b] - Sx[a], sxx = Sxx[b] - Sxx[a], sy = Sy[b] - Sy[a],
                 sxy = Sxy[b] - Sxy[a], syy = Syy[b] - Syy[a];
    const double vx = sxx - sx * sx / m;
    double explained = sy * sy / m;
    if (vx > 1e-18 * m) {
      const double cxy = sxy - sx * sy / m;
      explained += cxy * cxy / vx;
    }
    return std::pair<double, double>{std::max(0.0, syy - explained), std::min(syy, explained)};
  };
  std::size_t min_len = options.min_length;
  if (min_len == 0) min_len = std::max<std::size_t>(5, static_cast<std::size_t>(std::ceil(2.0 * tau)));
  min_len = std::max<std::size_t>(3, std::min(min_len, n / 4));
  const double n_eff = std::max(5.0, static_cast<double>(n) / tau);
  const double beta = options.penalty_factor * std::log(n_eff);
  // PELT.
  std::vector<double> F(n + 1, std::numeric_limits<double>::infinity());
  std::vector<std::size_t> last(n + 1, 0);
  F[0] = -beta;
  std::vector<std::size_t> candidates{0};
  for (std::size_t t = min_len; t <= n; ++t) {
    double best = std::numeric_limits<double>::infinity();
    std::size_t arg = 0;
    for (std::size_t s : candidates) {
      if (t - s < min_len || !std::isfinite(F[s])) continue;
      const double c = F[s] + fit(s, t).first / tau + beta;
      if (c < best) {
        best = c;
        arg = s;
      }
    }
    F[t] = best;
    last[t] = arg;
    std::vector<std::size_t> keep;
    for (std::size_t s : candidates) {
      if (t - s < min_len || !std::isfinite(F[s]) || F[s] + fit(s, t).first / tau <= F[t]) keep.push_back(s);
    }
    keep.push_back(t);
    candidates.swap(keep);
  }
  std::vector<std::size_t> cuts;
  for (std::size_t t = n; t > 0; t = last[t]) cuts.push_back(t);
  cuts.push_back(0);
  std::reverse(cuts.begin(), cuts.end());
  std::vector<Segment> segs;
  const std::size_t k = cuts.size() - 1;
  for (std::size_t j = 0; j < k; ++j) {
    Segment s;
    s.begin = cuts[j];
    s.end = cuts[j + 1];
    double sum = 0;
    for (std::size_t i = s.begin; i < s.end; ++i) sum += d[i];
    s.mean_N = sum / static_cast<double>(s.end - s.begin);
    s.chi2 = fit(s.begin, s.end).second / tau;
    s.p_value = std::exp(-0.5 * s.chi2);  // chi^2 survival with 2 dof
    s.significant = s.p_value < options.alpha / static_cast<double>(k);
    segs.push_back(s);
  }
  return segs;
}

std::vector<MismatchInterval> locate_intervals(const Grid& grid, const std::vector<double>& d,
                                               const NoiseModel& noise, const std::vector<Segment>& segments) {
  std::vector<MismatchInterval> out;
  const double tau = noise.tau();
  auto stats = [&](std::size_t a, std::size_t b, double* mean_d, double* se_d, double* mean_s) {
    double sd = 0, ss = 0, sv = 0;
    const std::vector<double>& ref = grid.sim_smooth_N.size() == grid.size() ? grid.sim_smooth_N : grid.sim_N;
    for (std::size_t i = a; i < b; ++i) {
      sd += d[i];
      ss += ref[i];
      sv += noise.sigma_N[i] * noise.sigma_N[i];
    }
    const double m = static_cast<double>(b - a);
    *mean_d = sd / m;
    *mean_s = ss / m;
    *se_d = std::sqrt(sv / m) * std::sqrt(std::min(tau, m) / m);
  };
  std::size_t j = 0;
  while (j < segments.size()) {
    if (!segments[j].significant) {
      ++j;
      continue;
    }
    const double sign = segments[j].mean_N >= 0 ? 1.0 : -1.0;
    std::size_t k = j;
    while (k + 1 < segments.size() && segments[k + 1].significant &&
           (segments[k + 1].mean_N >= 0 ? 1.0 : -1.0) == sign)
      ++k;
    MismatchInterval iv;
    iv.begin = segments[j].begin;
    iv.end = segments[k].end;
    iv.from_m = grid.z_m[iv.begin];
    iv.to_m = grid.z_m[iv.end - 1];
    double ms = 0;
    stats(iv.begin, iv.end, &iv.mean_N, &iv.sd_mean_N, &ms);
    const double denom = std::fabs(ms) > 0 ? std::fabs(ms) : 1.0;
    iv.mean_pct = 100.0 * iv.mean_N / denom;
    iv.sd_pct = 100.0 * iv.sd_mean_N / denom;
    for (std::size_t i = iv.begin; i < iv.end; ++i) iv.max_abs_N = std::max(iv.max_abs_N, std::fabs(d[i]));
    if (iv.end - iv.begin >= 10) {
      const std::size_t mid = (iv.begin + iv.end) / 2;
      double d1, e1, s1, d2, e2, s2;
      stats(iv.begin, mid, &d1, &e1, &s1);
      stats(mid, iv.end, &d2, &e2, &s2);
      if (std::fabs(s1) > 0 && std::fabs(s2) > 0) {
        iv.growth_pct = 100.0 * (d2 / std::fabs(s2) - d1 / std::fabs(s1));
        iv.growth_sd_pct = 100.0 * std::hypot(e1 / std::fabs(s1), e2 / std::fabs(s2));
      }
    }
    out.push_back(iv);
    j = k + 1;
  }
  return out;
}

}  // namespace terrafit::diagnosis
