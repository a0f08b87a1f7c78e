// Calibration of a sand's particle-particle static and rolling friction against its measured angle of
// stability and bulk density (issue 19, part 2; docs/dem-calibration.md), as the seed paper calibrated Table 3
// against Table 2 (Han et al., Energies 2020, 13, 1867, Sec. 2.2) -- but for the particles actually simulated
// (coarse graining and clump shapes included).
//
// Method: a response surface (design of experiments; Box & Wilson 1951; for DEM calibration e.g. Rackl & Hanley,
// Powder Technol. 2017; Richter et al., Powder Technol. 2020). The bulk test runs on a 3 x 3 face-centred design
// over the (static, rolling) box, `replicates` bed seeds per point; a full quadratic in the coded variables is
// fitted by least squares to the angles and to the densities, with its covariance and a lack-of-fit test; the
// calibrated set minimises chi^2 = sum_q ((q(x) - q*) / sigma_q(x))^2 over the box, where sigma_q^2 is the
// surface's prediction variance plus the target's measured variance (Table 2's SD); its interval comes from
// refitting that choice on surfaces drawn from the coefficients' sampling distribution. Every set whose angle
// matches the target (chi^2_angle <= 3.84, 95 %) is reported as the non-uniqueness region. The set is then run
// again on new bed seeds and the measured angle and density are reported beside the targets.
//
//   terrafit::study::CalibrationOptions o;                       // sand 3, drawing plate, Table 2 targets
//   auto base = terrafit::dem::Scenario::preset("circular", "quartz-sand-3");
//   auto r = terrafit::study::run_calibration(base, o, "cal_sand3");   // r.static_friction, r.rolling_friction
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "terrafit/dem/bulk.h"
#include "terrafit/dem/scenario.h"

