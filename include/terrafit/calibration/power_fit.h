// Fast path for the hot case of the calibration engine: P = K Z^n on one curve, no statistics beyond the
// estimate, for batch work (thousands of curves, DEM parameter sweeps). Both solvers are Ceres:
//   fit_power_law_fast      ceres::TinySolver, analytic Jacobian over all residuals, parameters (ln K, n),
//                           ln Z precomputed, started from the log-log regression line;
//   fit_power_law_reference the straightforward Ceres set-up (one AutoDiff residual block per point,
//                           default Solver::Options), kept as the benchmark's reference.
// Units: z [m], p [Pa] -> K [Pa m^-n], n [-]. Points with z <= 0 are skipped. Full statistics: fit_pressure_sinkage.
#pragma once

#include <cstddef>
#include <vector>

namespace terrafit::calibration {

struct PowerLawFit {
  double K = 0.0;      // [Pa m^-n] (or the unit of y per unit of x^n)
  double n = 0.0;      // [-]
  double sse = 0.0;    // sum of squared residuals at the estimate [Pa^2]
  double y_scale = 0.0;  // s, the RMS of y the solver scaled by (K = s exp(c))
  int iterations = 0;
  bool converged = false;
};

// Reusable work space, so that repeated fits do not allocate (one per thread).
struct PowerLawWorkspace {
  std::vector<double> log_z, y, scratch;
  // After a fit: exp(c + n ln z_i) at the returned estimate (c = ln(K / s), s = RMS of y), i.e. the model
  // value over s at every point kept; the full-statistics fast path reuses it instead of a pass of exp.
  std::vector<double> e_final;
};

PowerLawFit fit_power_law_fast(const double* z, const double* y, std::size_t n, PowerLawWorkspace& work);
PowerLawFit fit_power_law_fast(const std::vector<double>& z, const std::vector<double>& y);
PowerLawFit fit_power_law_reference(const std::vector<double>& z, const std::vector<double>& y);

// Fits every curve (z[i], y[i]) with fit_power_law_fast on `threads` std::threads (>= 1).
std::vector<PowerLawFit> fit_power_law_batch(const std::vector<std::vector<double>>& z,
                                             const std::vector<std::vector<double>>& y, int threads);

}  // namespace terrafit::calibration
