// Virtual bulk tests (docs/dem-bulk-tests.md): the angle estimator on synthetic surfaces, the density rule on a
// lattice, the open-side / finite-floor / body-removal pieces of the DEM, and a tiny real drawing-plate run.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "terrafit/dem/bed.h"
#include "terrafit/dem/bulk.h"
#include "terrafit/dem/system.h"
#include "terrafit/error.h"

using namespace terrafit::dem;

namespace {
constexpr double kPi = 3.14159265358979323846;
const double kTan30 = std::tan(30.0 * kPi / 180.0);

// Spheres (radius 1 mm) filling the region under the surface z = h(s) with random positions, the topmost of each
// column touching the surface: the profile's columns then see the surface itself.
template <typename Surface, typename Place>
std::vector<SurfaceSphere> fill_under(Surface h, Place place, int n, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<SurfaceSphere> out;
  const double r = 1e-3;
  for (int k = 0; k < n; ++k) {
    const auto [x, y, s] = place(u(rng), u(rng));
    const double top = h(s);
    // Most spheres lie somewhere below the surface, every fourth just under it (its top on the surface).
    const double z = k % 4 == 0 ? top - r : top - r - u(rng) * std::max(0.0, top - 2 * r);
    out.push_back({Vec3(x, y, z), r});
  }
  return out;
}
}  // namespace

TEST(BulkAngle, EstimatorRecoversAThirtyDegreePlane) {
  // Plane falling from 57.7 mm at x = 0 to 0 at x = 100 mm, 40 mm wide.
  const double L = 0.1, W = 0.04;
  auto h = [&](double x) { return (L - x) * kTan30; };
  auto place = [&](double a, double b) { return std::tuple<double, double, double>{a * L, b * W, a * L}; };
  const auto spheres = fill_under(h, place, 20000, 7);
  const auto prof = profile_along_x(spheres, 0.0, L, 0.0, W, 3e-3);
  const SlopeFit f = fit_surface_slope(prof, 0.005, 0.095, 1e-3);
  EXPECT_NEAR(f.angle_deg, 30.0, 0.5);
  EXPECT_LT(f.angle_se_deg, 0.5);
  EXPECT_GE(f.n, 25u);
  EXPECT_LT(f.slope, 0.0);
}

TEST(BulkAngle, EstimatorRecoversAThirtyDegreeCone) {
  // Cone of base radius 50 mm about (0, 0): the radial profile.
  const double R = 0.05;
  auto h = [&](double r) { return (R - r) * kTan30; };
  auto place = [&](double a, double b) {
    const double r = R * std::sqrt(a), ph = 2 * kPi * b;
    return std::tuple<double, double, double>{r * std::cos(ph), r * std::sin(ph), r};
  };
  const auto spheres = fill_under(h, place, 40000, 8);
  const auto prof = profile_radial(spheres, 0.0, 0.0, R, 3e-3);
  const SlopeFit f = fit_surface_slope(prof, 0.006, 0.045, 1e-3);
  EXPECT_NEAR(f.angle_deg, 30.0, 0.5);
}

TEST(BulkAngle, TooFewSlopeBinsIsASolverError) {
  std::vector<ProfileBin> p = {{0.001, 0.01, 1}, {0.002, 0.009, 1}, {0.003, std::nan(""), 0}};
  EXPECT_THROW(fit_surface_slope(p, 0.0, 1.0, 0.0), terrafit::SolverError);
}

