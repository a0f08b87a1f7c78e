// DEM particle system: rigid multi-sphere bodies (a single sphere is a one-sphere body) stored as structure of
// arrays, a binned neighbour list with a skin, box walls, a compaction plate and an analytic foot, integrated
// with velocity Verlet (rotation by unit quaternions). SI units. docs/dem.md explains every choice.
#pragma once

#include <cstddef>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "terrafit/dem/contact.h"
#include "terrafit/dem/scenario.h"
#include "terrafit/geometry/foot.h"

namespace terrafit::dem {

using Mat3 = Eigen::Matrix3d;
using Quat = Eigen::Quaterniond;

// ---- Clumps ------------------------------------------------------------------------------------------------
enum class ParticleShape { kSphere = 0, kStrip = 1, kPolygon = 2 };
std::string_view to_string(ParticleShape s);

struct SphereMember {
  Vec3 offset = Vec3::Zero();  // centre in the body frame [m]
  double radius = 0.0;         // [m]
};

// Volume, centroid and inertia tensor (about the centroid, per unit density) of a union of overlapping spheres
// by voxel integration on an n^3 grid over its bounding box (cell-centre rule).
struct MassProperties {
  double volume = 0.0;                 // [m^3]
  Vec3 centroid = Vec3::Zero();        // [m]
  Mat3 inertia = Mat3::Zero();         // [m^5] (multiply by density for kg m^2)
};
MassProperties union_mass_properties(const std::vector<SphereMember>& spheres, int n_grid);

// A clump template of volume-equivalent diameter 1: members in its principal frame (centroid at the origin,
// inertia diagonal), with unit-diameter mass properties.
struct ClumpTemplate {
  ParticleShape shape = ParticleShape::kSphere;
  std::vector<SphereMember> members;   // for diameter 1
  Vec3 principal_inertia = Vec3::Zero();  // per unit density, diameter 1 [m^5]
  double bounding_radius = 0.5;        // largest |offset| + radius, diameter 1 [m]
};
// Builds the template (voxel integration with n_grid^3 cells).
ClumpTemplate make_clump_template(ParticleShape shape, int n_grid = 96);
// A template from any union of spheres (normalised to volume-equivalent diameter 1; shape tag kPolygon).
ClumpTemplate make_clump_template(const std::vector<SphereMember>& spheres, int n_grid);

// ---- Foot --------------------------------------------------------------------------------------------------
// Closest point of the foot solid (its shaped part plus the prismatic leg above it, extending upwards) to p,
// in the foot frame (origin at the lowest point of the foot, z up).
struct FootClosest {
  Vec3 point = Vec3::Zero();     // closest surface point [m]
  double distance = 0.0;         // signed: > 0 outside, < 0 inside [m]
  Vec3 normal = Vec3::Zero();    // unit outward normal at the contact (from the foot towards p)
  double curvature_radius = 0.0; // radius of the convex surface there, +inf for flat faces, 0 at edges [m]
};
FootClosest foot_closest_point(const geometry::Foot& foot, const Vec3& p);

// ---- The system --------------------------------------------------------------------------------------------
struct Walls {
  double x_max = 0.0, y_max = 0.0;    // box [0,x_max] x [0,y_max], floor z = 0 [m]
  bool floor = true, sides = true;
  bool plate = false;                 // horizontal plate at z = plate_z pressing down
  double plate_z = 0.0;               // [m]
  double plate_vz = 0.0;              // [m/s]
  bool foot_on = false;
  geometry::Foot foot;
  Vec3 foot_origin = Vec3::Zero();    // lowest point of the foot [m]
  double foot_vz = 0.0;               // [m/s]
  double slope_deg = 0.0;             // gravity tilt about y for slope tests [deg]
  // Open sides and a finite floor (bulk tests, docs/dem-bulk-tests.md); the defaults are the closed box.
  // With `sides`, each side wall can be left out; the x = x_max wall (a side plate) exists only above
  // x_max_bottom_z, which rises at x_max_bottom_vz: lifting it from 0 lets the grains out under it, and
  // +infinity removes it.
  bool wall_x0 = true, wall_x1 = true, wall_y0 = true, wall_y1 = true;
  double x_max_bottom_z = 0.0;        // [m]
  double x_max_bottom_vz = 0.0;       // [m/s]
  // The floor exists only for x <= floor_x_max and within floor_radius of (floor_cx, floor_cy); a sphere
  // whose centre is outside falls past its edge [m].
  double floor_x_max = std::numeric_limits<double>::infinity();
  double floor_radius = std::numeric_limits<double>::infinity();
  double floor_cx = 0.0, floor_cy = 0.0;
  bool floor_infinite() const { return std::isinf(floor_x_max) && std::isinf(floor_radius); }
  // Whether the floor supports a sphere centred at (x, y) (a finite floor also needs the centre above half the
  // radius: System::compute_forces).
  bool floor_at(double x, double y) const {
    if (x > floor_x_max) return false;
    if (std::isinf(floor_radius)) return true;
    const double dx = x - floor_cx, dy = y - floor_cy;
    return dx * dx + dy * dy <= floor_radius * floor_radius;
  }
};

struct SystemOptions {
  ContactModels models;
  Material particle;
  Material foot_material, wall_material;
  PairParameters pp, pf, pw;
  double gravity = 9.81;       // [m/s^2]
  double dt = 0.0;             // [s]
  double skin = 0.0;           // neighbour skin [m]
  // Threads for the steps. The trajectory depends on this number only: while a run goes on, the steps may
  // run on one thread instead (when another process holds a core, System::step measures which is faster),
  // and the results stay bit-identical.
  int threads = 1;
};

class System {
 public:
  explicit System(SystemOptions options);

