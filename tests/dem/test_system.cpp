// Clump mass properties, energy conservation, neighbour search, foot geometry and bed packing.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <memory>
#include <random>

#include <Eigen/Geometry>

#include "terrafit/dem/bed.h"
#include "terrafit/dem/contact.h"
#include "terrafit/dem/system.h"
#include "terrafit/geometry/foot.h"

using namespace terrafit::dem;

namespace {
constexpr double kPi = 3.14159265358979323846;
}

TEST(Clump, UnionOfTwoSpheresHasTheLensCorrectedVolume) {
  const double r = 0.5, d = 0.6;
  const std::vector<SphereMember> two = {{Vec3(-d / 2, 0, 0), r}, {Vec3(d / 2, 0, 0), r}};
  const MassProperties mp = union_mass_properties(two, 160);
  const double lens = kPi * (4 * r + d) * (2 * r - d) * (2 * r - d) / 12.0;
  const double v = 2 * 4.0 / 3.0 * kPi * r * r * r - lens;
  EXPECT_NEAR(mp.volume / v, 1.0, 2e-3);
  EXPECT_NEAR(mp.centroid.norm(), 0.0, 1e-3);
}

TEST(Clump, TemplateMassPropertiesMatchAFinerIntegration) {
  for (ParticleShape s : {ParticleShape::kStrip, ParticleShape::kPolygon}) {
    const ClumpTemplate t = make_clump_template(s, 96);
    // Members are in the principal frame: a finer integration of the same union must give a diagonal tensor
    // equal to principal_inertia, a centroid at the origin and unit volume-equivalent diameter.
    const MassProperties fine = union_mass_properties(t.members, 200);
    EXPECT_NEAR(fine.volume / (kPi / 6.0), 1.0, 3e-3) << to_string(s);
    EXPECT_LT(fine.centroid.norm(), 2e-3) << to_string(s);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(fine.inertia(k, k) / t.principal_inertia(k), 1.0, 5e-3) << to_string(s);
    const double scale = fine.inertia.diagonal().maxCoeff();
    EXPECT_LT(std::abs(fine.inertia(0, 1)) / scale, 2e-3);
    EXPECT_LT(std::abs(fine.inertia(0, 2)) / scale, 2e-3);
    EXPECT_LT(std::abs(fine.inertia(1, 2)) / scale, 2e-3);
  }
}

TEST(Clump, SphereTemplateAndBodyMassAreExact) {
  const ClumpTemplate t = make_clump_template(ParticleShape::kSphere);
  EXPECT_DOUBLE_EQ(t.principal_inertia.x(), 0.4 * (kPi / 6.0) * 0.25);
  SystemOptions o;
  o.dt = 1e-6;
  System sys(o);
  const double d = 3e-3;
  sys.add_body(make_clump_template(ParticleShape::kPolygon), d, Vec3(0, 0, 0.01), Quat::Identity());
  EXPECT_NEAR(sys.body_mass(0), o.particle.density_kg_m3 * kPi / 6.0 * d * d * d, 1e-15);
}

TEST(Energy, ConservedWithoutDissipation) {
  SystemOptions o;
  o.particle = {2650.0, 5.0e6, 0.3};
  o.wall_material = o.particle;
  o.pp = {1.0, 0.0, 0.0, 0.0};
  o.pw = o.pp;
  o.pf = o.pp;
  o.models.tangential = TangentialModel::kNone;
  o.models.rolling = RollingModel::kNone;
  o.dt = 0.1 * rayleigh_time(1e-3, o.particle);
  o.skin = 0.3e-3;
  System sys(o);
  sys.walls().x_max = sys.walls().y_max = 0.012;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-0.2, 0.2);
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      for (int k = 0; k < 4; ++k)
        sys.add_sphere(1e-3, Vec3(0.0015 + 0.003 * i, 0.0015 + 0.003 * j, 0.0015 + 0.003 * k),
                       Vec3(u(rng), u(rng), u(rng)));
  auto total = [&] { return sys.kinetic_energy() + sys.potential_energy() + sys.elastic_energy(); };
  sys.step();
  const double e0 = total();
  double worst = 0.0;
  for (int n = 0; n < 40; ++n) {
    sys.run(500);
    worst = std::max(worst, std::abs(total() - e0) / e0);
  }
  // Stated tolerance: 0.5 % of the total energy over 20000 steps of 0.1 Rayleigh time.
  EXPECT_LT(worst, 5e-3);
  EXPECT_GT(sys.neighbour_rebuilds(), 1u);
}

