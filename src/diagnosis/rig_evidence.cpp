// Rig evidence from a recording's own rows: tare before contact, rebound on unloading, zero drift, speed.
// Equations and reasons: include/terrafit/diagnosis/rig_evidence.h and docs/diagnosis.md.
#include "terrafit/diagnosis/rig_evidence.h"

#include "terrafit/io/reading.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace terrafit::diagnosis {
namespace {

using io::median;
using io::scaled_mad;

// Standard error of the median of n readings with scaled-MAD spread s: sqrt(pi / 2) s / sqrt(n) (the median's
// asymptotic efficiency for Gaussian noise).
double median_se(double s, std::size_t n) { return 1.2533141373155 * s / std::sqrt(static_cast<double>(n)); }

// Mean of per-replicate values and its SD: the larger of the combined within-replicate SEs and, with two or
// more replicates, their scatter's SD of the mean (zeroing differs between runs).
std::pair<double, double> combine(const std::vector<double>& value, const std::vector<double>& se) {
  const double k = static_cast<double>(value.size());
  double m = 0.0, v = 0.0;
  for (std::size_t i = 0; i < value.size(); ++i) m += value[i] / k, v += se[i] * se[i] / (k * k);
  double sd = std::sqrt(v);
  if (value.size() >= 2) {
    double ss = 0.0;
    for (double x : value) ss += (x - m) * (x - m);
    sd = std::max(sd, std::sqrt(ss / (k - 1.0) / k));
  }
  return {m, sd};
}

std::string g(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

}  // namespace

double theil_sen_slope(const std::vector<double>& x, const std::vector<double>& y, std::size_t max_points) {
  const std::size_t n = std::min(x.size(), y.size());
  std::vector<std::size_t> idx;
  const std::size_t keep = std::max<std::size_t>(2, std::min(n, max_points));
  for (std::size_t k = 0; k < keep && n > 0; ++k) idx.push_back(k * (n - 1) / std::max<std::size_t>(1, keep - 1));
  idx.erase(std::unique(idx.begin(), idx.end()), idx.end());
  std::vector<double> slopes;
  for (std::size_t a = 0; a < idx.size(); ++a)
    for (std::size_t b = a + 1; b < idx.size(); ++b) {
      const double dx = x[idx[b]] - x[idx[a]];
      if (dx != 0.0 && std::isfinite(dx)) slopes.push_back((y[idx[b]] - y[idx[a]]) / dx);
    }
  return median(std::move(slopes));
}

RigEvidence rig_evidence(const Recording& recording) {
  RigEvidence ev;
  std::vector<double> tare, tare_se, drift, drift_se, drift_dt, c_bounds, speeds;
  for (const ReplicateReading& rd : recording.reading) {
    // Rows in acquisition order (all branches), and where the deepest one is.
    std::vector<double> z, f, t;
    for (const Branch& b : rd.branches) {
      if (b.force_N.size() != b.depth_m.size()) continue;
      z.insert(z.end(), b.depth_m.begin(), b.depth_m.end());
      f.insert(f.end(), b.force_N.begin(), b.force_N.end());
      if (b.time_s.size() == b.depth_m.size()) t.insert(t.end(), b.time_s.begin(), b.time_s.end());
    }
    if (z.empty() || f.size() != z.size()) continue;
    const bool timed = t.size() == z.size();
    const std::size_t deepest = static_cast<std::size_t>(std::max_element(z.begin(), z.end()) - z.begin());
    const double noise = rd.force_noise_N > 0.0 ? rd.force_noise_N : 0.0;

    // Tare before contact (the reader's pre-contact median).
    double pre_t = RigEvidence::kNaN;
    if (rd.tare_rows >= 3 && std::isfinite(rd.tare_N)) {
      tare.push_back(rd.tare_N);
      ev.tare_removed = ev.tare_removed || rd.tare_removed;
      tare_se.push_back(median_se(noise, rd.tare_rows));
      if (timed) {
        std::vector<double> ts;
        for (std::size_t i = 0; i < deepest; ++i)
          if (z[i] < 0.0) ts.push_back(t[i]);
        pre_t = median(ts);
      }
    }

    // Zero after lift-off: rows after the deepest with the foot above the surface again.
    std::vector<double> post, post_t;
    for (std::size_t i = deepest + 1; i < z.size(); ++i)
      if (z[i] < 0.0) {
        post.push_back(f[i]);
        if (timed) post_t.push_back(t[i]);
      }
    if (post.size() >= 3 && rd.tare_rows >= 3 && std::isfinite(rd.tare_N)) {
      const double zero = median(post);
      drift.push_back(zero - rd.tare_N);
      const double se_post = median_se(std::max(scaled_mad(post, zero), noise), post.size());
      drift_se.push_back(std::hypot(se_post, tare_se.back()));
      if (timed && std::isfinite(pre_t)) drift_dt.push_back(median(post_t) - pre_t);
    }

    // Rebound on unloading: each unloading branch against the turning point (the last row before it).
    for (std::size_t bi = 1; bi < rd.branches.size(); ++bi) {
      const Branch& b = rd.branches[bi];
      const Branch& before = rd.branches[bi - 1];
      if (b.kind != BranchKind::kUnloading || b.force_N.empty() || before.force_N.empty()) continue;
      const double f_turn = before.force_N.back(), z_turn = before.depth_m.back();
      const std::size_t low = static_cast<std::size_t>(std::min_element(b.force_N.begin(), b.force_N.end()) -
                                                       b.force_N.begin());
      const double df = f_turn - b.force_N[low];
      if (!(df > 3.0 * noise) || !(df > 0.0)) continue;
      c_bounds.push_back(std::max(0.0, z_turn - b.depth_m[low]) / df);
    }

    // Speed: loading rows in the sand, depth against time.
    if (timed) {
      std::vector<double> lt, lz;
      for (const Branch& b : rd.branches)
        if (b.kind == BranchKind::kLoading && b.time_s.size() == b.depth_m.size())
          for (std::size_t i = 0; i < b.depth_m.size(); ++i)
            if (b.depth_m[i] >= 0.0) lt.push_back(b.time_s[i]), lz.push_back(b.depth_m[i]);
      const double v = theil_sen_slope(lt, lz);
      if (std::isfinite(v) && v > 0.0) speeds.push_back(v);
    }
  }
  if (!tare.empty()) {
    const auto [m, sd] = combine(tare, tare_se);
    ev.tare_N = m, ev.tare_noise_N = sd, ev.tare_replicates = tare.size();
    ev.notes.push_back("force before contact (tare) " + g(m) + " +/- " + g(sd) + " N, from the pre-contact rows of " +
                       std::to_string(tare.size()) + " run(s)");
  }
  if (!drift.empty()) {
    const auto [m, sd] = combine(drift, drift_se);
    ev.zero_drift_N = m, ev.zero_drift_noise_N = sd;
    std::string rate;
    if (drift_dt.size() == drift.size()) {
      const double dt = median(drift_dt);
      if (dt > 0.0) {
        ev.drift_rate_N_per_s = m / dt, ev.drift_rate_noise_N_per_s = sd / dt;
        rate = " (" + g(ev.drift_rate_N_per_s) + " N/s over " + g(dt) + " s)";
      }
    }
    ev.notes.push_back("load-cell zero after lift-off minus before contact " + g(m) + " +/- " + g(sd) + " N" + rate);
  }
  if (!c_bounds.empty()) {
    ev.max_compliance_m_per_N = *std::min_element(c_bounds.begin(), c_bounds.end());
    ev.unloading_branches = c_bounds.size();
    ev.notes.push_back("unloading rebound bounds the rig's compliance: C <= " + g(ev.max_compliance_m_per_N * 1e3) +
                       " mm/N (" + std::to_string(c_bounds.size()) + " unloading branch(es))");
  }
  if (!speeds.empty()) {
    ev.speed_m_per_s = median(speeds);
    ev.notes.push_back("intrusion speed from the time column " + g(ev.speed_m_per_s * 1e3) + " mm/s (Theil-Sen)");
  }
  return ev;
}

}  // namespace terrafit::diagnosis
