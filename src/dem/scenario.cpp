// Scenario: enum names, sand presets (Han et al. 2020, Tables 1-3), validation and JSON I/O.
#include "terrafit/dem/scenario.h"

#include <unistd.h>

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "terrafit/dem/bed.h"
#include "terrafit/dem/contact.h"
#include "terrafit/error.h"
#include "terrafit/geometry/foot.h"
#include "terrafit/geometry/foot_json.h"
#include "terrafit/io/csv.h"
#include "terrafit/io/json_input.h"
#include "terrafit/io/number_format.h"

namespace terrafit::dem {

using nlohmann::json;

std::string_view dem_version() { return "terrafit-dem 0.1.0"; }

// ---- enums --------------------------------------------------------------------------------------------------
namespace {
template <typename E, std::size_t N>
E enum_from(std::string_view s, const std::pair<E, const char*> (&table)[N], const char* what) {
  std::string names;
  for (const auto& [e, n] : table) {
    if (s == n) return e;
    names += (names.empty() ? "" : ", ") + std::string(n);
  }
  throw InputError(std::string("unknown ") + what + " '" + std::string(s) + "' (expected one of: " + names + ")");
}
template <typename E, std::size_t N>
std::string_view enum_to(E v, const std::pair<E, const char*> (&table)[N]) {
  for (const auto& [e, n] : table)
    if (e == v) return n;
  return table[0].second;
}
const std::pair<NormalModel, const char*> kNormal[] = {{NormalModel::kNone, "none"}, {NormalModel::kHertz, "hertz"}};
const std::pair<TangentialModel, const char*> kTangential[] = {{TangentialModel::kNone, "none"},
                                                               {TangentialModel::kMindlin, "mindlin"}};
const std::pair<DampingModel, const char*> kDamping[] = {{DampingModel::kNone, "none"},
                                                         {DampingModel::kRestitution, "restitution"}};
const std::pair<RollingModel, const char*> kRolling[] = {{RollingModel::kNone, "none"},
                                                         {RollingModel::kConstantTorque, "constant-torque"},
                                                         {RollingModel::kEdemCdt, "edem-cdt"}};
const std::pair<CohesionModel, const char*> kCohesion[] = {{CohesionModel::kNone, "none"},
                                                           {CohesionModel::kSjkr, "sjkr"}};
const std::pair<ShapeMix, const char*> kShape[] = {{ShapeMix::kIrregular, "irregular"}, {ShapeMix::kSpheres, "spheres"}};
const std::pair<BedFileFormat, const char*> kBedFormat[] = {{BedFileFormat::kBinary, "binary"},
                                                            {BedFileFormat::kJson, "json"}};
}  // namespace

std::string_view to_string(NormalModel v) { return enum_to(v, kNormal); }
std::string_view to_string(TangentialModel v) { return enum_to(v, kTangential); }
std::string_view to_string(DampingModel v) { return enum_to(v, kDamping); }
std::string_view to_string(RollingModel v) { return enum_to(v, kRolling); }
std::string_view to_string(CohesionModel v) { return enum_to(v, kCohesion); }
std::string_view to_string(ShapeMix v) { return enum_to(v, kShape); }
NormalModel normal_model_from_string(std::string_view s) { return enum_from(s, kNormal, "normal model"); }
TangentialModel tangential_model_from_string(std::string_view s) {
  return enum_from(s, kTangential, "tangential model");
}
DampingModel damping_model_from_string(std::string_view s) { return enum_from(s, kDamping, "damping model"); }
RollingModel rolling_model_from_string(std::string_view s) { return enum_from(s, kRolling, "rolling model"); }
CohesionModel cohesion_model_from_string(std::string_view s) { return enum_from(s, kCohesion, "cohesion model"); }
ShapeMix shape_mix_from_string(std::string_view s) { return enum_from(s, kShape, "particle shape mix"); }

// ---- validation ---------------------------------------------------------------------------------------------
namespace {
bool fail(std::string* error, const std::string& msg) {
  if (error) *error = msg;
  return false;
}
bool finite_pos(double v) { return std::isfinite(v) && v > 0.0; }
bool finite_nonneg(double v) { return std::isfinite(v) && v >= 0.0; }
double physical_memory_bytes() {
  const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGE_SIZE);
  return pages > 0 && page > 0 ? static_cast<double>(pages) * static_cast<double>(page) : 0.0;
}
bool within_run_limits(const Scenario& s, std::string* error);
}  // namespace

bool ContactModels::IsValid(std::string* error) const {
  if (tangential != TangentialModel::kNone && normal == NormalModel::kNone)
    return fail(error, "physics.tangential needs physics.normal (the Coulomb cap uses the normal force)");
  if (rolling != RollingModel::kNone && normal == NormalModel::kNone)
    return fail(error, "physics.rolling needs physics.normal");
  return true;
}

bool Material::IsValid(std::string* error) const {
  if (!finite_pos(density_kg_m3)) return fail(error, "density_kg_m3 must be positive");
  if (!finite_pos(shear_modulus_Pa)) return fail(error, "shear_modulus_Pa must be positive");
  if (!(poisson >= 0.0 && poisson < 0.5)) return fail(error, "poisson must be in [0, 0.5)");
  return true;
}