TEST(Neighbour, ListEqualsBruteForceSearch) {
  SystemOptions o;
  o.dt = 1e-6;
  o.skin = 0.4e-3;
  o.threads = 2;
  System sys(o);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 0.03), rr(0.4e-3, 1.5e-3);
  for (int i = 0; i < 1500; ++i) sys.add_sphere(rr(rng), Vec3(u(rng), u(rng), u(rng)));
  sys.add_body(make_clump_template(ParticleShape::kPolygon), 3e-3, Vec3(0.015, 0.015, 0.015), Quat::Identity());
  sys.rebuild_neighbours();
  const auto list = sys.neighbour_pairs();
  const auto brute = sys.brute_force_pairs();
  EXPECT_GT(brute.size(), 1000u);
  EXPECT_EQ(list, brute);
}

TEST(Neighbour, EveryContactIsInTheListBetweenRebuilds) {
  SystemOptions o;
  o.particle = {2650.0, 5.0e6, 0.3};
  o.wall_material = o.particle;
  o.dt = 0.2 * rayleigh_time(0.5e-3, o.particle);
  o.skin = 0.3e-3;
  System sys(o);
  sys.walls().x_max = sys.walls().y_max = 0.012;
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.002, 0.010), rr(0.5e-3, 1e-3);
  for (int i = 0; i < 150; ++i) sys.add_sphere(rr(rng), Vec3(u(rng), u(rng), 0.002 + 3 * u(rng)));
  for (int n = 0; n < 30; ++n) {
    sys.run(200);
    const auto list = sys.neighbour_pairs();
    for (std::size_t i = 0; i < sys.n_spheres(); ++i)
      for (std::size_t j = i + 1; j < sys.n_spheres(); ++j) {
        const double d = (sys.sphere_position(i) - sys.sphere_position(j)).norm();
        if (d < sys.sphere_radius(i) + sys.sphere_radius(j)) {
          EXPECT_TRUE(std::binary_search(list.begin(), list.end(), std::make_pair(i, j))) << i << "," << j;
        }
      }
  }
}

TEST(Foot, ClosestPointAgreesWithTheSurfaceHeightOfTheFootGeometry) {
  using terrafit::geometry::Foot;
  using terrafit::geometry::FootShape;
  std::mt19937_64 rng(5);
  for (FootShape shape : {FootShape::kHemispherical, FootShape::kSemicylindrical, FootShape::kRectangular,
                          FootShape::kCircular}) {
    const Foot f = Foot::paper(shape, 0.25);
    std::uniform_real_distribution<double> ux(-0.5 * f.extent_x_m(), 0.5 * f.extent_x_m()),
        uy(-0.5 * f.extent_y_m(), 0.5 * f.extent_y_m());
    // Surface points are at distance 0; points just below the bottom are at the depth below it.
    for (int k = 0; k < 400; ++k) {
      const double x = 0.98 * ux(rng), y = 0.98 * uy(rng);
      const double h = f.surface_height_m(x, y);
      if (!std::isfinite(h)) continue;
      EXPECT_NEAR(foot_closest_point(f, Vec3(x, y, h)).distance, 0.0, 1e-12) << f.name();
      const FootClosest below = foot_closest_point(f, Vec3(x, y, h - 1e-4));
      EXPECT_GT(below.distance, 0.0);
      EXPECT_LE(below.distance, 1e-4 + 1e-12) << f.name();
      EXPECT_LT(foot_closest_point(f, Vec3(x, y, h + 1e-5)).distance, 0.0) << f.name();
    }
    // Brute force: sample the bottom surface densely and compare with points below the foot.
    const int n = 300;
    std::vector<Vec3> pts;
    for (int i = 0; i <= n; ++i)
      for (int j = 0; j <= n; ++j) {
        const double x = (i / double(n) - 0.5) * f.extent_x_m(), y = (j / double(n) - 0.5) * f.extent_y_m();
        const double h = f.surface_height_m(x, y);
        if (std::isfinite(h)) pts.emplace_back(x, y, h);
      }
    std::uniform_real_distribution<double> uz(-0.004, 0.0);
    for (int k = 0; k < 30; ++k) {
      const Vec3 p(0.6 * ux(rng), 0.6 * uy(rng), uz(rng));
      double best = 1e9;
      for (const Vec3& q : pts) best = std::min(best, (p - q).norm());
      const FootClosest c = foot_closest_point(f, p);
      EXPECT_LE(c.distance, best + 1e-9) << f.name();
      EXPECT_NEAR(c.distance, best, 2.0 * f.extent_x_m() / n) << f.name();
      EXPECT_NEAR((p - c.point).norm(), c.distance, 1e-12);
    }
  }
}