  // Adds a body made of the template scaled to volume-equivalent diameter `d` [m]; returns its index.
  std::size_t add_body(const ClumpTemplate& t, double d, const Vec3& position, const Quat& orientation,
                       const Vec3& velocity = Vec3::Zero(), const Vec3& omega = Vec3::Zero());
  std::size_t add_sphere(double radius, const Vec3& position, const Vec3& velocity = Vec3::Zero(),
                         const Vec3& omega = Vec3::Zero());

  void step();               // one velocity-Verlet step
  void run(std::size_t n) { for (std::size_t k = 0; k < n; ++k) step(); }

  // Accessors ------------------------------------------------------------------------------------------------
  std::size_t n_bodies() const { return mass_.size(); }
  std::size_t n_spheres() const { return sr_.size(); }
  Vec3 body_position(std::size_t b) const { return {bx_[b], by_[b], bz_[b]}; }
  Vec3 body_velocity(std::size_t b) const { return {bvx_[b], bvy_[b], bvz_[b]}; }
  Vec3 body_omega(std::size_t b) const { return {bwx_[b], bwy_[b], bwz_[b]}; }
  // Orientation (not integrated for single centred spheres, whose orientation enters no contact).
  Quat body_orientation(std::size_t b) const { return Quat(qw_[b], qx_[b], qy_[b], qz_[b]); }
  double body_mass(std::size_t b) const { return mass_[b]; }
  Vec3 body_inertia(std::size_t b) const { return {ixx_[b], iyy_[b], izz_[b]}; }
  int body_shape(std::size_t b) const { return shape_[b]; }
  double body_diameter(std::size_t b) const { return bdiam_[b]; }
  Vec3 sphere_position(std::size_t s) const { return {sx_[s], sy_[s], sz_[s]}; }
  double sphere_radius(std::size_t s) const { return sr_[s]; }
  std::size_t sphere_body(std::size_t s) const { return sbody_[s]; }
  void set_body_velocity(std::size_t b, const Vec3& v);
  void set_body_omega(std::size_t b, const Vec3& w);

  Walls& walls() { return walls_; }
  const Walls& walls() const { return walls_; }
  const SystemOptions& options() const { return opt_; }
  double dt() const { return opt_.dt; }
  double time() const { return time_; }
  std::size_t steps() const { return steps_; }
  std::size_t neighbour_rebuilds() const { return rebuilds_; }
  // Threads the steps run on now (1 or options().threads), and how many adaptation periods ended on one
  // thread and on options().threads (System::step).
  int running_threads() const { return active_threads_; }
  std::pair<std::size_t, std::size_t> thread_decisions() const { return {adapt_decisions_[0], adapt_decisions_[1]}; }
  // Steps run so far on one thread and on options().threads > 1 (their sum is steps()): what the fallback and
  // set_running_threads actually used. Systems below the parallel threshold (5,000 spheres) run every step on
  // one thread, whatever options().threads.
  std::pair<std::size_t, std::size_t> steps_by_threads() const { return {steps_ - parallel_steps_, parallel_steps_}; }
  // Runs the steps on n threads (clamped to 1 .. options().threads) from now on, without adapting; the
  // results do not change.
  void set_running_threads(int n);

  // Forces from the last step: on the foot, on the plate (+z = pushed up by the particles) [N].
  Vec3 foot_force() const { return foot_force_; }
  // Torque on the foot from the contact forces of the last step about its reference point, the lowest point
  // of the foot on its axis (Walls::foot_origin): sum over contacts of (c - foot_origin) x F_on_foot [N m].
  // Rolling-resistance torques are not transferred to the foot (as EDEM's default for geometry torque).
  Vec3 foot_torque() const { return foot_torque_; }
  // Force and torque (about the centre of mass) on body b from the last step, gravity included [N], [N m].
  Vec3 body_force(std::size_t b) const { return {bfx_[b], bfy_[b], bfz_[b]}; }
  Vec3 body_torque(std::size_t b) const { return {btx_[b], bty_[b], btz_[b]}; }
  Vec3 body_angular_momentum(std::size_t b) const;  // world frame [kg m^2/s]
  double plate_force_z() const { return plate_force_z_; }

