// A DEM intrusion scenario (sand bed + foot + contact physics + numerics) and the call that runs it.
// This is the library API the CLI (`terrafit simulate`) and the diagnosis module use. SI units throughout.
// Physics, equations and references: docs/dem.md. Set-up after Han et al., Energies 2020, 13, 1867, Sec. 2.4.
//
// Typical use:
//   auto s = terrafit::dem::Scenario::preset("circular", "quartz-sand-3");
//   s.physics.cohesion = terrafit::dem::CohesionModel::kSjkr;      // switch a sub-model on
//   s.sand.particle_particle.cohesion_energy_density_J_m3 = 5e4;
//   terrafit::Curve c = terrafit::dem::run_intrusion(s);            // force-depth curve, meta.source = "dem"
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "terrafit/geometry/foot.h"
#include "terrafit/io/curve.h"

namespace terrafit::dem {

// ---- Contact sub-models; each has a "none" variant so a physics effect can be switched off. -------------
enum class NormalModel { kNone, kHertz };              // Hertz: F = 4/3 E* sqrt(R*) delta^1.5
enum class TangentialModel { kNone, kMindlin };        // Mindlin spring with history, Coulomb cap mu*Fn
enum class DampingModel { kNone, kRestitution };       // viscous, from restitution (Hertz-Mindlin beta formula)
// Constant directional torque (Ai et al. 2011, type A), docs/dem.md "Rolling resistance":
//   kEdemCdt ("edem-cdt"): T_i = -mu_r Fn R_i w_i/|w_i| per body, R_i = centre of mass to contact point (EDEM)
//   kConstantTorque ("constant-torque"): T_i = -T_j = -mu_r Fn R* w_rel,t/|w_rel,t| (LIGGGHTS rolling_friction cdt)
enum class RollingModel { kNone, kConstantTorque, kEdemCdt };
enum class CohesionModel { kNone, kSjkr };             // simplified JKR: F = k * contact area, k [J/m^3]
enum class ShapeMix { kIrregular, kSpheres };          // sand's sphere/strip/polygon mix, or spheres only
enum class BedFileFormat { kBinary, kJson };

std::string_view to_string(NormalModel v);
std::string_view to_string(TangentialModel v);
std::string_view to_string(DampingModel v);
std::string_view to_string(RollingModel v);
std::string_view to_string(CohesionModel v);
std::string_view to_string(ShapeMix v);
// from_string: throw InputError naming the accepted values.
NormalModel normal_model_from_string(std::string_view s);
TangentialModel tangential_model_from_string(std::string_view s);
DampingModel damping_model_from_string(std::string_view s);
RollingModel rolling_model_from_string(std::string_view s);
CohesionModel cohesion_model_from_string(std::string_view s);
ShapeMix shape_mix_from_string(std::string_view s);

struct ContactModels {
  NormalModel normal = NormalModel::kHertz;
  TangentialModel tangential = TangentialModel::kMindlin;
  DampingModel damping = DampingModel::kRestitution;
  // EDEM's form by default: the presets' rolling friction (Table 3, particle-steel Sec. 2.4) is calibrated in
  // EDEM. The LIGGGHTS comparisons (tools/bench/liggghts) name their form explicitly.
  RollingModel rolling = RollingModel::kEdemCdt;
  CohesionModel cohesion = CohesionModel::kNone;
  bool IsValid(std::string* error) const;
};

// Elastic solid.
struct Material {
  double density_kg_m3 = 2650.0;   // solid density [kg/m^3]
  double shear_modulus_Pa = 5.28e6;  // G [Pa]
  double poisson = 0.48;           // nu [-], 0 <= nu < 0.5
  bool IsValid(std::string* error) const;
};

// Interaction parameters of one material pair.
struct PairParameters {
  double restitution = 0.3;        // coefficient of restitution e, 0 < e <= 1 [-]
  double friction = 0.3;           // static (Coulomb) friction mu_s [-]
  double rolling_friction = 0.2;   // rolling friction mu_r [-] (torque = mu_r * Fn * lever arm, RollingModel)
  double cohesion_energy_density_J_m3 = 0.0;  // SJKR k [J/m^3]; used only with CohesionModel::kSjkr
  bool IsValid(std::string* error) const;
};

// One sieve class of a particle size distribution.
struct SizeClass {
  double d_min_m = 0.0;            // lower sieve size [m]
  double d_max_m = 0.0;            // upper sieve size [m]
  double mass_fraction = 0.0;      // share of the mass [-] (normalised over all classes)
};

// A granular medium: particles, their shape mix and the three contact pairs.
struct Sand {
  std::string name = "quartz-sand-3";
  std::vector<SizeClass> size_distribution;  // unscaled (real) sieve sizes
  // Grains finer than this (unscaled) are left out and the remaining mass fractions renormalised [m].
  // Keeps the smallest sphere, and with it the Rayleigh time step, practical (docs/dem.md).
  double min_diameter_m = 0.0;
  // Coarse-graining factor: every particle diameter is multiplied by this (>= 1). Densities, moduli,
  // friction and restitution are kept; the particle count falls as size_scale^-3. docs/dem.md says what
  // that does to the physics (fewer grains across the foot, no real particle-size effect below the scale).
  double size_scale = 3.2;
  // Number shares of the three shapes (sphere, strip, polygon); normalised. ShapeMix::kSpheres ignores them.
  double share_sphere = 0.2, share_strip = 0.2, share_polygon = 0.6;
  Material particle;
  PairParameters particle_particle;  // Table 3
  PairParameters particle_foot;      // particle-steel (Sec. 2.4): e 0.3, mu 0.3, mu_r 0.2
  PairParameters particle_wall;      // particle-container wall (default: as particle-steel)
  Material foot_material{7850.0, 7.0e10, 0.3};  // steel (Sec. 2.4)
  Material wall_material{7850.0, 7.0e10, 0.3};
  bool IsValid(std::string* error) const;
};

// "quartz-sand-1", "quartz-sand-2", "quartz-sand-3" (Tables 1-3 of the seed paper), or a calibrated preset
// "quartz-sand-N-calibrated" (below). Throws InputError naming every accepted name.
Sand sand_preset(std::string_view name);
// Every name sand_preset accepts: the paper's three, then the calibrated presets.
std::vector<std::string> sand_preset_names();
// The paper's three sands of Table 1 (the size study runs these).
std::vector<std::string> paper_sand_names();
// sand_preset_names() as text: "quartz-sand-1, quartz-sand-2, ... or quartz-sand-3-calibrated".
std::string sand_preset_list();
// The paper's sand a preset is built on: "quartz-sand-3-calibrated" -> "quartz-sand-3"; any other name as given.
std::string_view base_sand_name(std::string_view name);

// A calibrated sand preset: the base preset with the particle-particle static and rolling friction that
// `terrafit calibrate-dem` found (docs/dem-calibration.md), and where they came from. Restitution, sizes,
// moduli and the particle-steel pairs stay the base preset's. One table of these, in src/dem/scenario.cpp.
struct CalibratedSandPreset {
  std::string_view name;            // "quartz-sand-3-calibrated"
  std::string_view base;            // "quartz-sand-3"
  // false: the calibration gave no usable set (calibrate-dem exited 1 or refused, or it is unfinished); the name
  // is then not a preset and sand_preset says why (`note`). The numbers below are then not set.
  bool usable = false;
  std::string_view command;         // the calibrate-dem command that produced it
  std::uint64_t seed = 0;           // its --seed (chosen before the run)
  double static_friction = 0.0, static_lo95 = 0.0, static_hi95 = 0.0;      // mu_s and its 95 % interval [-]
  double rolling_friction = 0.0, rolling_lo95 = 0.0, rolling_hi95 = 0.0;   // mu_r and its 95 % interval [-]
  // Confirmation at the set on new beds (`--verify`): how many beds, how many gave an angle, the angle's mean and
  // 95 % Student-t interval [deg] and the bulk density's [kg/m^3] (NaN where fewer than two values).
  int confirm_beds = 0, confirm_angles = 0;
  double confirm_angle_deg = 0.0, confirm_angle_lo95 = 0.0, confirm_angle_hi95 = 0.0;
  double confirm_density_kg_m3 = 0.0, confirm_density_lo95 = 0.0, confirm_density_hi95 = 0.0;
  // The angle was resolved: the confirmation's 95 % interval contains Table 2's angle and is at most +-2 deg
  // wide (the rule of study::CalibrationResult::angle_resolved; docs/dem-calibration.md, "Calibrated presets").
  bool angle_resolved = false;
  std::string_view note;            // what the confirmation showed, or why the calibration was not usable
};
// The table (usable and refused calibrations alike), in sand order.
const std::vector<CalibratedSandPreset>& calibrated_sand_presets();
// The entry named `name` ("quartz-sand-3-calibrated"), usable or not; nullptr when there is none.
const CalibratedSandPreset* calibrated_sand_preset(std::string_view name);

// Bed preparation in a box [0, box_x] x [0, box_y] x [0, inf) with its floor at z = 0.
struct BedOptions {
  double box_x_m = 0.07;           // container inner length [m]
  double box_y_m = 0.07;           // container inner width [m]
  double bed_depth_m = 0.040;      // target settled bed depth (free surface above the floor) [m]
  // Packing fraction assumed when choosing how many particles to insert [-].
  double assumed_packing = 0.50;
  // Settling ends when the mean kinetic energy per particle is below this fraction of m g d (mean particle
  // weight times mean diameter) [-], checked every 100 steps, after at least min_settle_time_s.
  double settle_ke_fraction = 1e-3;
  double min_settle_time_s = 0.05; // [s]
  double max_settle_time_s = 2.0;  // settling that has not met the threshold by then is a SolverError [s]
  // Optional compaction: a flat plate moves down onto the surface until the mean pressure under it reaches
  // compaction_pressure_Pa, holds, and is then withdrawn; the bed settles again.
  bool compacted = false;
  double compaction_pressure_Pa = 2000.0;  // [Pa]
  double compaction_speed_m_per_s = 0.05;  // plate speed [m/s]
  uint64_t seed = 1;               // random insertion (positions, sizes, shapes, orientations)
  // Particle-particle rolling friction while the bed is prepared, when the bed was prepared with another than
  // the sand's, which the intrusion uses [-]; NaN = the sand's. A bed prepared with the sand's Table 3 value
  // and pressed with less (terrafit conceal --dem's shape pairs) must say so for a re-simulation to make the
  // same beds (diagnose --confirm). JSON bed.preparation_rolling_friction, written only when set.
  double preparation_rolling_friction = std::numeric_limits<double>::quiet_NaN();
  bool IsValid(std::string* error) const;
};

// The intrusion: the foot, centred over the box, moves down at constant speed from just above the surface.
struct IntrusionOptions {
  std::string foot = "circular";   // geometry::FootShape name
  double foot_scale = 0.25;        // linear scale of the paper's foot (the paper's DEM used 1/4)
  double speed_m_per_s = 0.05;     // constant downward speed [m/s] (paper: 120 mm/min = 0.002 m/s)
  double max_depth_m = 0.010;      // stop at this depth below the free surface [m]
  double depth_step_m = 0.0005;    // force is sampled every depth step [m]
  // Force at a sample = mean over the last `average_window_m` of travel (smooths contact noise) [m].
  double average_window_m = 0.0005;
  double start_gap_m = 0.002;      // foot's lowest point starts this far above the free surface [m]
  // Quasi-static limit held: the run reports the largest inertial number I = (v / L) d sqrt(rho / p) over the
  // samples deeper than one mean diameter and flags the run if it exceeds this value [-]. L = foot width,
  // d = mean diameter, rho = particle density, p = force / cross-section.
  double inertial_number_limit = 1e-2;
  // The foot given by its dimensions (JSON key intrusion.foot_geometry, geometry/foot_json.h); its shape is
  // `foot`'s, and `foot_scale` does not apply. Unset: the paper's foot `foot` at `foot_scale`.
  std::optional<geometry::Foot> foot_geometry;
  // The foot the intrusion drives: foot_geometry, else the paper's foot at foot_scale.
  geometry::Foot solid() const;
  bool IsValid(std::string* error) const;
};

struct NumericsOptions {
  double dt_safety = 0.2;          // time step = dt_safety * Rayleigh time of the smallest sphere [-]
  // Largest accepted step as a fraction of the Rayleigh time; above it the run is refused (InputError).
  double dt_stable_limit = 0.35;
  double dt_s = 0.0;               // requested step [s]; 0 = automatic (dt_safety * Rayleigh time)
  double skin_fraction = 0.3;      // neighbour-list skin as a fraction of the largest sphere radius [-]
  // OpenMP threads; 0 = all cores. Default 1: when other processes hold the cores, a two-thread run waits at
  // its two barriers per step and can be several times slower (docs/dem.md); ask for 2 when the cores are free.
  int threads = 1;
  double gravity_m_s2 = 9.81;      // [m/s^2], acts in -z
  // Longest estimated run accepted (estimate_run, at the measured one-thread throughput per thread) [h]. A
  // policy for unattended batches, not physics: a run estimated above a day is refused before it starts.
  double max_run_hours = 24.0;
  bool IsValid(std::string* error) const;
};

struct OutputOptions {
  std::string vtk_dir;             // "" = no particle snapshots; else VTK XML (.vtp) files written here
  double vtk_every_m = 0.0025;     // snapshot every this much foot travel during intrusion [m]
  bool progress = false;           // progress bar on stderr (the CLI turns it on for a terminal)
  std::string save_bed;            // write the prepared bed here ("" = do not)
  BedFileFormat save_bed_format = BedFileFormat::kBinary;
};

struct Scenario {
  Sand sand;
  ShapeMix shape = ShapeMix::kIrregular;
  ContactModels physics;
  BedOptions bed;
  IntrusionOptions intrusion;
  NumericsOptions numerics;
  OutputOptions output;
  std::string bed_file;            // load this prepared bed instead of preparing one ("" = prepare)