TEST(Bed, SettledSpherePackingFractionIsPlausible) {
  Scenario s = Scenario::preset("circular", "quartz-sand-3");
  s.shape = ShapeMix::kSpheres;
  s.sand.particle_particle.friction = 0.3;
  s.sand.particle_particle.restitution = 0.3;
  s.sand.size_scale = 2.0;
  s.sand.size_distribution = {{1.0e-3, 1.5e-3, 1.0}};
  s.sand.min_diameter_m = 0.0;
  s.bed.box_x_m = s.bed.box_y_m = 0.026;
  s.bed.bed_depth_m = 0.016;
  s.intrusion.foot_scale = 0.1;
  s.intrusion.max_depth_m = 0.005;
  s.bed.settle_ke_fraction = 1e-3;
  s.numerics.threads = 1;
  const PreparedBed bed = prepare_bed(s);
  EXPECT_GT(bed.packing_fraction, 0.55);
  EXPECT_LT(bed.packing_fraction, 0.64);
  EXPECT_NEAR(bed.free_surface_z_m, s.bed.bed_depth_m * s.bed.assumed_packing / bed.packing_fraction, 0.004);
}

// Soft spheres (G 5 MPa) of 0.5 mm and up, the step 0.2 Rayleigh times: the two parallel-run tests below.
namespace {
SystemOptions soft_spheres(int threads) {
  SystemOptions o;
  o.particle = {2650.0, 5.0e6, 0.3};
  o.dt = 0.2 * rayleigh_time(0.5e-3, o.particle);
  o.skin = 0.3e-3;
  o.threads = threads;
  return o;
}
}  // namespace

// Same input and thread count -> bit-identical trajectories, also with two threads (deterministic reduction).
TEST(Parallel, TwoThreadRunsAreBitIdentical) {
  auto run = [](int threads) {
    System sys(soft_spheres(threads));
    sys.walls().x_max = sys.walls().y_max = 0.05;
    std::mt19937_64 rng(13);
    std::uniform_real_distribution<double> j(-0.2e-3, 0.2e-3), rr(0.5e-3, 0.9e-3);
    for (int i = 0; i < 5200; ++i)  // loose lattice, falling onto the floor (above the serial threshold)
      sys.add_sphere(rr(rng), Vec3(0.0015 + 0.002 * (i % 24) + j(rng), 0.0015 + 0.002 * ((i / 24) % 24) + j(rng),
                                   0.001 + 0.002 * (i / 576)));
    sys.run(200);
    return extract_bodies(sys);
  };
  const auto a = run(2), b = run(2);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].position, b[k].position);
    EXPECT_EQ(a[k].velocity, b[k].velocity);
  }
  // And the physics does not depend on the thread count beyond rounding.
  const auto c = run(1);
  double worst = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) worst = std::max(worst, (a[k].position - c[k].position).norm());
  EXPECT_LT(worst, 1e-3);
}

