// Virtual bulk tests (issue 19): the drawing-plate and funnel tests of the angle of stability and the bulk
// density of a settled bed, run in the DEM with a scenario's sand and physics. SI units (angles in degrees).
// Geometry, procedure and the angle estimator: docs/dem-bulk-tests.md. After Han et al., Energies 2020, 13,
// 1867, Sec. 2.2 and Table 2, which calibrated Table 3's particle parameters against these tests.
//
//   auto s = terrafit::dem::Scenario::preset("circular", "quartz-sand-3");   // the foot is not used
//   terrafit::dem::BulkTestOptions o;  o.method = terrafit::dem::BulkMethod::kDrawingPlate;
//   terrafit::dem::BulkTestResult r = terrafit::dem::run_bulk_test(s, o, 1);  // r.fit.angle_deg, r.bulk_density_kg_m3
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "terrafit/dem/scenario.h"
#include "terrafit/dem/system.h"

namespace terrafit::dem {

enum class BulkMethod { kDrawingPlate, kFunnel, kDensity };
std::string_view to_string(BulkMethod m);  // "drawing-plate", "funnel", "density"
BulkMethod bulk_method_from_string(std::string_view s);  // InputError naming the accepted values

// ---- Free-surface profile and the angle estimator -------------------------------------------------------
// One bin of a free-surface profile: position s (x along the box, or distance from the heap's axis) of the bin
// centre [m] and the surface height there [m]: the mean over the bin's columns (cells about one bin wide) of the
// highest sphere top in each column; columns without a sphere are left out, a bin without any has top = NaN.
struct ProfileBin {
  double s = 0.0;
  double top = 0.0;
  std::size_t columns = 0;  // non-empty columns averaged
};
// A sphere as the profile sees it: centre and radius [m].
struct SurfaceSphere {
  Vec3 centre = Vec3::Zero();
  double radius = 0.0;
};
std::vector<SurfaceSphere> surface_spheres(const System& sys);
// Along x: bins [x0 + k w, x0 + (k+1) w) over [x0, x1], columns of width ~w across [y0, y1].
std::vector<ProfileBin> profile_along_x(const std::vector<SurfaceSphere>& spheres, double x0, double x1, double y0,
                                        double y1, double w);
// Radial about the vertical axis through (cx, cy): annuli of width w out to r_max, each cut into sectors of arc
// length ~w (one column each).
std::vector<ProfileBin> profile_radial(const std::vector<SurfaceSphere>& spheres, double cx, double cy, double r_max,
                                       double w);

// Least-squares line top = a + b s over the bins with s in [s_lo, s_hi] and top >= min_top (the sloped part).
// angle = atan |b|; its standard error from the slope's, se_b / (1 + b^2) (delta method) [deg].
struct SlopeFit {
  double angle_deg = 0.0, angle_se_deg = 0.0;
  double slope = 0.0, intercept = 0.0;  // b [-], a [m]
  double s_lo = 0.0, s_hi = 0.0;        // fitted range [m]
  std::size_t n = 0;                    // bins used (>= 3, else SolverError)
  std::vector<ProfileBin> profile;      // every bin
  std::vector<char> used;               // per bin: in the fit
};
SlopeFit fit_surface_slope(const std::vector<ProfileBin>& profile, double s_lo, double s_hi, double min_top);
// A slope is a heap's only when the fitted line rises at least this many mean grain diameters over the bins it
// used: a free surface is rough on the scale of one grain, so a smaller rise cannot be told from a layer of grains.
inline constexpr double kMinHeapRiseDmean = 3.0;  // [-]
// "" when the fit's rise reaches that, else why its angle is not an angle of stability (rise, range, angle).
std::string heap_problem(const SlopeFit& fit, double dmean_m);
// The drawing plate's angle needs the face at the plate to collapse: the fitted line extended to the floor's
// edge (s = edge_s [m]) must end below `max_height_m`, half the bed's initial height (docs/dem-bulk-tests.md,
// "No collapse, no angle"). A line that ends higher describes a bed that stood (a face held by friction and
// rolling resistance, its crest rounded), whose fitted "angle" is the crest's, not an angle of stability.
// "" when the face collapsed, else why not.
std::string runout_problem(const SlopeFit& fit, double edge_s, double max_height_m);

// Table 2 of the seed paper (measured on the real sands): bulk density and angle of stability by the drawing-plate
// and funnel methods, mean +- SD [kg/m^3], [deg]. found = false for a sand that is not one of the three presets.
struct MeasuredBulk {
  bool found = false;
  double density_kg_m3 = 0.0, density_sd = 0.0;
  double plate_deg = 0.0, plate_sd = 0.0;
  double funnel_deg = 0.0, funnel_sd = 0.0;
  double mean_deg = 0.0, mean_sd = 0.0;
};
MeasuredBulk measured_bulk(std::string_view sand);

// ---- The tests -------------------------------------------------------------------------------------------
struct BulkTestOptions {
  BulkMethod method = BulkMethod::kDrawingPlate;
  // Drawing plate: a bed settled in a box [0, box_x] x [0, box_y] filled to fill_height; the side plate at
  // x = box_x is lifted at plate_speed, the grains run out under it over the floor's edge at x = box_x and are
  // deleted once below the floor. [m], [m/s]
  double plate_box_x_m = 0.060, plate_box_y_m = 0.030, plate_fill_height_m = 0.040;
  double plate_speed_m_per_s = 0.2;
  // Funnel: grains drop from a circular orifice (radius, height of its plane above the base) onto a flat disc
  // (the base, radius base_radius) at pour_rate; the cone overfills the disc and the excess falls off its rim.
  // 0 = automatic: orifice radius 1.5 d_max, height base_radius tan 45 deg + 2 d_max; the poured solid volume is
  // pour_excess x the cone on the base at 45 deg. [m], [bodies/s]
  double base_radius_m = 0.040;
  double orifice_radius_m = 0.0, orifice_height_m = 0.0;
  double pour_excess = 1.0;
  double pour_time_s = 0.8;  // the poured bodies enter evenly over this time [s]
  // Density: a bed settled in a box of this size filled to this height (its core is measured). [m]
  double density_box_x_m = 0.050, density_box_y_m = 0.050, density_fill_height_m = 0.040;
  // Profile bins and margins, in mean diameters: bins whose centre is closer than wall_margin_dmean to the back
  // wall (drawing plate) or the heap's axis (funnel), or closer than toe_margin_dmean to the floor's edge (the
  // toe), are not fitted, nor bins lower than min_top_dmean.
  double bin_dmean = 1.0;
  double wall_margin_dmean = 1.5;
  double toe_margin_dmean = 2.0;
  double min_top_dmean = 0.5;
  // Stop: the bed's settle measure (bed.h settle_measure) below the scenario's bed.settle_ke_fraction, at
  // least bed.min_settle_time_s after the plate is out or the pour ends; SolverError after bed.max_settle_time_s.
  bool IsValid(std::string* error) const;
};

// A sphere of the final heap in the picture's plane (x and z of its centre, radius) [m].
struct BulkTestResult {
  BulkMethod method = BulkMethod::kDrawingPlate;
  uint64_t seed = 0;
  SlopeFit fit;                          // angle; empty (n = 0) for the density method
  // Why fit's angle is not an angle of stability ("" = it is: the surface is a heap's slope, heap_problem()).
  // Such a result is never reported as an angle (the CLI stops with exit 1).
  std::string heap_problem;
  double bulk_density_kg_m3 = 0.0;       // core of the settled bed before the test (drawing plate, density)
  double packing_fraction = 0.0;
  std::size_t bodies_initial = 0;        // bodies in the test at its start (poured, for the funnel)
  std::size_t bodies_final = 0;          // left in the heap
  std::size_t spheres_final = 0;
  double sim_time_s = 0.0;               // simulated time of the test (after bed preparation) [s]
  std::size_t steps = 0;                 // time steps, preparation included
  double dt_s = 0.0;
  double wall_seconds = 0.0;
  double domain_x_m = 0.0, domain_z_m = 0.0;  // the picture's extent
  double axis_x_m = 0.0;                 // funnel: the heap's axis (profile s = |x - axis| in the picture)
  std::vector<SurfaceSphere> picture;    // spheres of the final heap (x, z in the picture plane)
};

BulkTestResult run_bulk_test(const Scenario& s, const BulkTestOptions& o, uint64_t seed,
                             const ProgressFn& progress = {});

// SVG side view of the final heap: spheres as circles (x horizontal, z up), the profile's bin tops, the fitted
// line over its range, and the angle in the caption.
std::string bulk_test_svg(const BulkTestResult& r, const std::string& title);

}  // namespace terrafit::dem