bool PairParameters::IsValid(std::string* error) const {
  if (!(restitution > 0.0 && restitution <= 1.0)) return fail(error, "restitution must be in (0, 1]");
  if (!finite_nonneg(friction)) return fail(error, "friction must be >= 0");
  if (!finite_nonneg(rolling_friction)) return fail(error, "rolling_friction must be >= 0");
  if (!finite_nonneg(cohesion_energy_density_J_m3)) return fail(error, "cohesion_energy_density_J_m3 must be >= 0");
  return true;
}

bool Sand::IsValid(std::string* error) const {
  std::string e;
  if (size_distribution.empty()) return fail(error, "sand.size_distribution is empty");
  double total = 0.0;
  for (std::size_t k = 0; k < size_distribution.size(); ++k) {
    const SizeClass& c = size_distribution[k];
    const std::string at = "sand.size_distribution[" + std::to_string(k) + "]";
    if (!finite_nonneg(c.d_min_m) || !finite_pos(c.d_max_m) || !(c.d_max_m > c.d_min_m))
      return fail(error, at + ": need 0 <= d_min_m < d_max_m (sizes in m)");
    if (!finite_nonneg(c.mass_fraction)) return fail(error, at + ".mass_fraction must be >= 0");
    // A sieve analysis's finest class starts at 0 mm (the pan). Simulated as given, its grains would be
    // arbitrarily small, and the Rayleigh time step with them; the class must be cut at a finest simulated size.
    if (c.d_min_m <= 0.0 && c.mass_fraction > 0.0 && c.d_max_m > min_diameter_m && !(min_diameter_m > 0.0))
      return fail(error, at + " starts at 0 mm (a sieve's pan) and sand.min_diameter_m is 0: expected "
                             "sand.min_diameter_m > 0, the finest grain to simulate (quartz-sand-1 uses this class's "
                             "upper size, 0.3 mm, and leaves the finer 3.3 % out), or d_min_m > 0");
    if (c.d_max_m > min_diameter_m) total += c.mass_fraction;
  }
  if (!(total > 0.0)) return fail(error, "sand: no size class is coarser than sand.min_diameter_m");
  if (!finite_nonneg(min_diameter_m)) return fail(error, "sand.min_diameter_m must be >= 0");
  if (!(std::isfinite(size_scale) && size_scale >= 1.0)) return fail(error, "sand.size_scale must be >= 1");
  if (!finite_nonneg(share_sphere) || !finite_nonneg(share_strip) || !finite_nonneg(share_polygon) ||
      !(share_sphere + share_strip + share_polygon > 0.0))
    return fail(error, "sand shape shares must be >= 0 and not all zero");
  if (!particle.IsValid(&e)) return fail(error, "sand.particle." + e);
  if (!foot_material.IsValid(&e)) return fail(error, "sand.foot_material." + e);
  if (!wall_material.IsValid(&e)) return fail(error, "sand.wall_material." + e);
  if (!particle_particle.IsValid(&e)) return fail(error, "sand.particle_particle." + e);
  if (!particle_foot.IsValid(&e)) return fail(error, "sand.particle_foot." + e);
  if (!particle_wall.IsValid(&e)) return fail(error, "sand.particle_wall." + e);
  return true;
}

bool BedOptions::IsValid(std::string* error) const {
  if (!finite_pos(box_x_m) || !finite_pos(box_y_m)) return fail(error, "bed.box_x_m and bed.box_y_m must be positive");
  if (!finite_pos(bed_depth_m)) return fail(error, "bed.bed_depth_m must be positive");
  if (!(assumed_packing > 0.05 && assumed_packing < 0.75)) return fail(error, "bed.assumed_packing must be in (0.05, 0.75)");
  if (!finite_pos(settle_ke_fraction)) return fail(error, "bed.settle_ke_fraction must be positive");
  if (!finite_nonneg(min_settle_time_s) || !finite_pos(max_settle_time_s) || max_settle_time_s < min_settle_time_s)
    return fail(error, "bed: need 0 <= min_settle_time_s <= max_settle_time_s");
  if (!finite_pos(compaction_pressure_Pa)) return fail(error, "bed.compaction_pressure_Pa must be positive");
  if (!finite_pos(compaction_speed_m_per_s)) return fail(error, "bed.compaction_speed_m_per_s must be positive");
  if (!std::isnan(preparation_rolling_friction) && !finite_nonneg(preparation_rolling_friction))
    return fail(error, "bed.preparation_rolling_friction must be >= 0");
  return true;
}

geometry::Foot IntrusionOptions::solid() const {
  return foot_geometry ? *foot_geometry : geometry::Foot::paper(foot, foot_scale);
}