// The trajectory depends on the requested thread count only, not on how many threads run the steps (the
// contention fallback of System::step switches between 1 and options().threads during a run): two threads
// requested, run on one, on two, and switched every 7 steps, give bit-identical bodies.
TEST(Parallel, RunningOnFewerThreadsThanRequestedGivesTheSameBits) {
  auto run = [](int running, int switch_every) {
    System sys(soft_spheres(2));
    sys.walls().x_max = sys.walls().y_max = 0.05;
    std::mt19937_64 rng(17);
    std::uniform_real_distribution<double> j(-0.2e-3, 0.2e-3), rr(0.5e-3, 0.9e-3);
    for (int i = 0; i < 5200; ++i)
      sys.add_sphere(rr(rng), Vec3(0.0015 + 0.002 * (i % 24) + j(rng), 0.0015 + 0.002 * ((i / 24) % 24) + j(rng),
                                   0.001 + 0.002 * (i / 576)));
    sys.set_running_threads(running);
    for (int k = 0; k < 150; ++k) {
      if (switch_every > 0 && k % switch_every == 0) sys.set_running_threads(1 + (k / switch_every) % 2);
      sys.step();
    }
    EXPECT_GT(sys.neighbour_rebuilds(), 1u);
    return extract_bodies(sys);
  };
  const auto two = run(2, 0), one = run(1, 0), mixed = run(2, 7);
  ASSERT_EQ(two.size(), one.size());
  ASSERT_EQ(two.size(), mixed.size());
  for (std::size_t k = 0; k < two.size(); ++k) {
    EXPECT_EQ(two[k].position, one[k].position);
    EXPECT_EQ(two[k].velocity, one[k].velocity);
    EXPECT_EQ(two[k].position, mixed[k].position);
    EXPECT_EQ(two[k].velocity, mixed[k].velocity);
  }
}

// The steps are counted on the thread count that ran them (System::steps_by_threads, recorded in a run's `run`
// block): pinned counts, a switch every 7 steps, and the contention fallback's first period, whose two probe
// windows of 24 steps run on two threads and then on one whatever the timings say; each pair sums to steps().
TEST(Parallel, StepsAreCountedOnTheThreadCountThatRanThem) {
  auto system = [] {
    auto sys = std::make_unique<System>(soft_spheres(2));
    sys->walls().x_max = sys->walls().y_max = 0.05;
    std::mt19937_64 rng(17);
    std::uniform_real_distribution<double> j(-0.2e-3, 0.2e-3), rr(0.5e-3, 0.9e-3);
    for (int i = 0; i < 5200; ++i)  // above the serial threshold
      sys->add_sphere(rr(rng), Vec3(0.0015 + 0.002 * (i % 24) + j(rng), 0.0015 + 0.002 * ((i / 24) % 24) + j(rng),
                                    0.001 + 0.002 * (i / 576)));
    return sys;
  };
  using Counts = std::pair<std::size_t, std::size_t>;  // steps on one thread, on options().threads
  {
    auto sys = system();
    sys->set_running_threads(1);
    sys->run(10);
    EXPECT_EQ(sys->steps_by_threads(), Counts(10, 0));
    sys->set_running_threads(2);
    sys->run(5);
    EXPECT_EQ(sys->steps_by_threads(), Counts(10, 5));
    for (int k = 0; k < 28; ++k) {  // switched every 7 steps, starting on one: 14 + 14
      if (k % 7 == 0) sys->set_running_threads(1 + (k / 7) % 2);
      sys->step();
    }
    EXPECT_EQ(sys->steps_by_threads(), Counts(24, 19));
    EXPECT_EQ(sys->steps_by_threads().first + sys->steps_by_threads().second, sys->steps());
  }
  {
    auto sys = system();  // adapting (the default): 24 steps on the requested two, 24 on one, then it decides
    sys->run(48);
    EXPECT_EQ(sys->steps_by_threads(), Counts(24, 24));
    EXPECT_EQ(sys->thread_decisions().first + sys->thread_decisions().second, 1u);
    sys->run(2);
    EXPECT_EQ(sys->steps_by_threads().first + sys->steps_by_threads().second, 50u);
    EXPECT_EQ(sys->steps_by_threads().second, sys->running_threads() > 1 ? 26u : 24u);
  }
  {
    System small(soft_spheres(2));  // below 5,000 spheres every step runs on one thread, whatever was requested
    small.walls().x_max = small.walls().y_max = 0.02;
    for (int i = 0; i < 100; ++i) small.add_sphere(0.6e-3, Vec3(0.002 + 0.0018 * (i % 10), 0.002 + 0.0018 * (i / 10), 0.002));
    small.run(20);
    EXPECT_EQ(small.steps_by_threads(), Counts(20, 0));
  }
}