  // The default scenario for a foot and a sand preset (both names; throw InputError if unknown).
  static Scenario preset(std::string_view foot, std::string_view sand);
  bool IsValid(std::string* error) const;
};

// What a run will cost, estimated from the scenario alone before anything is allocated. Scenario::IsValid
// refuses a scenario whose estimate exceeds a limit, naming the estimate and the limit (docs/robustness.md).
struct RunEstimate {
  double bodies = 0.0;        // particles inserted: assumed_packing x box x bed depth / mean particle volume
  double spheres = 0.0;       // contact spheres (a clump counts its members)
  double memory_bytes = 0.0;  // resident memory of the run [B]
  double dt_s = 0.0;          // time step [s]
  double steps = 0.0;         // time steps at most: settling (to max_settle_time_s), compaction, intrusion
  double hours = 0.0;         // wall time at kParticleStepsPerSecond per thread [h]
};
RunEstimate estimate_run(const Scenario& s);
// Largest number of bodies a bed is filled with (sample_bodies stops there).
inline constexpr std::size_t kMaxBodies = 5000000;
// Measured one-thread throughput of the DEM (docs/dem.md, bench_dem: 6.99-7.41 M) [sphere time steps / s].
inline constexpr double kParticleStepsPerSecond = 7.0e6;

// JSON reading options.
struct ScenarioReadOptions {
  // Refuse a document without "foot" and "sand" (they select the preset every key not given keeps). The CLI
  // sets it: a scenario file that does not name its foot is a mistake, not a request for the default one.
  bool require_foot_and_sand = false;
};

// JSON (docs/dem.md lists every key). Unknown keys, wrong types and invalid values throw InputError naming
// the key path (e.g. "bed.box_x_m"). Missing keys keep the preset's value; "foot" and "sand" select it.
Scenario scenario_from_json_text(const std::string& text, const std::string& source_name,
                                 const ScenarioReadOptions& options = {});
Scenario load_scenario(const std::string& path);
std::string scenario_to_json_text(const Scenario& s);  // every parameter, pretty-printed

// Progress: fraction in [0, 1] of the whole run and a short phase label ("settle", "compact", "intrude").
using ProgressFn = std::function<void(double fraction, const std::string& phase)>;

struct IntrusionResult {
  Curve curve;                     // depth_m (below the free surface), force_N, pressure_Pa; meta filled
  // Torque on the foot from the grains about its reference point, the lowest point of the foot on its axis
  // (world axes, z up), one value per curve point, averaged over the same window as the force [N m].
  std::vector<double> foot_torque_x_Nm, foot_torque_y_Nm, foot_torque_z_Nm;
  std::string scenario_json;       // scenario_to_json_text plus "run" facts (seed, version, dt, counts)
  double dt_s = 0.0;               // time step used [s]
  double rayleigh_time_s = 0.0;    // Rayleigh time of the smallest sphere [s]
  std::size_t n_bodies = 0;        // rigid particles (clumps count once)
  std::size_t n_spheres = 0;       // contact spheres
  double free_surface_z_m = 0.0;   // measured free surface height above the floor [m]
  double packing_fraction = 0.0;   // settled solid fraction of the bed [-]
  double max_inertial_number = 0.0;  // over samples with force > 0 [-]
  bool quasi_static = true;        // max_inertial_number <= intrusion.inertial_number_limit
  std::size_t steps = 0;           // total time steps (preparation + intrusion)
  std::size_t intrusion_steps = 0;
  // Threads: `threads` is the requested count (numerics.threads, 0 resolved to the cores), which fixes the
  // force loop's chunks and so the result; the contention fallback (System::step) may run steps on one thread
  // instead. Intrusion steps run on one thread and on `threads` > 1 (their sum is intrusion_steps; below
  // 5,000 spheres every step runs on one), and the count that ran more than half of them (1 or threads).
  int threads = 1;
  std::size_t intrusion_steps_one_thread = 0, intrusion_steps_parallel = 0;
  int threads_used = 1;
  double wall_seconds = 0.0;       // elapsed time of the whole run [s]
  double intrusion_wall_seconds = 0.0;
  double cpu_seconds = 0.0;        // process CPU time of the whole run, all threads [s]
  double intrusion_cpu_seconds = 0.0;
};

// Runs the scenario (prepare or load the bed, intrude, sample). Throws InputError for an invalid scenario
// (including a time step above the stable limit) and SolverError if the bed does not settle.
IntrusionResult run_intrusion_detailed(const Scenario& scenario, const ProgressFn& progress = {});
Curve run_intrusion(const Scenario& scenario);
// The curve CSV of `terrafit simulate`: io::write_curve_csv's columns plus torque_x_Nm, torque_y_Nm, torque_z_Nm
// (the foot torque above; curve readers ignore the extra columns, docs/data-format.md).
void write_intrusion_csv(const std::string& path, const IntrusionResult& result);

// Library version string written into the scenario JSON.
std::string_view dem_version();

}  // namespace terrafit::dem