bool IntrusionOptions::IsValid(std::string* error) const {
  try {
    (void)geometry::foot_shape_from_string(foot);
  } catch (const InputError& e) {
    return fail(error, std::string("intrusion.foot: ") + e.what());
  }
  if (!finite_pos(foot_scale)) return fail(error, "intrusion.foot_scale must be positive");
  if (foot_geometry) {
    try {
      foot_geometry->validate();
    } catch (const InputError& e) {
      return fail(error, std::string("intrusion.foot_geometry: ") + e.what());
    }
    if (foot_geometry->shape != geometry::foot_shape_from_string(foot))
      return fail(error, "intrusion.foot_geometry is a " + foot_geometry->name() + " foot but the scenario's foot is '" +
                             foot + "'");
  }
  if (!finite_pos(speed_m_per_s)) return fail(error, "intrusion.speed_m_per_s must be positive");
  if (!finite_pos(max_depth_m)) return fail(error, "intrusion.max_depth_m must be positive");
  if (!finite_pos(depth_step_m) || depth_step_m > max_depth_m)
    return fail(error, "intrusion.depth_step_m must be positive and <= max_depth_m");
  if (!finite_pos(average_window_m)) return fail(error, "intrusion.average_window_m must be positive");
  if (!finite_nonneg(start_gap_m)) return fail(error, "intrusion.start_gap_m must be >= 0");
  if (!finite_pos(inertial_number_limit)) return fail(error, "intrusion.inertial_number_limit must be positive");
  return true;
}

bool NumericsOptions::IsValid(std::string* error) const {
  if (!finite_pos(dt_safety) || dt_safety > dt_stable_limit)
    return fail(error, "numerics.dt_safety must be positive and <= numerics.dt_stable_limit");
  if (!(dt_stable_limit > 0.0 && dt_stable_limit <= 0.5)) return fail(error, "numerics.dt_stable_limit must be in (0, 0.5]");
  if (!finite_nonneg(dt_s)) return fail(error, "numerics.dt_s must be >= 0");
  if (!(skin_fraction >= 0.05 && skin_fraction <= 2.0)) return fail(error, "numerics.skin_fraction must be in [0.05, 2]");
  if (threads < 0 || threads > 256) return fail(error, "numerics.threads must be in [0, 256]");
  if (!finite_nonneg(gravity_m_s2)) return fail(error, "numerics.gravity_m_s2 must be >= 0");
  if (!finite_pos(max_run_hours)) return fail(error, "numerics.max_run_hours must be positive");
  return true;
}

bool Scenario::IsValid(std::string* error) const {
  std::string e;
  if (!sand.IsValid(&e)) return fail(error, e);
  if (!physics.IsValid(&e)) return fail(error, e);
  if (!bed.IsValid(&e)) return fail(error, e);
  if (!intrusion.IsValid(&e)) return fail(error, e);
  if (!numerics.IsValid(&e)) return fail(error, e);
  if (!(output.vtk_every_m > 0.0)) return fail(error, "output.vtk_every_m must be positive");
  // Geometry: the foot must fit in the box with room for grains, and the bed must be deeper than the intrusion.
  const geometry::Foot f = intrusion.solid();
  double d_max = 0.0;
  for (const auto& c : sand.size_distribution) d_max = std::max(d_max, c.d_max_m);
  d_max *= sand.size_scale;
  if (f.extent_x_m() + 2.0 * d_max > bed.box_x_m || f.extent_y_m() + 2.0 * d_max > bed.box_y_m)
    return fail(error, "bed.box_x_m/box_y_m: the " + f.name() + " foot (" + std::to_string(f.extent_x_m()) + " x " +
                           std::to_string(f.extent_y_m()) + " m) plus two largest grains does not fit in the box");
  if (intrusion.max_depth_m + 2.0 * d_max > bed.bed_depth_m)
    return fail(error, "intrusion.max_depth_m: the intrusion must end at least two largest grains (" +
                           std::to_string(2.0 * d_max) + " m) above the floor of a " +
                           std::to_string(bed.bed_depth_m) + " m bed");
  if (bed.bed_depth_m < 3.0 * d_max) return fail(error, "bed.bed_depth_m must be at least three largest grains");
  return within_run_limits(*this, error);
}

// ---- run estimate and limits ----------------------------------------------------------------------------------
namespace {
// Resident memory of a run [B]: a fixed part (program, libraries, clump templates; 29.5 MB measured for 3722
// bodies), ~500 B per body (System's 29 doubles of state plus two BodyState copies: sampled and prepared bed), and
// per contact sphere the rest of the measured slope: max RSS 29.5 MB -> 122.1 MB from 3722 to 34780 bodies (11946
// to 111578 spheres) gives (92.6 MB - 31058 x 500 B) / 99632 = 800 B (docs/robustness.md).
constexpr double kBaseBytes = 30e6, kBytesPerBody = 500.0, kBytesPerSphere = 800.0;
}  // namespace