// One step of a dense, overlapping packing (contacts everywhere, also across the two threads' sphere ranges):
// the velocity change of every body with two threads equals the one-thread value to rounding. A force lost
// or counted twice in the per-thread accumulation would show as a difference of the order of the change.
TEST(Parallel, OneStepWithTwoThreadsGivesTheOneThreadForcesToRounding) {
  auto velocities = [](int threads) {
    SystemOptions o = soft_spheres(threads);
    o.wall_material = o.particle;
    o.pp = {0.3, 0.5, 0.1, 0.0};
    o.pw = o.pp;
    o.models.rolling = RollingModel::kConstantTorque;
    System sys(o);
    sys.walls().x_max = sys.walls().y_max = 0.03;
    std::mt19937_64 rng(29);
    std::uniform_real_distribution<double> j(-0.15e-3, 0.15e-3), rr(0.55e-3, 0.8e-3), v(-0.05, 0.05);
    for (int i = 0; i < 6000; ++i)  // 1.2 mm lattice of spheres with radii >= 0.55 mm: most neighbours overlap
      sys.add_sphere(rr(rng), Vec3(0.0008 + 0.0012 * (i % 24) + j(rng), 0.0008 + 0.0012 * ((i / 24) % 24) + j(rng),
                                   0.0008 + 0.0012 * (i / 576)),
                     Vec3(v(rng), v(rng), v(rng)));
    std::vector<Vec3> v0;
    for (std::size_t b = 0; b < sys.n_bodies(); ++b) v0.push_back(sys.body_velocity(b));
    sys.step();
    std::vector<Vec3> dv;
    for (std::size_t b = 0; b < sys.n_bodies(); ++b) dv.push_back(sys.body_velocity(b) - v0[b]);
    return dv;
  };
  const auto one = velocities(1), two = velocities(2);
  ASSERT_EQ(one.size(), two.size());
  double scale = 0.0, worst = 0.0;
  for (std::size_t b = 0; b < one.size(); ++b) {
    scale = std::max(scale, one[b].norm());
    worst = std::max(worst, (one[b] - two[b]).norm());
  }
  EXPECT_GT(scale, 1e-3);             // the step does change velocities (contacts are loaded)
  EXPECT_LT(worst, 1e-10 * scale);    // summation order only
}

// A column of spheres released on a floor without side walls spreads into a heap; rolling resistance keeps
// it steeper (the angle of repose rises with rolling friction).
TEST(Repose, HeapIsSteeperWithRollingFriction) {
  auto heap_angle = [](double mu_r) {
    SystemOptions o;
    o.particle = {2650.0, 5.0e6, 0.3};
    o.wall_material = o.particle;
    o.pp = {0.3, 0.5, mu_r, 0.0};
    o.pw = o.pp;
    o.dt = 0.2 * rayleigh_time(0.8e-3, o.particle);
    o.skin = 0.3e-3;
    System sys(o);
    sys.walls().sides = false;
    std::mt19937_64 rng(21);
    std::uniform_real_distribution<double> j(-0.1e-3, 0.1e-3), rr(0.8e-3, 1.0e-3);
    for (int i = 0; i < 400; ++i)
      sys.add_sphere(rr(rng), Vec3(0.0021 * (i % 5) + j(rng), 0.0021 * ((i / 5) % 5) + j(rng), 0.001 + 0.0021 * (i / 25)));
    sys.run(static_cast<std::size_t>(0.35 / sys.dt()));
    double cx = 0, cy = 0;
    for (std::size_t s = 0; s < sys.n_spheres(); ++s) { cx += sys.sphere_position(s).x(); cy += sys.sphere_position(s).y(); }
    cx /= sys.n_spheres();
    cy /= sys.n_spheres();
    std::vector<double> rad;
    double h = 0.0;
    for (std::size_t s = 0; s < sys.n_spheres(); ++s) {
      const Vec3 p = sys.sphere_position(s);
      rad.push_back(std::hypot(p.x() - cx, p.y() - cy));
      h = std::max(h, p.z() + sys.sphere_radius(s));
    }
    std::sort(rad.begin(), rad.end());
    const double r95 = rad[static_cast<std::size_t>(0.95 * rad.size())];
    return std::atan(h / r95) * 180.0 / kPi;
  };
  const double a0 = heap_angle(0.0), a1 = heap_angle(0.3);
  EXPECT_GT(a1, a0 + 5.0) << "angle without rolling friction " << a0 << " deg, with " << a1 << " deg";
}