TEST(BulkDensity, SimpleCubicLatticeGivesPiOverSixTimesSolidDensityExactly) {
  SystemOptions o;
  o.particle = {2650.0, 5.0e6, 0.3};
  o.dt = 1e-6;
  o.skin = 1e-4;
  System sys(o);
  const double d = 2e-3;
  const int n = 8, m = 9;
  for (int k = 0; k < m; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) sys.add_sphere(0.5 * d, Vec3((i + 0.5) * d, (j + 0.5) * d, (k + 0.5) * d));
  const double lx = n * d, surface = m * d;
  // The core (2 diameters from walls, floor and surface) is tiled by whole lattice cells.
  EXPECT_NEAR(measure_packing_fraction(sys, lx, lx, surface), kPi / 6.0, 1e-12);
  EXPECT_NEAR(measure_bulk_density(sys, lx, lx, surface), 2650.0 * kPi / 6.0, 1e-8);
  // Shifted by a third of a cell the core (still five whole periods a side) cuts spheres: their shares are
  // sampled, still close.
  System shifted(o);
  for (int k = 0; k < m; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        shifted.add_sphere(0.5 * d, Vec3((i + 0.5 + 1.0 / 3) * d, (j + 0.5 + 1.0 / 3) * d, (k + 0.5 + 1.0 / 3) * d));
  EXPECT_NEAR(measure_packing_fraction(shifted, lx + d, lx + d, surface) / (kPi / 6.0), 1.0, 0.005);
}

TEST(BulkDem, RemovedBodiesLeaveTheOthersAndTheirContactsIntact) {
  SystemOptions o;
  o.particle = {2650.0, 5.0e6, 0.3};
  o.dt = 0.2 * rayleigh_time(1e-3, o.particle);
  o.skin = 2e-4;
  System a(o), b(o);
  for (System* s : {&a, &b}) {
    s->walls().sides = false;
    for (int i = 0; i < 4; ++i) s->add_sphere(1e-3, Vec3(0.0025 * i, 0.0, 1e-3 + 0.0019 * (i % 2)));
  }
  // A far-away extra body in b, removed after some steps: the rest must move exactly as in a.
  b.add_sphere(1e-3, Vec3(0.5, 0.5, 0.01));
  a.run(500);
  b.run(500);
  std::vector<char> rm = {0, 0, 0, 0, 1};
  EXPECT_EQ(b.remove_bodies(rm), 1u);
  EXPECT_EQ(b.n_bodies(), 4u);
  EXPECT_EQ(b.n_spheres(), 4u);
  a.run(500);
  b.run(500);
  for (std::size_t k = 0; k < 4; ++k) EXPECT_LT((a.body_position(k) - b.body_position(k)).norm(), 1e-12);
  EXPECT_EQ(b.remove_bodies_below(-1.0), 0u);
}

TEST(BulkDem, GrainsFallPastTheFloorEdgeAndUnderALiftedPlate) {
  SystemOptions o;
  o.particle = {2650.0, 5.0e6, 0.3};
  o.dt = 0.2 * rayleigh_time(1e-3, o.particle);
  o.skin = 2e-4;
  System sys(o);
  Walls& w = sys.walls();
  w.x_max = w.y_max = 0.01;
  w.floor_x_max = 0.01;
  sys.add_sphere(1e-3, Vec3(0.005, 0.005, 1e-3));           // on the floor
  sys.add_sphere(1e-3, Vec3(0.0095, 0.005, 0.0011), Vec3(1.0, 0, 0));  // pushed against the plate
  sys.run(static_cast<std::size_t>(0.01 / sys.dt()));
  EXPECT_LT(sys.body_position(1).x(), 0.01);  // the plate (bottom at 0) holds it
  w.x_max_bottom_z = 0.003;                   // lifted: the gap under it is wider than the grain
  sys.set_body_velocity(1, Vec3(0.3, 0, 0));
  sys.run(static_cast<std::size_t>(0.1 / sys.dt()));
  EXPECT_GT(sys.body_position(1).x(), 0.01);
  EXPECT_LT(sys.body_position(1).z(), -1e-3);  // past the floor's edge
  EXPECT_NEAR(sys.body_position(0).z(), 1e-3, 1e-4);
  EXPECT_EQ(sys.remove_bodies_below(-1e-3), 1u);
  EXPECT_EQ(sys.n_bodies(), 1u);
}

namespace {
// Spheres only, one coarse size (5-6 mm after scaling), a 60 x 20 x 50 mm drawing-plate box: ~350 grains. The
// walls keep the preset's particle-steel friction (a frictionless floor would let grains slide for ever).
Scenario tiny_plate(double friction, double rolling) {
  Scenario s = Scenario::preset("circular", "quartz-sand-3");
  s.shape = ShapeMix::kSpheres;
  s.sand.size_scale = 2.0;
  s.sand.size_distribution = {{2.5e-3, 3.0e-3, 1.0}};
  s.sand.min_diameter_m = 0.0;
  s.sand.particle_particle.friction = friction;
  s.sand.particle_particle.rolling_friction = rolling;
  s.bed.min_settle_time_s = 0.05;
  s.bed.max_settle_time_s = 4.0;  // frictionless grains take ~1.7 s to stop
  s.numerics.threads = 1;
  return s;
}
BulkTestOptions tiny_plate_options() {
  BulkTestOptions o;
  o.method = BulkMethod::kDrawingPlate;
  o.plate_box_x_m = 0.06;
  o.plate_box_y_m = 0.02;
  o.plate_fill_height_m = 0.05;
  o.plate_speed_m_per_s = 0.3;
  return o;
}
}  // namespace

// Measured (seed 3): frictional (mu 0.5, mu_r 0.2) 22.7 deg with 255 of 346 grains left; frictionless 13.6 deg
// with 109 left.
TEST(BulkDem, FrictionlessSpheresLeaveAMuchFlatterSlopeThanFrictionalOnes) {
  const BulkTestOptions o = tiny_plate_options();
  const BulkTestResult rough = run_bulk_test(tiny_plate(0.5, 0.2), o, 3);
  const BulkTestResult smooth = run_bulk_test(tiny_plate(0.0, 0.0), o, 3);
  EXPECT_LT(smooth.fit.angle_deg, 0.75 * rough.fit.angle_deg)
      << "frictionless " << smooth.fit.angle_deg << " deg, frictional " << rough.fit.angle_deg << " deg";
  EXPECT_LT(smooth.bodies_final, 0.6 * rough.bodies_final);
  EXPECT_LT(rough.bodies_final, rough.bodies_initial);
  EXPECT_EQ(rough.bodies_initial, smooth.bodies_initial);  // the same bed seed: the same grains
}

// A finite floor is a sheet: a sphere that has sunk below half its radius at the edge (as a clump's member
// swinging back under it) is not shot upwards by the deep overlap; on the closed box's floor it would be.
TEST(BulkDem, AFiniteFloorDoesNotPushBackASphereThatWentPastItsEdge) {
  SystemOptions o;
  o.particle = {2650.0, 5.0e6, 0.3};
  o.dt = 0.2 * rayleigh_time(1e-3, o.particle);
  o.skin = 2e-4;
  System ledge(o), closed(o);
  ledge.walls().sides = closed.walls().sides = false;
  ledge.walls().floor_x_max = 0.01;
  for (System* s : {&ledge, &closed}) s->add_sphere(1e-3, Vec3(0.0095, 0.0, 0.3e-3));
  ledge.step();
  closed.step();
  EXPECT_LE(ledge.body_velocity(0).z(), 0.0);
  EXPECT_GT(closed.body_velocity(0).z(), 0.1);
}

TEST(BulkAngle, ALayerOfGrainsIsNotAHeapAndIsRefusedNotReportedAsAnAngle) {
  // A 7-degree "slope" over 30 mm rises 3.7 mm: less than 3 mean diameters of 2 mm grains (6 mm), so no angle of
  // stability; the same line over 60 mm (7.4 mm) is a heap's slope.
  auto line_profile = [](double length_m) {
    std::vector<ProfileBin> p;
    for (int i = 0; i < 30; ++i) {
      const double s = (i + 0.5) * length_m / 30;
      p.push_back({s, 0.01 - std::tan(7.0 * 3.14159265358979 / 180.0) * s, 5});
    }
    return p;
  };
  const SlopeFit short_fit = fit_surface_slope(line_profile(0.03), 0.0, 0.03, -1.0);
  EXPECT_NEAR(short_fit.angle_deg, 7.0, 1e-6);
  EXPECT_NE(heap_problem(short_fit, 0.002).find("not a heap's slope"), std::string::npos);
  const SlopeFit long_fit = fit_surface_slope(line_profile(0.06), 0.0, 0.06, -1.0);
  EXPECT_EQ(heap_problem(long_fit, 0.002), "");
}

TEST(BulkAngle, ABedThatStoodIsNotAnAngleTheFaceMustCollapseBelowHalfItsHeight) {
  // A 40 mm bed, floor edge at 60 mm: half its height is 20 mm. A 33-degree slope that meets the floor at the edge
  // collapsed; a 15-degree crest from 40 mm ends 40 - 60 tan 15 = 23.9 mm above the edge: the bed stood (the
  // drawing plate at static 0.65, rolling 0.15 in docs/dem-calibration.md).
  auto line = [](double z0, double deg) {
    std::vector<ProfileBin> p;
    for (int i = 0; i < 12; ++i) {
      const double s = 0.0057 + i * 0.004;  // 12 bins over 44 mm
      p.push_back({s, z0 - std::tan(deg * 3.14159265358979 / 180.0) * s, 5});
    }
    return p;
  };
  const double t33 = std::tan(33.0 * 3.14159265358979 / 180.0);
  const SlopeFit slope = fit_surface_slope(line(0.06 * t33, 33.0), 0.0, 0.051, -1.0);
  EXPECT_NEAR(slope.intercept + slope.slope * 0.06, 0.0, 1e-12);
  EXPECT_EQ(runout_problem(slope, 0.06, 0.02), "");
  const SlopeFit crest = fit_surface_slope(line(0.04, 15.0), 0.0, 0.051, -1.0);
  EXPECT_EQ(heap_problem(crest, 0.0038), "");  // it rises 11.8 mm: enough to pass the layer rule
  const std::string why = runout_problem(crest, 0.06, 0.02);
  EXPECT_NE(why.find("the bed stood"), std::string::npos) << why;
  EXPECT_NE(why.find("23.9"), std::string::npos) << why;
}