  double kinetic_energy() const;         // translational + rotational [J]
  double potential_energy() const;       // gravity, relative to z = 0 [J]
  double elastic_energy() const;         // Hertz energy in all current contacts [J]
  double max_sphere_radius() const { return r_max_; }
  double min_sphere_radius() const { return r_min_; }

  // Neighbour pairs (i < j sphere indices, different bodies) within r_i + r_j + skin, as the list holds them.
  std::vector<std::pair<std::size_t, std::size_t>> neighbour_pairs() const;
  // The same by O(N^2) search (for tests).
  std::vector<std::pair<std::size_t, std::size_t>> brute_force_pairs() const;
  void rebuild_neighbours();

  // Deletes the bodies with remove[b] != 0 (remove.size() == n_bodies()); the others keep their order, state
  // and contact histories (pair and wall). Returns how many were removed.
  std::size_t remove_bodies(const std::vector<char>& remove);
  // Deletes the bodies whose centre of mass is below z [m] (grains that left over an open edge).
  std::size_t remove_bodies_below(double z);

  // Sorted-by-space re-ordering of bodies (for cache locality); call before the run, drops contact history.
  void sort_spatially();

 private:
  void update_sphere_positions();
  void place_spheres(std::size_t b);
  void kick_body(std::size_t b, double h);
  void kick_rotation_anisotropic(std::size_t b, double h);
  void drift_body(std::size_t b, double dt);
  bool advance_positions();
  // Contact forces into bf/bt (gravity included); with `kick`, each body's second half kick follows its sum.
  void compute_forces(bool kick);
  void adapt_threads(double step_seconds, bool rebuilt);

  SystemOptions opt_;
  Walls walls_;
  PairConstants pc_pp_, pc_pf_, pc_pw_;
  double time_ = 0.0;
  std::size_t steps_ = 0, rebuilds_ = 0;
  std::size_t parallel_steps_ = 0;  // steps whose loops ran on options().threads > 1 threads

  // Bodies (SoA).
  std::vector<double> bx_, by_, bz_, bvx_, bvy_, bvz_, bwx_, bwy_, bwz_;  // centre, velocity, omega (world)
  std::vector<double> blx_, bly_, blz_;                                  // angular momentum (world)
  std::vector<double> qw_, qx_, qy_, qz_;                                 // orientation
  std::vector<double> bfx_, bfy_, bfz_, btx_, bty_, btz_;                 // force, torque
  std::vector<double> mass_, inv_mass_, ixx_, iyy_, izz_, bdiam_, inv_i_min_;
  std::vector<int> shape_;
  // kIsotropic: I_xx = I_yy = I_zz, w is advanced directly and the angular momentum bl*_ is not kept;
  // kCentredSphere: also one sphere at the centre, whose orientation enters no contact (not integrated).
  static constexpr uint8_t kIsotropic = 1, kCentredSphere = 2;
  std::vector<uint8_t> bflags_;
  std::vector<uint32_t> bfirst_, bcount_;                                 // member spheres
  // Spheres (SoA).
  std::vector<double> sx_, sy_, sz_, sr_, sox_, soy_, soz_;               // world centre, radius, body offset
  std::vector<uint32_t> sbody_;
  std::vector<double> sx0_, sy0_, sz0_;                                   // positions at last rebuild
  double r_max_ = 0.0, r_min_ = 1e300;
  // Neighbour list (CSR over i) with tangential history per pair.
  std::vector<uint32_t> nl_start_, nl_j_;
  std::vector<double> nl_hist_;                                           // 3 per pair
  // Wall histories: 7 slots per sphere (floor, x0, x1, y0, y1, plate, foot), 3 components each.
  static constexpr int kWallSlots = 7;
  std::vector<double> wall_hist_;
  // Bit k set = slot k's history may be non-zero (clear bit => all three components are zero), so that a
  // sphere away from every wall reads and writes one byte per step instead of 7 x 3 doubles.
  std::vector<uint8_t> wall_touch_;
  // Per-thread force accumulators (threads > 1) and each thread's sphere range [split_[t], split_[t+1]),
  // recomputed when the neighbour list or the thread count changes.
  std::vector<std::vector<double>> thread_acc_;
  std::vector<std::size_t> split_, acc_lo_, acc_hi_;
  int split_nt_ = 0;
  std::size_t split_list_ = static_cast<std::size_t>(-1);
  // Threads the steps run on now (1 or options().threads); the results do not depend on it (step()).
  int active_threads_ = 1, adapt_from_ = 1;
  bool adapt_ = true;
  std::size_t adapt_step_ = 0, adapt_n_[2] = {0, 0}, adapt_decisions_[2] = {0, 0};
  double adapt_sum_[2] = {0.0, 0.0};
  Vec3 foot_force_ = Vec3::Zero();
  Vec3 foot_torque_ = Vec3::Zero();
  double plate_force_z_ = 0.0;
  bool forces_valid_ = false;
  bool list_valid_ = false;
};

}  // namespace terrafit::dem
