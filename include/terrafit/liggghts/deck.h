// The LIGGGHTS engine: one function renders a terrafit DEM scenario (dem::Scenario, the JSON `terrafit simulate`
// takes) as a LIGGGHTS input deck that makes its own bed (insertion, settling, optional plate compaction),
// measures the free surface as terrafit does, places the foot mesh and drives it down, writing the foot force.
// A scenario key with no LIGGGHTS counterpart is refused (InputError naming key and value) before anything is
// written. docs/liggghts.md has the key-to-command table. SI units throughout (LIGGGHTS `units si`).
//
//   auto s = terrafit::dem::Scenario::preset("circular", "quartz-sand-3");
//   terrafit::liggghts::Deck d = terrafit::liggghts::render_deck(s, {.ranks = 1});
//   // d.input is in.terrafit; d.files are foot.stl (and plate.stl); write them with write_run_dir (run.h)
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "terrafit/dem/scenario.h"

namespace terrafit::liggghts {

// File names inside a run directory.
inline constexpr const char* kDeckFile = "in.terrafit";
inline constexpr const char* kFootFile = "foot.stl";
inline constexpr const char* kPlateFile = "plate.stl";
inline constexpr const char* kForceFile = "force.txt";    // ave/time: step, depth [m], foot force z [N]
inline constexpr const char* kFactsFile = "facts.txt";    // "key value" lines the deck prints as it goes
inline constexpr const char* kLogFile = "log.liggghts";
inline constexpr const char* kScenarioFile = "scenario.json";
inline constexpr const char* kJobFile = "job.slurm";

struct DeckOptions {
  // MPI ranks the deck will run on (>= 1). LIGGGHTS-PUBLIC's fix multisphere is serial, so an irregular
  // (clump) scenario is refused for more than one rank.
  int ranks = 1;
  // Each sieve class is split into this many equal-width sizes (templates): LIGGGHTS's particle distribution
  // is discrete. The template diameter keeps the class's mean d^3 over its part, so mass and count agree.
  int sizes_per_class = 4;
  // Solid fraction each insertion wave fills in its region (spheres; clumps: times their volume over their
  // bounding sphere's, as LIGGGHTS checks overlaps on bounding spheres) [-]. Later waves find the region partly
  // filled by the bed and insert fewer; the deck adds waves until every body is in.
  double insertion_fraction = 0.3;
  // Top of the insertion region above the floor, in bed depths [-]: no body falls from higher. terrafit's bed
  // starts as a random-sequential-addition column about two bed depths high (dem::place_bodies), so 2. Until
  // 2026-12-25 the deck put all the bodies in two waves (region top 0.19 m = 4.8 bed depths for the default
  // clumps, impact about 2 m/s), which packed the clump bed denser than terrafit's (docs/liggghts.md).
  double insertion_height_beds = 2.0;
  double foot_prism_height_m = 0.01;  // leg above the foot's thickness in the mesh [m]
  int samples_per_window = 50;        // force rows written per averaging window (the output stride) [-]
  bool IsValid(std::string* error) const;
};

// One template of LIGGGHTS's discrete distribution.
struct TemplateEntry {
  int shape = 0;              // dem::ParticleShape (0 sphere, 1 strip, 2 polygon)
  double diameter_m = 0.0;    // volume-equivalent diameter [m]
  double mass_fraction = 0.0; // weight in particledistribution/discrete (mass-based) [-]
};

struct DeckFile {
  std::string name, content;
};

struct Deck {
  std::string input;            // the deck (kDeckFile)
  std::vector<DeckFile> files;  // meshes it reads
  // What the renderer chose (also written into the deck's comments).
  double dt_s = 0.0;                  // time step (terrafit's rule: dt_safety x Rayleigh time, or numerics.dt_s)
  double rayleigh_time_s = 0.0;
  double skin_m = 0.0;                // neighbour skin (terrafit's rule)
  double mean_diameter_m = 0.0;       // number mean of the templates [m]
  double max_diameter_m = 0.0;        // [m]
  double insert_mass_kg = 0.0;        // assumed_packing x box x bed depth x density [kg]
  long long insert_bodies = 0;        // bodies LIGGGHTS inserts (the mass over the distribution's mean mass)
  double insertion_height_m = 0.0;    // insertion region [0, h] above the floor [m]
  long long insert_every = 0;         // steps between insertion waves (free fall over h)
  long long insert_per_wave = 0;      // bodies a wave tries to insert (insertion_fraction of the empty region)
  long long insert_waves = 0;         // waves expected (the deck checks after each whether all bodies are in)
  long long output_every = 1;         // force row stride [steps]
  double domain_top_m = 0.0;          // simulation box top [m]
  std::vector<TemplateEntry> templates;
};

// Throws InputError for an invalid scenario or options, and for any key with no LIGGGHTS counterpart:
// "scenario key 'physics.normal' = 'none' has no LIGGGHTS counterpart: ..." (one line).
Deck render_deck(const dem::Scenario& scenario, const DeckOptions& options = {});

// The mapping check alone (render_deck calls it first).
void check_mappable(const dem::Scenario& scenario, const DeckOptions& options);

// The discrete size (and shape) distribution render_deck uses.
std::vector<TemplateEntry> discrete_distribution(const dem::Scenario& scenario, int sizes_per_class);

}  // namespace terrafit::liggghts