namespace {
// World angular momentum of body b from its orientation, principal moments and angular velocity, L = R I R^T w
// (independent of the angular momentum the integrator stores).
Vec3 angular_momentum_from_state(const System& sys, std::size_t b) {
  const Mat3 R = sys.body_orientation(b).toRotationMatrix();
  return R * sys.body_inertia(b).asDiagonal() * R.transpose() * sys.body_omega(b);
}
SystemOptions free_space_options(double dt) {
  SystemOptions o;
  o.particle = {2650.0, 5.28e6, 0.48};  // quartz-sand-3 (Table 2)
  o.gravity = 0.0;
  o.dt = dt;
  o.skin = 0.3e-3;
  return o;
}
}  // namespace

// An asymmetric clump (unequal spheres placed asymmetrically: three distinct principal moments) rotating freely
// (no gravity, no contact) for 1e5 steps at a bed's time step (0.2 Rayleigh times of its smallest member) keeps
// its world angular momentum and its kinetic energy. The spin (|w| ~ 170 rad/s, w dt ~ 1.2e-3 rad per step, 12
// turns in all) is about no principal axis, so the body tumbles.
TEST(Clump, AsymmetricClumpInFreeRotationConservesAngularMomentumAndEnergy) {
  const std::vector<SphereMember> members = {
      {Vec3(0, 0, 0), 0.5}, {Vec3(0.6, 0.1, 0), 0.35}, {Vec3(-0.1, 0.5, 0.3), 0.25}};
  const ClumpTemplate t = make_clump_template(members, 64);
  const Vec3 I = t.principal_inertia;
  // Three distinct moments (by more than 5 % of the largest).
  EXPECT_GT(std::abs(I.x() - I.y()), 0.05 * I.maxCoeff());
  EXPECT_GT(std::abs(I.y() - I.z()), 0.05 * I.maxCoeff());
  EXPECT_GT(std::abs(I.x() - I.z()), 0.05 * I.maxCoeff());
  const double d = 3.8e-3;
  double r_min = 1e9;
  for (const auto& m : t.members) r_min = std::min(r_min, m.radius * d);
  const Material quartz{2650.0, 5.28e6, 0.48};
  System sys(free_space_options(0.2 * rayleigh_time(r_min, quartz)));
  sys.walls().floor = sys.walls().sides = false;
  const Quat q0 = Quat(Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized())) * Quat(Eigen::AngleAxisd(0.3, Vec3::UnitX()));
  sys.add_body(t, d, Vec3(0, 0, 0), q0, Vec3::Zero(), Vec3(60.0, -90.0, 140.0));
  const Vec3 L0 = angular_momentum_from_state(sys, 0);
  const double E0 = 0.5 * sys.body_omega(0).dot(L0);
  double worst_l = 0.0, worst_e = 0.0;
  for (int k = 0; k < 100; ++k) {
    sys.run(1000);
    const Vec3 L = angular_momentum_from_state(sys, 0);
    worst_l = std::max(worst_l, (L - L0).norm() / L0.norm());
    worst_e = std::max(worst_e, std::abs(0.5 * sys.body_omega(0).dot(L) / E0 - 1.0));
  }
  const Vec3 w_end = sys.body_omega(0);
  // The body really tumbles: its world angular velocity has turned away from where it started.
  EXPECT_LT(w_end.normalized().dot(Vec3(60.0, -90.0, 140.0).normalized()), 0.999);
  EXPECT_LT(worst_l, 1e-12) << "angular momentum";
  EXPECT_LT(worst_e, 1e-6) << "kinetic energy";
  std::cout << "[ measured ] 1e5 steps, dt " << sys.dt() << " s: max |dL|/|L| " << worst_l << ", max |dE|/E " << worst_e
            << "\n";
}