RunEstimate estimate_run(const Scenario& s) {
  RunEstimate e;
  const std::vector<SizeClass> cls = used_size_classes(s.sand);
  // Number-mean particle volume: a class's number share is its mass share / mean d^3 (d uniform in the class),
  // as sample_bodies draws them; the mean volume is pi/6 sum(m) / sum(m / mean_d3).
  double mass = 0.0, number = 0.0, d_max = 0.0;
  for (const SizeClass& c : cls) {
    const double a = c.d_min_m, b = c.d_max_m;
    const double mean_d3 = (std::pow(b, 4) - std::pow(a, 4)) / (4.0 * (b - a));
    mass += c.mass_fraction;
    number += c.mass_fraction / mean_d3;
    d_max = std::max(d_max, b);
  }
  if (!(number > 0.0)) return e;
  const double kPi = 3.14159265358979323846;
  const double mean_volume = kPi / 6.0 * mass / number;
  e.bodies = s.bed.assumed_packing * s.bed.box_x_m * s.bed.box_y_m * s.bed.bed_depth_m / mean_volume;
  double members = 1.0;
  if (s.shape == ShapeMix::kIrregular) {
    const double share[3] = {s.sand.share_sphere, s.sand.share_strip, s.sand.share_polygon};
    const double total = share[0] + share[1] + share[2];
    members = 0.0;
    for (int k = 0; k < 3; ++k)
      members += share[k] / total * static_cast<double>(clump_template(static_cast<ParticleShape>(k)).members.size());
  }
  e.spheres = e.bodies * members;
  e.memory_bytes = kBaseBytes + e.bodies * kBytesPerBody + e.spheres * kBytesPerSphere;
  const double tr = rayleigh_time(smallest_sphere_radius(s), s.sand.particle);
  e.dt_s = s.numerics.dt_s > 0.0 ? s.numerics.dt_s : s.numerics.dt_safety * tr;
  // Simulated time at most: settling to its limit (twice when compacted), the compaction plate's travel down and
  // back (bounded as bed.cpp bounds it: 2 x bed top / speed + 0.1 s), the intrusion's travel.
  double t = s.bed_file.empty() ? s.bed.max_settle_time_s : 0.0;
  if (s.bed_file.empty() && s.bed.compacted)
    t += s.bed.max_settle_time_s + 2.0 * (2.0 * (s.bed.bed_depth_m + d_max) / s.bed.compaction_speed_m_per_s + 0.1);
  t += (s.intrusion.start_gap_m + s.intrusion.max_depth_m + d_max) / s.intrusion.speed_m_per_s;
  e.steps = t / e.dt_s;
  const double threads = s.numerics.threads > 0 ? s.numerics.threads : 1.0;
  e.hours = e.spheres * e.steps / (kParticleStepsPerSecond * threads) / 3600.0;
  return e;
}

namespace {
bool within_run_limits(const Scenario& s, std::string* error) {
  const RunEstimate e = estimate_run(s);
  if (e.bodies > static_cast<double>(kMaxBodies))
    return fail(error, "bed: the box (" + io::number::significant(s.bed.box_x_m, 3) + " x " +
                           io::number::significant(s.bed.box_y_m, 3) + " x " +
                           io::number::significant(s.bed.bed_depth_m, 3) + " m) holds an estimated " +
                           io::number::significant(e.bodies, 3) + " particles, above the limit of " +
                           io::number::significant(static_cast<double>(kMaxBodies), 3) +
                           " (estimated memory " + io::number::significant(e.memory_bytes / 1e9, 3) +
                           " GB); expected a smaller box or a larger sand.size_scale");
  const double ram = physical_memory_bytes();
  if (ram > 0.0 && e.memory_bytes > ram)
    return fail(error, "bed: an estimated " + io::number::significant(e.bodies, 3) +
                           " particles need about " + io::number::significant(e.memory_bytes / 1e9, 3) +
                           " GB, above this machine's " + io::number::significant(ram / 1e9, 3) +
                           " GB of memory");
  // A force sample must see at least one time step of travel, or the curve has empty or repeated samples and the
  // sample loop's cost grows without bound (it scans every sample in the averaging window each step).
  const double travel = s.intrusion.speed_m_per_s * e.dt_s;
  if (s.intrusion.depth_step_m < travel)
    return fail(error, "intrusion.depth_step_m: " + io::number::significant(s.intrusion.depth_step_m, 3) +
                           " m is less than the foot's travel in one time step (" +
                           io::number::significant(travel, 3) + " m = speed " +
                           io::number::significant(s.intrusion.speed_m_per_s, 3) + " m/s x dt " +
                           io::number::significant(e.dt_s, 3) +
                           " s); expected >= " + io::number::significant(travel, 3));
  if (s.intrusion.average_window_m < travel)
    return fail(error,
                "intrusion.average_window_m: " + io::number::significant(s.intrusion.average_window_m, 3) +
                    " m is less than the foot's travel in one time step (" +
                    io::number::significant(travel, 3) + " m)");
  if (!(e.hours <= s.numerics.max_run_hours)) {
    const std::string what = s.numerics.dt_s > 0.0
                                 ? "numerics.dt_s " + io::number::significant(s.numerics.dt_s, 3) + " s"
                                 : "the scenario";
    return fail(error, what + ": estimated " + io::number::significant(e.steps, 3) + " time steps of dt " +
                           io::number::significant(e.dt_s, 3) + " s for " +
                           io::number::significant(e.spheres, 3) +
                           " spheres = " + io::number::significant(e.hours, 3) + " h at " +
                           io::number::significant(kParticleStepsPerSecond, 3) +
                           " sphere-steps/s per thread, above the limit numerics.max_run_hours = " +
                           io::number::significant(s.numerics.max_run_hours, 3) + " h");
  }
  return true;
}
}  // namespace

