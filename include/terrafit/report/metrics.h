// Model-against-test error metrics and two-curve comparison, as used by `terrafit report` and
// `terrafit compare`. SI units: depth [m], force [N].
//
// Sign convention (everywhere in the report): error e_i = predicted_i - observed_i, i.e. model (or
// simulation, curve A) minus test (curve B). A positive bias means the model over-predicts.
#pragma once

#include <limits>
#include <string>
#include <vector>

#include "terrafit/io/curve.h"

namespace terrafit::report {

struct ErrorMetrics {
  int n = 0;                                               // points used (pairs with both values finite)
  double rmse = std::numeric_limits<double>::quiet_NaN();  // sqrt(mean e^2)             [unit of y]
  double mae = std::numeric_limits<double>::quiet_NaN();   // mean |e|                   [unit of y]
  double max_abs_error = std::numeric_limits<double>::quiet_NaN();   // max |e|            [unit of y]
  double x_at_max_error = std::numeric_limits<double>::quiet_NaN();  // x where |e| is max [unit of x]
  double bias = std::numeric_limits<double>::quiet_NaN();            // mean e                     [unit of y]
  // rmse / max |observed| over the same points: a scale-free size of the misfit (0.05 = 5 % of the peak).
  double nrmse = std::numeric_limits<double>::quiet_NaN();
  // 1 - sum e^2 / sum (obs - mean obs)^2 (NaN if fewer than 2 points or the observations are constant).
  double r2 = std::numeric_limits<double>::quiet_NaN();
};

// Metrics of `predicted` against `observed` over pairs where x, observed and predicted are finite.
// Throws InputError if the three vectors differ in length.
ErrorMetrics error_metrics(const std::vector<double>& x, const std::vector<double>& observed,
                           const std::vector<double>& predicted);

struct DepthBandMetrics {
  double low_m = 0.0, high_m = 0.0;  // band [low, high); the last band is closed [low, high]
  ErrorMetrics metrics;
};

// Metrics per depth band; `edges_m` strictly increasing, at least 2 entries (the last may be +infinity).
// Throws InputError on bad edges or mismatched lengths.
std::vector<DepthBandMetrics> metrics_by_depth_band(const std::vector<double>& x,
                                                    const std::vector<double>& observed,
                                                    const std::vector<double>& predicted,
                                                    const std::vector<double>& edges_m);

struct CompareOptions {
  // Depth bands for the per-band metrics [m]; default: 0-10, 10-20, 20-35 mm and beyond 35 mm (the paper's
  // curved feet change from growing to constant cross-section at 35 mm).
  std::vector<double> depth_band_edges_m = {0.0, 0.010, 0.020, 0.035,
                                            std::numeric_limits<double>::infinity()};
  // The ratio A/B is reported only where |B| >= this force [N] (near zero depth it is meaningless).
  double ratio_floor_N = 1.0;
  bool IsValid(std::string* error) const;
};

// Curve A (candidate: simulation or model) against curve B (reference: test) on B's depths within the depth
// range both cover; A is interpolated linearly. Both curves need force_N.
struct CurveComparison {
  double overlap_low_m = 0.0, overlap_high_m = 0.0;
  std::vector<double> depth_m;       // B's depths inside the overlap [m]
  std::vector<double> a_N, b_N;      // forces [N]
  std::vector<double> b_sd_N;        // B's per-point SD [N] (empty if B has none)
  std::vector<double> difference_N;  // a - b [N]
  std::vector<double> ratio;         // a / b [-]; NaN where |b| < ratio_floor_N
  ErrorMetrics metrics;              // A as prediction of B
  std::vector<DepthBandMetrics> bands;
  double median_ratio = std::numeric_limits<double>::quiet_NaN();  // over points with a ratio
  // Share of points with |a - b| <= SD of B (NaN without SD): how often A lies inside the test scatter.
  double within_sd_fraction = std::numeric_limits<double>::quiet_NaN();
};

// Throws InputError if either curve lacks force or the curves share no depth range (fewer than 2 points).
CurveComparison compare_curves(const Curve& a, const Curve& b, const CompareOptions& options = {});

}  // namespace terrafit::report