// Torque-free symmetric top (I_1 = I_2 != I_3): the symmetry axis precesses about the fixed angular momentum L
// at the rate |L| / I_1 (Landau & Lifshitz, Mechanics, Sec. 33).
TEST(Clump, SymmetricTopPrecessesAtTheClosedFormRate) {
  ClumpTemplate t;
  t.shape = ParticleShape::kPolygon;
  t.members = {{Vec3::Zero(), 0.5}};
  const double i1 = 0.4 * (kPi / 6.0) * 0.25;
  t.principal_inertia = Vec3(i1, i1, 1.7 * i1);
  const double dt = 1e-5;
  System sys(free_space_options(dt));
  sys.walls().floor = sys.walls().sides = false;
  const Quat q0(Eigen::AngleAxisd(0.4, Vec3(1, -1, 0.5).normalized()));
  sys.add_body(t, 3e-3, Vec3::Zero(), q0, Vec3::Zero(), Vec3(20.0, -35.0, 110.0));
  const Vec3 L = angular_momentum_from_state(sys, 0);
  const Vec3 axis0 = q0 * Vec3::UnitZ();
  const double rate = L.norm() / sys.body_inertia(0).x();
  double err = 0.0, swept = 0.0;
  const int every = 1000, n = 20000;
  for (int k = every; k <= n; k += every) {
    sys.run(every);
    const Vec3 expected = Eigen::AngleAxisd(rate * k * dt, L.normalized()) * axis0;
    const Vec3 axis = sys.body_orientation(0) * Vec3::UnitZ();
    err = std::max(err, std::acos(std::min(1.0, axis.dot(expected))));
    swept = std::max(swept, std::acos(std::min(1.0, axis0.dot(axis))));
  }
  EXPECT_GT(swept, 0.1);  // the axis has moved far
  // The splitting's phase error is O(dt^2): 1.3e-6 rad measured here (w dt ~ 1.2e-3); a rotation by the
  // start-of-step w (the integrator before the splitting) was off by 3.6e-3 rad.
  EXPECT_LT(err, 5e-6) << "axis off the closed-form precession by up to " << err << " rad over " << rate * n * dt
                       << " rad of precession";
  std::cout << "[ measured ] precession " << rate * n * dt << " rad, largest axis error " << err << " rad\n";
}

namespace {
SystemOptions foot_options() {
  SystemOptions o;
  o.particle = {2650.0, 5.0e6, 0.3};
  o.foot_material = {7850.0, 7.0e10, 0.3};
  o.wall_material = o.foot_material;
  o.pp = {0.3, 0.5, 0.1, 0.0};
  o.pf = o.pp;
  o.pw = o.pp;
  o.dt = 0.1 * rayleigh_time(1e-3, o.particle);
  o.skin = 0.3e-3;
  return o;
}
}  // namespace

// A circular foot pressed centrally onto a square lattice of equal spheres symmetric about its axis: the torque
// about the foot's reference point (its lowest point on the axis) vanishes to rounding, against F times the foot
// radius. About any other point it would not (the force's moment arm).
TEST(FootTorque, SymmetricFootOnASymmetricBedHasNoTorque) {
  System sys(foot_options());
  Walls& w = sys.walls();
  w.x_max = w.y_max = 0.04;
  const double r = 1e-3, c = 0.02;
  for (int i = -4; i <= 4; ++i)
    for (int j = -4; j <= 4; ++j) sys.add_sphere(r, Vec3(c + 3e-3 * i, c + 3e-3 * j, r));
  w.foot_on = true;
  w.foot = terrafit::geometry::Foot::paper("circular", 0.25);
  w.foot_origin = Vec3(c, c, 2 * r - 2e-6);
  w.foot_vz = -0.01;
  sys.run(200);
  const Vec3 f = sys.foot_force(), tq = sys.foot_torque();
  ASSERT_GT(f.z(), 0.0);
  EXPECT_LT(tq.norm(), 1e-9 * f.norm() * w.foot.radius_m) << tq.transpose() << " for F " << f.transpose();
}