// ---- presets ------------------------------------------------------------------------------------------------
namespace {
// A confirmation value not measured (fewer than two beds gave it).
[[maybe_unused]] constexpr double kNoValue = std::numeric_limits<double>::quiet_NaN();
}  // namespace

// The calibrated presets: `terrafit calibrate-dem` on the drawing plate (angle of stability and bulk density of
// Table 2), shape mix, the base preset's size scale, 3 x 3 design x 2 bed seeds, 3 confirmation beds, default
// static range 0.1-1.2, rolling range 0-0.1. The measured runs, their surfaces and what they mean:
// docs/dem-calibration.md ("Measured", "Calibrated presets"). Values as calibrate-dem printed them (the chosen set
// is a point of its 201 x 201 grid, the intervals percentiles of 400 drawn choices).
const std::vector<CalibratedSandPreset>& calibrated_sand_presets() {
  static const std::vector<CalibratedSandPreset> table = {
      {.name = "quartz-sand-1-calibrated",
       .base = "quartz-sand-1",
       .usable = true,
       .command = "terrafit calibrate-dem --sand quartz-sand-1 --replicates 2 --verify 3 --rolling-range 0,0.1 "
                  "--seed 301",
       .seed = 301,
       .static_friction = 0.1935, .static_lo95 = 0.155, .static_hi95 = 0.375,
       .rolling_friction = 0.076, .rolling_lo95 = 0, .rolling_hi95 = 0.1,
       .confirm_beds = 3, .confirm_angles = 3,
       .confirm_angle_deg = 32.85, .confirm_angle_lo95 = 28.14, .confirm_angle_hi95 = 37.55,
       .confirm_density_kg_m3 = 1455, .confirm_density_lo95 = 1419, .confirm_density_hi95 = 1492,
       .angle_resolved = false,
       .note = "density confirmed (target 1464.4 inside); the angle consistent (target 30.93 inside) but not "
               "resolved (+-4.7 deg on 3 beds), 77 % of the box matches the angle at 95 %: the density places the set"},
      {.name = "quartz-sand-2-calibrated",
       .base = "quartz-sand-2",
       .usable = false,
       .command = "terrafit calibrate-dem --sand quartz-sand-2 --replicates 2 --verify 3 --rolling-range 0,0.1 "
                  "--seed 401",
       .seed = 401,
       .note = "the angle surface does not follow the response over the box (lack of fit p = 0.037, R^2 0.85): by "
               "the method's rule (docs/dem-calibration.md, Method 4) narrow the box around the contour and run "
               "again; the set it gave (static 0.32 [0.254, 0.485], rolling 0.0615 [0.002, 0.1]; confirmation "
               "angle 27.66 deg [19.15, 36.16] against 31.47, density 1374 [1330, 1419] kg/m^3 against 1394.9) "
               "is therefore not a preset"},
      {.name = "quartz-sand-3-calibrated",
       .base = "quartz-sand-3",
       .usable = true,
       .command = "terrafit calibrate-dem --sand quartz-sand-3 --replicates 2 --verify 3 --rolling-range 0,0.1 "
                  "--seed 201",
       .seed = 201,
       .static_friction = 0.914, .static_lo95 = 0.595, .static_hi95 = 1.2,
       .rolling_friction = 0.0365, .rolling_lo95 = 0.017, .rolling_hi95 = 0.1,
       .confirm_beds = 3, .confirm_angles = 2,
       .confirm_angle_deg = 30.40, .confirm_angle_lo95 = -38.98, .confirm_angle_hi95 = 99.78,
       .confirm_density_kg_m3 = 1279, .confirm_density_lo95 = 1252, .confirm_density_hi95 = 1307,
       .angle_resolved = false,
       .note = "density confirmed (target 1294.6 inside); the angle not: beds gave 35.9 and 24.9 deg and the third "
               "stood, 74 % of the box matches the angle at 95 %: the density places the set"},
  };
  return table;
}

const CalibratedSandPreset* calibrated_sand_preset(std::string_view name) {
  for (const CalibratedSandPreset& p : calibrated_sand_presets())
    if (p.name == name) return &p;
  return nullptr;
}

std::vector<std::string> paper_sand_names() { return {"quartz-sand-1", "quartz-sand-2", "quartz-sand-3"}; }

std::vector<std::string> sand_preset_names() {
  std::vector<std::string> names = paper_sand_names();
  for (const CalibratedSandPreset& p : calibrated_sand_presets())
    if (p.usable) names.emplace_back(p.name);
  return names;
}

std::string sand_preset_list() {
  const std::vector<std::string> names = sand_preset_names();
  std::string list;
  for (std::size_t k = 0; k < names.size(); ++k)
    list += (k == 0 ? "" : (k + 1 == names.size() ? " or " : ", ")) + names[k];
  return list;
}

