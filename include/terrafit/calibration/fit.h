// The calibration engine: nonlinear least squares on Ceres with statistics a statistician would sign.
// Options are plain structs with documented defaults and a validator; results are plain data with a brief
// and a full (lmfit-style) report and a JSON form that round-trips (it is the input of `terrafit predict`).
#pragma once

#include <Eigen/Dense>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "terrafit/geometry/foot.h"
#include "terrafit/io/curve.h"
#include "terrafit/models/models.h"

namespace terrafit::calibration {

inline constexpr double kInf = std::numeric_limits<double>::infinity();
inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// A named fit parameter (lmfit's Parameter): the start value, whether it varies, bounds, unit; after the fit
// its estimate, standard error and 95 % confidence interval.
struct Parameter {
  std::string name;
  double value = 0.0;
  bool vary = true;
  double min = -kInf;
  double max = kInf;
  std::string unit;            // e.g. "Pa m^-n"
  double stderr_ = kNaN;       // standard error (NaN if fixed or not estimable)
  double ci95_low = kNaN;      // value -/+ t(0.975, dof) * stderr
  double ci95_high = kNaN;
  bool at_bound = false;       // estimate within 1e-8 (relative) of min or max
};

enum class LossKind { kNone, kHuber, kCauchy };
std::string_view to_string(LossKind kind);
LossKind loss_kind_from_string(std::string_view name);  // "none", "huber", "cauchy"

enum class WeightKind { kNone, kSd };
std::string_view to_string(WeightKind kind);
WeightKind weight_kind_from_string(std::string_view name);  // "none", "sd"

struct FitOptions {
  // Weights 1/sigma^2 from the curve's per-point SD (requires sd_N / sd_Pa). With kNone all points weigh 1.
  WeightKind weights = WeightKind::kNone;
  // With SD weights, treat the SDs as absolute (covariance not rescaled by reduced chi^2). Default false:
  // SDs of a mean of 5 repeats are estimates, so the covariance is scaled, as lmfit/scipy do by default.
  bool absolute_sigma = false;
  // Robust loss on the (weighted) residuals; scale in the residuals' units (0 = automatic: 1.345 (Huber) or
  // 2.385 (Cauchy) times 1.4826 MAD of the least-squares residuals).
  LossKind loss = LossKind::kNone;
  double loss_scale = 0.0;
  int max_iterations = 200;
  // Ceres stopping rules. The relative cost change is quadratic in the parameter error and, on noisy data
  // (large cost), tiny: 1e-15 stopped a 240-point fit with 8 % noise 2e-8 (relative) short of its optimum.
  // 1e-18, below rounding, leaves the decision to the parameter-step rule (relative step <
  // parameter_tolerance): estimates are good to ~1e-11 relative (test FastFullStatistics.*).
  double function_tolerance = 1e-18;
  double parameter_tolerance = 1e-12;
  double gradient_tolerance = 1e-14;
  // fit_pressure_sinkage (and so fit_model / `terrafit fit --model pressure-sinkage`) may use the power-law
  // fast path: TinySolver plus a Gauss-Newton certificate, then the same statistics (docs/statistics.md,
  // "Fast path"). It is used only unweighted, without robust loss, and when it certifies its estimate; false
  // forces the general Ceres path (tests and benchmarks compare the two). The same switch lets fit_revised
  // with ZtMode::kAuto solve its Z_t profile's nodes on their 2 x 2 normal equations (docs/statistics.md,
  // "Revised model, --zt auto"); false sends every node through the general engine.
  bool allow_fast_path = true;
  // Returns false and fills *error if an option is out of range.
  bool IsValid(std::string* error) const;
};

// The typed solver status: how the solver stopped. A tolerance was met (converged), the iteration or time
// limit stopped it, it failed (non-finite residuals or Jacobian, a numerical failure of the linear algebra),
// or there was nothing to solve (no varying parameter). Callers decide on this, never on
// FitStatistics::message (text for humans). Two outcomes are deliberately not values here: bad input (too few
// points, a non-finite value, a curve without force or pressure) throws InputError before any solve, and a
// parameter set the data cannot identify is FitStatistics::covariance_ok == false (the solver may well have
// converged).
enum class Termination { kConverged, kIterationLimit, kFailure, kNothingToSolve };
// "converged", "iteration-limit", "failure", "nothing-to-solve"; the inverse throws InputError naming them.
std::string_view to_string(Termination t);
Termination termination_from_string(std::string_view name);
// The estimate is the solver's answer: kConverged, or kNothingToSolve (the given values are the answer).
constexpr bool is_converged(Termination t) {
  return t == Termination::kConverged || t == Termination::kNothingToSolve;
}

struct FitStatistics {
  int n_points = 0;
  int n_varying = 0;
  int dof = 0;                    // n_points - n_varying
  double chi2 = kNaN;             // sum of squared (weighted) residuals
  double reduced_chi2 = kNaN;     // chi2 / dof
  double r2 = kNaN;               // 1 - SS_res / SS_tot (unweighted, in the data's units)
  double adj_r2 = kNaN;
  double rmse = kNaN;             // sqrt(SS_res / n) in the fitted quantity's unit
  double aic = kNaN;              // n ln(chi2/n) + 2k
  double aicc = kNaN;             // aic + 2k(k+1)/(n-k-1)
  double bic = kNaN;              // n ln(chi2/n) + k ln n
  double durbin_watson = kNaN;    // sum (e_i - e_{i-1})^2 / sum e_i^2 ; ~2 for independent residuals
  double runs_z = kNaN;           // Wald-Wolfowitz runs test on residual signs: z score
  double runs_p = kNaN;           // two-sided p value
  bool converged = false;         // is_converged(termination); both are set together by detail::finish_fit
  Termination termination = Termination::kFailure;
  bool fast_path = false;  // solved by the power-law fast path (TinySolver + certificate)
  int iterations = 0;
  bool covariance_scaled = true;  // covariance multiplied by reduced chi^2 (false with absolute SDs)
  bool covariance_ok = false;     // J^T J invertible and well conditioned
  std::string method = "Levenberg-Marquardt (Ceres)";
  std::string message;            // solver's termination message
};

// Everything a fit produces. Plain data: JSON round-trips; report() is the lmfit-style text.
struct FitResult {
  std::string model;              // models::to_string(kind) or a custom name for generic fits
  std::string target;             // fitted quantity: "pressure_Pa", "force_N" or "area_m2"
  std::string x_name = "depth_m";
  std::vector<Parameter> parameters;
  Eigen::MatrixXd covariance;     // over the varying parameters, in `parameters` order
  Eigen::MatrixXd correlation;
  FitStatistics statistics;
  std::vector<double> x, observed, fitted, residuals;  // residual = observed - fitted (unweighted)
  std::vector<double> sigma;      // per-point sigma used for weights (empty if unweighted)
  std::vector<int> group;         // curve index per point in joint fits (empty for single-curve fits)
  std::vector<std::string> group_names;
  std::vector<std::string> warnings;
  nlohmann::json context;         // foot, medium, source file, zt mode, ... (free-form, round-trips)
  // Reasons a JSON document gave for usable = false (statistics.unusable_reasons) when it was read back; kept
  // so that a file written as not usable stays not usable even if its reasons cannot be recomputed.
  std::vector<std::string> recorded_unusable_reasons;

