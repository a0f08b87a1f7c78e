// Private helpers of the calibration module (not installed). Statistics shared by the Ceres engine and the
// paper-model layer; the only GSL user is stats.cpp, the only Ceres users are engine.cpp and power_fit.cpp.
#pragma once

#include <Eigen/Dense>
#include <string>
#include <vector>

#include "terrafit/calibration/fit.h"
#include "terrafit/models/registry.h"

namespace terrafit::calibration::detail {

// Two-sided 95 % Student-t quantile t(0.975, dof) from GSL (gsl_cdf_tdist_Pinv). NaN for dof <= 0.
double t_quantile_975(int dof);
// Wald-Wolfowitz runs test on the signs of `r` (exact zeros skipped): z score and two-sided normal p value.
// NaN when fewer than two signs of each kind occur.
void runs_test(const std::vector<double>& r, double* z, double* p);
// Durbin-Watson statistic of the sequence r; differences across a change of group[i] are skipped.
double durbin_watson(const std::vector<double>& r, const std::vector<int>& group);

// Fills covariance, correlation, stderr_, ci95 of the varying parameters and statistics.covariance_ok from
// the weighted Jacobian `jw` (rows = points, columns = varying parameters, d(y_fit)/dp / sigma_i, already
// multiplied by sqrt(robust weight) when a robust loss is used) and the variance factor `scale`
// (reduced chi^2, or 1 with absolute SDs). Singular or ill-conditioned J^T W J -> covariance_ok = false,
// NaN covariance and a warning.
void fill_covariance(FitResult& fit, const Eigen::MatrixXd& jw, double scale);

// Goodness-of-fit statistics from observed/fitted/residuals/sigma already stored in `fit`
// (chi2, R^2, adjusted R^2, RMSE, AIC/AICc/BIC, Durbin-Watson, runs test). n_varying must be set.
void fill_goodness(FitResult& fit);

// The common end of every fit (general Ceres path and the power-law fast path alike): records the solver's
// status (statistics.termination, and converged = is_converged(termination)) and its message, then
// fill_covariance with (jw, scale), flag_bounds, and the warnings for no convergence and strongly
// autocorrelated residuals. fill_goodness must have run (the Durbin-Watson warning reads it).
void finish_fit(FitResult& fit, Termination termination, std::string message, const Eigen::MatrixXd& jw,
                double scale);

// The power-law fast path with full statistics (power_fit.cpp): P = K Z^n, parameters {K, n} both varying
// with K's bounds [min <= 0, +inf) and n unbounded, one group, no SD weights, no robust loss. Solves with
// ceres::TinySolver (fit_power_law_fast), certifies the estimate by Gauss-Newton steps on the analytic Jacobian
// (relative step <= 1e-10 in K and n, J^T J positive definite, K > 0 away from its bound, chi^2 > 0 and
// SS_tot > 0), then fills the same FitResult as fit_generic through fill_goodness and finish_fit. Returns
// false, leaving *out and `data` untouched, when a condition does not hold or the estimate is not certified:
// the caller then runs fit_generic on `data`. On success data.x and data.y have been moved into out->x and
// out->observed (they are the result's; a copy of 2 x n doubles per fit saved).
bool fit_power_law_full(const std::string& model_name, const std::vector<Parameter>& parameters,
                        DataSet& data, const FitOptions& options, FitResult* out);

// Flags at_bound on varying parameters (within 1e-8 relative of a finite bound) and adds warnings.
void flag_bounds(FitResult& fit);

// Spearman's rank correlation of (x, y) with average ranks for ties; NaN when fewer than 3 points or either
// variable is constant.
double spearman_rho(const std::vector<double>& x, const std::vector<double>& y);
// One-sided p value of H0 "no increasing association" against rho > 0 for n points: Student t with n - 2
// degrees of freedom on t = rho sqrt((n - 2) / (1 - rho^2)) (the approximation scipy.stats.spearmanr uses).
double spearman_p_increasing(double rho, std::size_t n);

// Least-squares line y = c0 + c1 x; returns false if fewer than 2 distinct x.
bool line_fit(const std::vector<double>& x, const std::vector<double>& y, double* c0, double* c1);
// Log-log line through the points with x > 0 and y > 0: y = exp(c0) x^c1. Returns false if not possible.
bool loglog_fit(const std::vector<double>& x, const std::vector<double>& y, double* c0, double* c1);

// ---- The fast path's hand-written gradients (paper_models.cpp) ----------------------------------------
// d value / d p of a registry model (models::ModelDefinition), in its parameter order, written out by hand
// because they are cheaper than automatic differentiation; each is checked against the definition's Ceres
// autodiff gradient (ModelDefinition::gradient) in tests/calibration/test_autodiff_gradients.cpp.
using HandGradient = void (*)(double z, const double* p, const models::PointInputs& in, double* dvalue_dp);
// The hand gradient of a definition, or nullptr when it has none (the fits then use its autodiff gradient).
HandGradient hand_gradient(const models::ModelDefinition& model);

}  // namespace terrafit::calibration::detail