std::string_view base_sand_name(std::string_view name) {
  const CalibratedSandPreset* p = calibrated_sand_preset(name);
  return p ? p->base : name;
}

Sand sand_preset(std::string_view name) {
  if (const CalibratedSandPreset* p = calibrated_sand_preset(name)) {
    if (!p->usable)
      throw InputError("sand '" + std::string(name) + "' is not a preset: its calibration (" + std::string(p->command) +
                       ") gave no usable set: " + std::string(p->note) + " (expected " + sand_preset_list() + ")");
    Sand s = sand_preset(p->base);
    s.name = std::string(name);
    s.particle_particle.friction = p->static_friction;
    s.particle_particle.rolling_friction = p->rolling_friction;
    return s;
  }
  Sand s;
  s.name = std::string(name);
  // Particle-steel (Sec. 2.4) for the foot and the container walls.
  s.particle_foot = {0.3, 0.3, 0.2, 0.0};
  s.particle_wall = {0.3, 0.3, 0.2, 0.0};
  s.particle.density_kg_m3 = 2650.0;  // quartz; the paper gives no solid density
  s.particle.poisson = 0.48;          // Table 2
  if (name == "quartz-sand-1") {
    s.size_distribution = {{0.0, 0.3e-3, 0.033}, {0.3e-3, 0.63e-3, 0.138}, {0.63e-3, 1.25e-3, 0.829}};
    s.min_diameter_m = 0.3e-3;
    s.size_scale = 5.0;
    s.particle.shear_modulus_Pa = 8.12e6;
    s.particle_particle = {0.55, 0.32, 0.05, 0.0};
  } else if (name == "quartz-sand-2") {
    s.size_distribution = {{0.3e-3, 0.63e-3, 0.028}, {0.63e-3, 1.25e-3, 0.65}, {1.25e-3, 1.6e-3, 0.32}};
    s.min_diameter_m = 0.63e-3;  // the 2.8 % below 0.63 mm are left out
    s.size_scale = 4.0;
    s.particle.shear_modulus_Pa = 5.85e6;
    s.particle_particle = {0.15, 0.2, 0.2, 0.0};
  } else if (name == "quartz-sand-3") {
    s.size_distribution = {{0.63e-3, 1.25e-3, 0.25}, {1.25e-3, 1.6e-3, 0.435}, {1.6e-3, 3.0e-3, 0.315}};
    s.min_diameter_m = 0.63e-3;
    s.size_scale = 3.2;
    s.particle.shear_modulus_Pa = 5.28e6;
    s.particle_particle = {0.35, 1.16, 0.0, 0.0};
  } else {
    throw InputError("unknown sand '" + std::string(name) + "' (expected " + sand_preset_list() + ")");
  }
  return s;
}

Scenario Scenario::preset(std::string_view foot, std::string_view sand) {
  Scenario s;
  s.sand = sand_preset(sand);
  s.intrusion.foot = std::string(geometry::to_string(geometry::foot_shape_from_string(foot)));
  return s;
}

// ---- JSON ---------------------------------------------------------------------------------------------------
namespace {

void read_material(io::JsonFields r, Material& m) {
  r.read("density_kg_m3", m.density_kg_m3);
  r.read("shear_modulus_Pa", m.shear_modulus_Pa);
  r.read("poisson", m.poisson);
  r.finish();
}
void read_pair(io::JsonFields r, PairParameters& p) {
  r.read("restitution", p.restitution);
  r.read("friction", p.friction);
  r.read("rolling_friction", p.rolling_friction);
  r.read("cohesion_energy_density_J_m3", p.cohesion_energy_density_J_m3);
  r.finish();
}
json material_json(const Material& m) {
  return {{"density_kg_m3", m.density_kg_m3}, {"shear_modulus_Pa", m.shear_modulus_Pa}, {"poisson", m.poisson}};
}
json pair_json(const PairParameters& p) {
  return {{"restitution", p.restitution}, {"friction", p.friction}, {"rolling_friction", p.rolling_friction},
          {"cohesion_energy_density_J_m3", p.cohesion_energy_density_J_m3}};
}

}  // namespace