  const Parameter& param(std::string_view name) const;  // throws InputError if absent
  double value(std::string_view name) const { return param(name).value; }
  // Usable = no reason below: converged, covariance estimable, no varying parameter at a bound or non-finite,
  // R^2 >= 0, and for a load law (target force_N or pressure_Pa) an exponent n > 0 (n + b > 0 for the revised
  // model's first piece) and an observed load that increases with depth (one-sided Spearman rank test at
  // 2.5 %). One sentence per failed criterion, in that order; rules and their reasons: docs/statistics.md.
  std::vector<std::string> unusable_reasons() const;
  bool usable() const { return unusable_reasons().empty(); }
  std::string why_not_usable() const;  // unusable_reasons() joined by "; " (empty when usable)
  std::string brief_report() const;
  std::string full_report() const;
  nlohmann::json to_json() const;
  static FitResult from_json(const nlohmann::json& j);  // throws InputError on a malformed document
};

// ---- Generic engine ------------------------------------------------------------------------------------
// Data for a (possibly joint) fit: point i belongs to curve group[i] (all 0 for a single curve).
struct DataSet {
  std::vector<double> x, y;
  std::vector<double> sigma;  // empty = unweighted
  std::vector<int> group;     // empty = one group
  std::vector<std::string> group_names;
};
// Model value at x for a group, given all parameters (fixed ones included) in `parameters` order.
using ModelValue = std::function<double(double x, int group, const double* p)>;
// d value / d p_k for every parameter (fixed ones may be left 0). Empty = central finite differences.
using ModelGradient = std::function<void(double x, int group, const double* p, double* dvalue_dp)>;

FitResult fit_generic(const std::string& model_name, std::vector<Parameter> parameters, const DataSet& data,
                      const ModelValue& value, const ModelGradient& gradient, const FitOptions& options);

// Evaluate a fitted generic model's 95 % confidence band at xq by the delta method:
// y(xq) +/- t(0.975, dof) sqrt(g^T C g), g = dy/dp at the estimate.
struct Band { std::vector<double> x, y, low, high; };
Band confidence_band(const FitResult& fit, const std::vector<double>& xq, const ModelValue& value,
                     const ModelGradient& gradient, int group = 0);

// ---- The paper's models -------------------------------------------------------------------------------
enum class ZtMode { kFixed, kAuto };  // revised model breakpoint: fixed (default: foot thickness) or fitted
struct ModelOptions {
  FitOptions fit;
  ZtMode zt_mode = ZtMode::kFixed;
  double zt_m = kNaN;                 // fixed breakpoint [m]; NaN = foot thickness
  // Area law for the revised model: fitted to the foot's exact A(Z) (default) or given here.
  double area_a = kNaN, area_b = kNaN;
};

// Bernstein-Goriatchkin P = K Z^n fitted to pressure P = F / A(Z) (uses pressure_Pa if the curve has it,
// else force_N / foot.cross_section_m2). Parameters K [Pa m^-n], n [-].
FitResult fit_pressure_sinkage(const Curve& curve, const geometry::Foot& foot, const ModelOptions& options = {});
// fit_pressure_sinkage of every curve on the same foot, on `threads` std::threads (>= 1; at most one per
// curve), each with the full statistics, identical to fit_pressure_sinkage's (the same code, curve by curve);
// out[i] belongs to curves[i]. The InputError of the first failing curve (in input order) is rethrown after
// every thread has finished; no further curves are started once one has failed.
std::vector<FitResult> fit_pressure_sinkage_batch(const std::vector<Curve>& curves, const geometry::Foot& foot,
                                                  const ModelOptions& options, int threads);
// A = a Z^b fitted to the foot's exact A(Z) on (0, Z_t] (n_points samples), Table 5's analogue.
FitResult fit_area_law(const geometry::Foot& foot, int n_points = 200, const ModelOptions& options = {});
// A = a Z^b fitted to measured areas.
FitResult fit_area_law(const std::vector<double>& depth_m, const std::vector<double>& area_m2,
                       const ModelOptions& options = {});
// Revised force model (Table 6) fitted to force_N. Curved feet: parameters K, n (fitted), a, b (fixed from
// the area fit), Z_t (fixed or profiled then refined). Flat feet: F = K A Z^n.
FitResult fit_revised(const Curve& curve, const geometry::Foot& foot, const ModelOptions& options = {});
// Bekker fitted jointly over plates of several widths: curves[i] with plate width widths_m[i] [m].
// Parameters k_c [N m^-(n+1)], k_phi [N m^-(n+2)], n [-].
FitResult fit_bekker(const std::vector<Curve>& curves, const std::vector<double>& widths_m,
                     const ModelOptions& options = {});
// Replicates of one test sharing K and n (pressure-sinkage), each replicate a group.
FitResult fit_replicates_joint(const std::vector<Curve>& replicates, const geometry::Foot& foot,
                               const ModelOptions& options = {});
// Several feet on one sand sharing the soil's K and n, each with its own exact A(Z): F_i = K A_i(Z) Z^n.
FitResult fit_feet_joint(const std::vector<Curve>& curves, const std::vector<geometry::Foot>& feet,
                         const ModelOptions& options = {});
// Parameters of the results (names, order, units, bounds, start rules): each model's definition in the
// registry, models::definition(kind).parameters (include/terrafit/models/<model>.h), e.g. pressure-sinkage
// K [Pa m^-n], n [-]; revised (curved) K, n, a (fixed), b (fixed), Z_t [m]; bekker k_c, k_phi, n.
// Dispatch on the model kind (what `terrafit fit --model` calls). kArea fits measured areas F/P when the
// curve has both force and pressure, else the foot's exact A(Z). kBekker throws (needs several widths).
FitResult fit_model(models::ModelKind kind, const Curve& curve, const geometry::Foot& foot,
                    const ModelOptions& options = {});

// Evaluate a paper-model FitResult (model + parameters + context.foot) at depth z, in its target's unit.
double evaluate(const FitResult& fit, double z_m);
// 95 % confidence band of a paper-model fit at the given depths (delta method).
Band confidence_band(const FitResult& fit, const std::vector<double>& z_m);
// The same for one group of a joint fit: the plate widths_m[group] of a Bekker fit, the foot feet[group] of a
// joint feet fit (group 0 = the single curve otherwise). Throws InputError for a group the fit does not have.
double evaluate(const FitResult& fit, double z_m, int group);
Band confidence_band(const FitResult& fit, const std::vector<double>& z_m, int group);

// Start values of a power law y = c x^e: the least-squares line through (ln x, ln y) over the points with
// x > 0 and y > 0 (c = 1, e = 1 if there are fewer than two such points). Returns {c, e}.
std::pair<double, double> guess_power_law(const std::vector<double>& x, const std::vector<double>& y);

}  // namespace terrafit::calibration