// One sphere under the flat bottom of the foot, off its axis by (dx, dy): the foot receives F = F_n z at the
// contact point c, so the torque about the reference point o is (c - o) x F = (dy F_n, -dx F_n, 0).
TEST(FootTorque, OffCentreContactGivesRCrossF) {
  SystemOptions o = foot_options();
  o.gravity = 0.0;
  o.models.tangential = TangentialModel::kNone;
  o.models.damping = DampingModel::kNone;
  System sys(o);
  Walls& w = sys.walls();
  w.floor = w.sides = false;
  const double r = 1e-3, dx = 5e-3, dy = -3e-3;
  const Vec3 o_foot(0.02, 0.02, 0.01);
  sys.add_sphere(r, o_foot + Vec3(dx, dy, -r + 4e-6));
  w.foot_on = true;
  w.foot = terrafit::geometry::Foot::paper("circular", 0.25);
  w.foot_origin = o_foot;
  sys.step();
  const Vec3 p = sys.body_position(0);
  const double delta = r - (w.foot_origin.z() - p.z());
  const PairConstants pc = make_pair_constants(o.particle, o.foot_material, o.pf);
  const double fn = 4.0 / 3.0 * pc.e_star * std::sqrt(r) * std::pow(delta, 1.5);
  EXPECT_NEAR(sys.foot_force().z() / fn, 1.0, 1e-9);
  const Vec3 arm = p + Vec3(0, 0, r - 0.5 * delta) - w.foot_origin;
  const Vec3 expected = arm.cross(Vec3(0, 0, sys.foot_force().z()));
  EXPECT_NEAR(expected.x(), dy * fn, 1e-6 * std::abs(dy * fn));
  EXPECT_LT((sys.foot_torque() - expected).norm(), 1e-12 * expected.norm()) << sys.foot_torque().transpose();
}

// SJKR at the curved foot surfaces: a sphere held under the foot's lowest point by cohesion alone (no gravity)
// settles where the Hertz force balances k pi a^2, a = the radius of the curve where the surfaces meet.
//   hemispherical (cap of radius R_c): the circle of two spheres, a^2 = r^2 - x^2, x = (d^2 + r^2 - R_c^2) / (2d),
//                                      d = r + R_c - delta; Hertz radius R* = r R_c / (r + R_c)
//   semicylindrical (radius R_c): half-axes a_1 (the same circle-circle chord, across the axis) and
//                                 a_2^2 = r^2 - (r - delta)^2 (along it); a^2 = a_1 a_2; Hertz sqrt(r R*)
TEST(Cohesion, SjkrAtTheCurvedFootUsesTheSurfacesIntersection) {
  for (const char* shape : {"hemispherical", "semicylindrical"}) {
    SystemOptions o = foot_options();
    o.gravity = 0.0;
    o.models.cohesion = CohesionModel::kSjkr;
    o.pf.cohesion_energy_density_J_m3 = 3e5;
    System sys(o);
    Walls& w = sys.walls();
    w.floor = w.sides = false;
    w.foot_on = true;
    w.foot = terrafit::geometry::Foot::paper(shape, 0.25);
    w.foot_origin = Vec3(0.02, 0.02, 0.01);
    const double r = 1e-3;
    sys.add_sphere(r, w.foot_origin - Vec3(0, 0, r - 1e-7));
    sys.run(40000);
    const double delta = r - (w.foot_origin.z() - sys.body_position(0).z());
    const double rc = w.foot.radius_m, d = r + rc - delta;
    const double x = (d * d + r * r - rc * rc) / (2.0 * d);
    const double a1_sq = r * r - x * x, a2_sq = r * r - (r - delta) * (r - delta);
    const double rs = r * rc / (r + rc);
    const bool cap = std::string(shape) == "hemispherical";
    const double a_sq = cap ? a1_sq : std::sqrt(a1_sq * a2_sq);
    const double r_hertz = cap ? rs : std::sqrt(r * rs);
    const PairConstants pc = make_pair_constants(o.particle, o.foot_material, o.pf);
    const double fn = 4.0 / 3.0 * pc.e_star * std::sqrt(r_hertz) * std::pow(delta, 1.5);
    const double fc = o.pf.cohesion_energy_density_J_m3 * kPi * a_sq;
    EXPECT_GT(delta, 0.0) << shape;
    EXPECT_NEAR(fn / fc, 1.0, 1e-3) << shape << ": delta " << delta;
  }
}