Scenario scenario_from_json_text(const std::string& text, const std::string& source,
                                 const ScenarioReadOptions& options) {
  const json j = io::parse_json(text, source);
  io::JsonFields root(j, source);
  if (options.require_foot_and_sand)
    for (const char* key : {"foot", "sand"})
      if (!j.contains(key) && !(key[0] == 'f' && j.is_object() && j.contains("intrusion") &&
                                j["intrusion"].is_object() && j["intrusion"].contains("foot")))
        root.fail(key, std::string("missing: expected the ") +
                          (key[0] == 'f' ? "foot (hemispherical, semicylindrical, rectangular or circular)"
                                         : "sand preset (" + sand_preset_list() + ")") +
                          "; it selects the preset that every key not given keeps");
  std::string foot = "circular", sand = "quartz-sand-3";
  root.read("foot", foot);
  root.read("sand", sand);
  Scenario s;
  try {
    s = Scenario::preset(foot, sand);
  } catch (const InputError& e) {
    root.fail(root.has("sand") ? "sand" : "foot", e.what());
  }
  root.read_enum("shape", s.shape, shape_mix_from_string);
  root.read("bed_file", s.bed_file);
  root.ignore("run");      // facts written by a previous run (informative)
  root.ignore("version");
  if (root.has("physics")) {
    io::JsonFields r = root.sub("physics");
    r.read_enum("normal", s.physics.normal, normal_model_from_string);
    r.read_enum("tangential", s.physics.tangential, tangential_model_from_string);
    r.read_enum("damping", s.physics.damping, damping_model_from_string);
    r.read_enum("rolling", s.physics.rolling, rolling_model_from_string);
    r.read_enum("cohesion", s.physics.cohesion, cohesion_model_from_string);
    r.finish();
  }
  if (root.has("sand_parameters")) {
    io::JsonFields r = root.sub("sand_parameters");
    r.read("size_scale", s.sand.size_scale);
    r.read("min_diameter_m", s.sand.min_diameter_m);
    r.read("share_sphere", s.sand.share_sphere);
    r.read("share_strip", s.sand.share_strip);
    r.read("share_polygon", s.sand.share_polygon);
    if (r.has("size_distribution")) {
      const json& a = r.raw("size_distribution");
      if (!a.is_array()) r.fail("size_distribution", "expected an array of {d_min_m, d_max_m, mass_fraction}");
      s.sand.size_distribution.clear();
      for (std::size_t k = 0; k < a.size(); ++k) {
        io::JsonFields c(a[k], source, r.at("size_distribution[" + std::to_string(k) + "]"));
        SizeClass sc;
        c.read("d_min_m", sc.d_min_m);
        c.read("d_max_m", sc.d_max_m);
        c.read("mass_fraction", sc.mass_fraction);
        c.finish();
        if (sc.d_min_m < 0.0 || sc.d_max_m <= 0.0)
          c.fail("d_max_m", "sizes must not be negative (found d_min_m " + std::to_string(sc.d_min_m) +
                               ", d_max_m " + std::to_string(sc.d_max_m) + ")");
        s.sand.size_distribution.push_back(sc);
      }
    }
    if (r.has("particle")) read_material(r.sub("particle"), s.sand.particle);
    if (r.has("foot_material")) read_material(r.sub("foot_material"), s.sand.foot_material);
    if (r.has("wall_material")) read_material(r.sub("wall_material"), s.sand.wall_material);
    if (r.has("particle_particle")) read_pair(r.sub("particle_particle"), s.sand.particle_particle);
    if (r.has("particle_foot")) read_pair(r.sub("particle_foot"), s.sand.particle_foot);
    if (r.has("particle_wall")) read_pair(r.sub("particle_wall"), s.sand.particle_wall);
    r.finish();
  }
  if (root.has("bed")) {
    io::JsonFields r = root.sub("bed");
    r.read("box_x_m", s.bed.box_x_m);
    r.read("box_y_m", s.bed.box_y_m);
    r.read("bed_depth_m", s.bed.bed_depth_m);
    r.read("assumed_packing", s.bed.assumed_packing);
    r.read("settle_ke_fraction", s.bed.settle_ke_fraction);
    r.read("min_settle_time_s", s.bed.min_settle_time_s);
    r.read("max_settle_time_s", s.bed.max_settle_time_s);
    r.read("compacted", s.bed.compacted);
    r.read("compaction_pressure_Pa", s.bed.compaction_pressure_Pa);
    r.read("compaction_speed_m_per_s", s.bed.compaction_speed_m_per_s);
    r.read("seed", s.bed.seed);
    r.read("preparation_rolling_friction", s.bed.preparation_rolling_friction);
    r.finish();
  }
  if (root.has("intrusion")) {
    io::JsonFields r = root.sub("intrusion");
    std::string f = s.intrusion.foot;
    r.read("foot", f);
    if (f != s.intrusion.foot && root.has("foot")) r.fail("foot", "conflicts with the top-level 'foot'");
    s.intrusion.foot = f;
    r.read("foot_scale", s.intrusion.foot_scale);
    if (r.has("foot_geometry") && !r.doc().at("foot_geometry").is_null()) {
      s.intrusion.foot_geometry = geometry::foot_from_json(r.doc().at("foot_geometry"), source + ": intrusion.foot_geometry");
      if (!root.has("foot") && !r.has("foot")) s.intrusion.foot = s.intrusion.foot_geometry->name();
    }
    r.read("speed_m_per_s", s.intrusion.speed_m_per_s);
    r.read("max_depth_m", s.intrusion.max_depth_m);
    r.read("depth_step_m", s.intrusion.depth_step_m);
    r.read("average_window_m", s.intrusion.average_window_m);
    r.read("start_gap_m", s.intrusion.start_gap_m);
    r.read("inertial_number_limit", s.intrusion.inertial_number_limit);
    r.finish();
  }
  if (root.has("numerics")) {
    io::JsonFields r = root.sub("numerics");
    r.read("dt_safety", s.numerics.dt_safety);
    r.read("dt_stable_limit", s.numerics.dt_stable_limit);
    r.read("dt_s", s.numerics.dt_s);
    r.read("skin_fraction", s.numerics.skin_fraction);
    r.read("threads", s.numerics.threads);
    r.read("gravity_m_s2", s.numerics.gravity_m_s2);
    r.read("max_run_hours", s.numerics.max_run_hours);
    r.finish();
  }
  if (root.has("output")) {
    io::JsonFields r = root.sub("output");
    r.read("vtk_dir", s.output.vtk_dir);
    r.read("vtk_every_m", s.output.vtk_every_m);
    r.read("progress", s.output.progress);
    r.read("save_bed", s.output.save_bed);
    r.read_enum("save_bed_format", s.output.save_bed_format,
                  [](std::string_view v) { return enum_from(v, kBedFormat, "bed file format"); });
    r.finish();
  }
  root.finish();
  std::string e;
  if (!s.IsValid(&e)) throw InputError(source + ": " + e);
  return s;
}