namespace terrafit::study {

struct CalibrationOptions {
  dem::BulkMethod method = dem::BulkMethod::kDrawingPlate;  // drawing-plate (angle and density) or funnel (angle)
  // Targets and their measured SDs: NaN = Table 2 of the paper for the scenario's sand and method. [deg], [kg/m^3]
  double target_angle_deg = std::numeric_limits<double>::quiet_NaN();
  double target_angle_sd_deg = std::numeric_limits<double>::quiet_NaN();
  double target_density_kg_m3 = std::numeric_limits<double>::quiet_NaN();
  double target_density_sd = std::numeric_limits<double>::quiet_NaN();
  bool use_density = true;  // the second quantity that narrows the angle's contour (drawing plate only)
  // The box searched [-]. Default: it holds Table 3's values of all three sands (static 0.2-1.16, rolling 0-0.2)
  // with a margin, so that no sand's published set is excluded a priori.
  double static_lo = 0.1, static_hi = 1.2, rolling_lo = 0.0, rolling_hi = 0.3;
  int replicates = 2;          // bed seeds per design point (>= 2: the lack-of-fit test needs pure error)
  int verify_replicates = 3;   // bed seeds of the confirmation runs at the calibrated set (0 = none)
  std::uint64_t seed = 1;      // design replicate k uses seed + k at every point (common random numbers);
                               // confirmation run k uses seed + 1000 + k (beds the surfaces never saw)
  int draws = 400;             // surfaces drawn for the calibrated set's interval
  dem::BulkTestOptions test;   // geometry of the bulk test (its method is set from `method`)
  bool IsValid(std::string* error) const;
};

// What one bulk-test run gave: the angle [deg] and the bed's bulk density [kg/m^3] (NaN when not measured), or
// why it gave no angle (`problem`, e.g. no heap: dem::heap_problem); such a run is reported and not fitted.
struct BulkOutcome {
  double angle_deg = std::numeric_limits<double>::quiet_NaN();
  double density_kg_m3 = std::numeric_limits<double>::quiet_NaN();
  std::string problem;
  double cpu_seconds = 0.0;
};
// Runs one bulk test with the given particle-particle static and rolling friction on bed seed `seed`.
using BulkEvaluator = std::function<BulkOutcome(double static_friction, double rolling_friction, std::uint64_t seed)>;
// The DEM's evaluator: dem::run_bulk_test on `base` with the two frictions set.
BulkEvaluator dem_bulk_evaluator(const dem::Scenario& base, const dem::BulkTestOptions& test);

struct CalibrationRun {
  std::string key;             // cache file stem, "p<point>_r<k>" or "verify_r<k>"
  double static_friction = 0.0, rolling_friction = 0.0;
  std::uint64_t seed = 0;
  BulkOutcome outcome;
  bool cached = false;
};

// y = b0 + b1 u + b2 v + b3 u^2 + b4 v^2 + b5 u v in the coded variables u, v in [-1, 1], fitted by ordinary least
// squares; cov = s^2 (X^T X)^-1 with s^2 = SSE / (N - 6). Lack of fit (replicated points): F = (SS_lof / df_lof) /
// (SS_pe / df_pe), SS_pe the scatter about each point's mean (df_pe = N - points), SS_lof = SSE - SS_pe.
struct QuadraticSurface {
  std::array<double, 6> b{};
  std::array<std::array<double, 6>, 6> cov{};
  double residual_sd = 0.0, r2 = 0.0;
  int n = 0, points = 0;
  double lof_F = 0.0, lof_p = 1.0;  // NaN/1 when there is no pure error or no lack-of-fit dof
  double value(double u, double v) const;
  double se(double u, double v) const;  // standard error of the fitted mean at (u, v)
};
// Throws SolverError with fewer than 7 observations or fewer than 6 distinct points (the surface is not identified).
QuadraticSurface fit_quadratic_surface(const std::vector<double>& u, const std::vector<double>& v,
                                       const std::vector<double>& y);

// The choice on fitted surfaces: the grid point (u, v) of [-1, 1]^2 minimising chi^2 (header comment); without a
// density surface (nullptr), chi^2 of the angle alone is flat along its contour and ties are broken by the coded
// distance to `prior` (the preset's Table 3 set): the least change from the published calibration.
struct SurfaceChoice {
  double u = 0.0, v = 0.0, chi2 = 0.0;
};
SurfaceChoice choose_on_surfaces(const QuadraticSurface& angle, double angle_target, double angle_sd,
                                 const QuadraticSurface* density, double density_target, double density_sd,
                                 std::array<double, 2> prior_uv, int grid = 201);

struct CalibrationResult {
  std::string sand, method, shape;
  double size_scale = 1.0;
  double target_angle_deg = 0.0, target_angle_sd_deg = 0.0, target_density_kg_m3 = 0.0, target_density_sd = 0.0;
  bool density_used = false;
  std::array<double, 4> box{};  // static lo, hi, rolling lo, hi [-]
  std::vector<CalibrationRun> design, verification;
  QuadraticSurface angle, density;
  // The calibrated set, its 95 % interval over the drawn surfaces, and the surfaces' values there.
  double static_friction = 0.0, rolling_friction = 0.0;
  double static_lo95 = 0.0, static_hi95 = 0.0, rolling_lo95 = 0.0, rolling_hi95 = 0.0;
  double predicted_angle_deg = 0.0, predicted_density_kg_m3 = 0.0;
  // Non-uniqueness: the sets whose predicted angle matches the target within 95 % (chi^2_angle <= 3.84): their
  // range in each friction, their share of the box, and the contour angle = target (static for each rolling).
  double match_static_min = 0.0, match_static_max = 0.0, match_rolling_min = 0.0, match_rolling_max = 0.0;
  double match_share = 0.0;
  std::vector<std::array<double, 2>> contour;  // (static, rolling) [-]
  // Confirmation on new seeds: mean, SD and the 95 % t-interval of the measured angle and density.
  double verify_angle_mean = 0.0, verify_angle_lo = 0.0, verify_angle_hi = 0.0;
  double verify_density_mean = 0.0, verify_density_lo = 0.0, verify_density_hi = 0.0;
  double table3_static = 0.0, table3_rolling = 0.0, table3_restitution = 0.0;  // the preset's (Table 3)
  int runs_made = 0, runs_cached = 0;
  double cpu_seconds = 0.0;  // of the runs made now [s]
  // The confirmation resolved the angle: its 95 % interval contains the target angle and reaches at most
  // kAngleResolvedHalfWidthDeg either side of its mean (docs/dem-calibration.md, "Calibrated presets").
  bool angle_resolved() const;
  nlohmann::json to_json() const;  // docs/dem-calibration.md
};

// The half-width of a resolved angle [deg]: a chosen tolerance, a quarter of the ~8 deg span of the angles
// measured over a design's box (sand 3, run 3), not derived from the paper (whose Table 2 SDs are 0.4-1.6 deg).
inline constexpr double kAngleResolvedHalfWidthDeg = 2.0;

using CalibrationProgressFn = std::function<void(int done, int total, const CalibrationRun& run)>;
// Runs the design and the confirmation (each run cached in `dir`/runs as JSON with its inputs: an interrupted
// calibration continues from its finished runs; a cached run with other inputs is run again), fits, chooses and
// confirms. `evaluate` defaults to dem_bulk_evaluator(base, options.test). SolverError when too few runs give
// an angle to fit the surface, or the confirmation gives none; InputError for invalid options.
CalibrationResult run_calibration(const dem::Scenario& base, const CalibrationOptions& options, const std::string& dir,
                                  const CalibrationProgressFn& progress = {}, BulkEvaluator evaluate = {});

}  // namespace terrafit::study
