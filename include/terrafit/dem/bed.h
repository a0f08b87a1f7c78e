// Bed preparation (insertion, settling, optional compaction), prepared-bed files and the pieces of an
// intrusion run, exposed for tests and the benchmark. SI units. docs/dem.md describes each step.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "terrafit/dem/scenario.h"
#include "terrafit/dem/system.h"

namespace terrafit::dem {

struct BodyState {
  int shape = 0;                // ParticleShape
  double diameter = 0.0;        // volume-equivalent diameter [m]
  Vec3 position = Vec3::Zero(); // centre of mass [m]
  Quat orientation = Quat::Identity();
  Vec3 velocity = Vec3::Zero(); // [m/s]
  Vec3 omega = Vec3::Zero();    // [rad/s]
};

struct PreparedBed {
  std::vector<BodyState> bodies;
  double box_x_m = 0.0, box_y_m = 0.0;
  double free_surface_z_m = 0.0;   // see measure_free_surface [m]
  double packing_fraction = 0.0;   // solid fraction of the central bulk [-]
  bool compacted = false;
  std::string sand;                // preset name it was made with
  std::string shape_mix;           // "irregular" / "spheres"
  double size_scale = 1.0;
  uint64_t seed = 0;
  std::size_t steps = 0;           // time steps spent preparing it
};

// The three shape templates (built once, thread-safe).
const ClumpTemplate& clump_template(ParticleShape shape);

// Size classes actually used: above min_diameter_m, clipped to it, mass fractions renormalised, sizes scaled.
std::vector<SizeClass> used_size_classes(const Sand& sand);
// Smallest contact-sphere radius the scenario can produce [m].
double smallest_sphere_radius(const Scenario& s);
// Chooses the time step: dt_safety * Rayleigh time, or the requested numerics.dt_s. Throws InputError if the
// requested step exceeds dt_stable_limit * Rayleigh time. Writes the Rayleigh time if asked.
double choose_time_step(const Scenario& s, double* rayleigh_time_s = nullptr);
SystemOptions system_options(const Scenario& s, double dt, int threads);
int resolve_threads(int requested);

// Random bodies (sizes from the distribution, shapes from the mix) filling packing * box * bed depth.
std::vector<BodyState> sample_bodies(const Scenario& s, uint64_t seed);
// Non-overlapping random placement above the floor (bounding spheres), denser layers first.
void place_bodies(std::vector<BodyState>& bodies, double box_x, double box_y, uint64_t seed);

// Adds bodies to a system and sets up box walls.
void load_into(System& sys, const std::vector<BodyState>& bodies, double box_x, double box_y);
std::vector<BodyState> extract_bodies(const System& sys);

// Free surface: the box's central region (2 largest grains from the walls) is cut into square columns of
// width 2 mean diameters; the surface is the mean over columns of the highest sphere top in each [m].
double measure_free_surface(const System& sys, double box_x, double box_y);
// Solid fraction of the central bulk (2 mean diameters from walls, floor and surface): the mass of the bodies
// inside it (a body cut by its boundary by the sampled share of its volume) over particle density x its volume
// [-]. The one rule for a DEM bed's packing and bulk density (simulate, bulk-test; docs/dem-bulk-tests.md).
double measure_packing_fraction(const System& sys, double box_x, double box_y, double surface_z);
// Dry bulk density of the same core: particle density x measure_packing_fraction [kg/m^3].
double measure_bulk_density(const System& sys, double box_x, double box_y, double surface_z);

// Mean kinetic energy per body divided by (mean body weight x mean diameter) [-].
double settle_measure(const System& sys);
// Steps until settle_measure < threshold after min_time; SolverError after max_time. Returns steps taken.
std::size_t settle(System& sys, const BedOptions& o, const ProgressFn& progress, double p0, double p1);

PreparedBed prepare_bed(const Scenario& s, const ProgressFn& progress = {});
void save_bed(const std::string& path, const PreparedBed& bed, BedFileFormat format);
PreparedBed load_bed(const std::string& path);  // binary or JSON, detected from the content

// VTK XML PolyData snapshot: one point per contact sphere with radius, velocity (of the sphere's material
// point), body id and shape; the foot's lowest point in the field data.
void write_vtk_snapshot(const std::string& path, const System& sys);

}  // namespace terrafit::dem