Scenario load_scenario(const std::string& path) { return scenario_from_json_text(io::read_file(path), path); }

std::string scenario_to_json_text(const Scenario& s) {
  json j;
  j["version"] = std::string(dem_version());
  j["foot"] = s.intrusion.foot;
  j["sand"] = s.sand.name;
  j["shape"] = std::string(to_string(s.shape));
  j["bed_file"] = s.bed_file;
  j["physics"] = {{"normal", to_string(s.physics.normal)},
                  {"tangential", to_string(s.physics.tangential)},
                  {"damping", to_string(s.physics.damping)},
                  {"rolling", to_string(s.physics.rolling)},
                  {"cohesion", to_string(s.physics.cohesion)}};
  json psd = json::array();
  for (const auto& c : s.sand.size_distribution)
    psd.push_back({{"d_min_m", c.d_min_m}, {"d_max_m", c.d_max_m}, {"mass_fraction", c.mass_fraction}});
  j["sand_parameters"] = {{"size_scale", s.sand.size_scale},
                          {"min_diameter_m", s.sand.min_diameter_m},
                          {"share_sphere", s.sand.share_sphere},
                          {"share_strip", s.sand.share_strip},
                          {"share_polygon", s.sand.share_polygon},
                          {"size_distribution", psd},
                          {"particle", material_json(s.sand.particle)},
                          {"foot_material", material_json(s.sand.foot_material)},
                          {"wall_material", material_json(s.sand.wall_material)},
                          {"particle_particle", pair_json(s.sand.particle_particle)},
                          {"particle_foot", pair_json(s.sand.particle_foot)},
                          {"particle_wall", pair_json(s.sand.particle_wall)}};
  j["bed"] = {{"box_x_m", s.bed.box_x_m},
              {"box_y_m", s.bed.box_y_m},
              {"bed_depth_m", s.bed.bed_depth_m},
              {"assumed_packing", s.bed.assumed_packing},
              {"settle_ke_fraction", s.bed.settle_ke_fraction},
              {"min_settle_time_s", s.bed.min_settle_time_s},
              {"max_settle_time_s", s.bed.max_settle_time_s},
              {"compacted", s.bed.compacted},
              {"compaction_pressure_Pa", s.bed.compaction_pressure_Pa},
              {"compaction_speed_m_per_s", s.bed.compaction_speed_m_per_s},
              {"seed", s.bed.seed}};
  if (!std::isnan(s.bed.preparation_rolling_friction))
    j["bed"]["preparation_rolling_friction"] = s.bed.preparation_rolling_friction;
  j["intrusion"] = {{"foot_scale", s.intrusion.foot_scale},
                    {"speed_m_per_s", s.intrusion.speed_m_per_s},
                    {"max_depth_m", s.intrusion.max_depth_m},
                    {"depth_step_m", s.intrusion.depth_step_m},
                    {"average_window_m", s.intrusion.average_window_m},
                    {"start_gap_m", s.intrusion.start_gap_m},
                    {"inertial_number_limit", s.intrusion.inertial_number_limit}};
  if (s.intrusion.foot_geometry) j["intrusion"]["foot_geometry"] = geometry::foot_to_json(*s.intrusion.foot_geometry);
  j["numerics"] = {{"dt_safety", s.numerics.dt_safety},
                   {"dt_stable_limit", s.numerics.dt_stable_limit},
                   {"dt_s", s.numerics.dt_s},
                   {"skin_fraction", s.numerics.skin_fraction},
                   {"threads", s.numerics.threads},
                   {"gravity_m_s2", s.numerics.gravity_m_s2},
                   {"max_run_hours", s.numerics.max_run_hours}};
  j["output"] = {{"vtk_dir", s.output.vtk_dir},
                 {"vtk_every_m", s.output.vtk_every_m},
                 {"progress", s.output.progress},
                 {"save_bed", s.output.save_bed},
                 {"save_bed_format", enum_to(s.output.save_bed_format, kBedFormat)}};
  return j.dump(2) + "\n";
}

}  // namespace terrafit::dem
