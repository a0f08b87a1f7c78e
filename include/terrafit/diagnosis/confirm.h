// Step 5 of the diagnosis: confirm a verdict in terrafit's DEM. For a DEM-made SIM curve with its scenario
// JSON, the named physics is switched on (cohesion: SJKR between grains and on the walls, never on the foot;
// shape: irregular grains / more rolling friction; compaction: plate-compacted bed; floor: the fitted bed depth;
// wall: the container width implied by the fitted onset; inertia: REAL's speed), a short ladder of magnitudes is
// re-simulated on SIM's bed seeds, and the run that best matches REAL is reported with its RMSE against REAL
// next to SIM's. Effects the DEM cannot produce (overburden, variable-area, datum, compliance) are reported as
// not confirmable. docs/diagnosis.md, docs/concealed-dem.md.
//
// Bed seeds: the scenario's bed.seed, or every seed listed in its optional `run.replicate_bed_seeds` (as
// `terrafit conceal --dem` writes it for SIM curves with replicates), at most `replicates` of them; the
// re-simulated curve is then the mean over the seeds, as SIM's is. Physics that acts in the intrusion only
// (cohesion, rolling friction, speed) is switched on a bed prepared once with SIM's physics.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "terrafit/diagnosis/diagnosis.h"
#include "terrafit/io/curve.h"

namespace terrafit::diagnosis {

struct ConfirmOptions {
  std::string scenario_path;  // SIM's scenario JSON (as `terrafit simulate` writes it beside the curve)
  int threads = 1;            // OpenMP threads of each DEM run (0 = OpenMP default)
  int max_runs = 3;           // magnitudes tried at most [-]
  int replicates = 3;         // bed seeds per magnitude at most (from run.replicate_bed_seeds) [-]
  std::string work_dir;       // where prepared beds are kept during the call ("" = a temporary folder)
  bool IsValid(std::string* error) const;
};

struct ConfirmRun {
  std::string setting;        // e.g. "SJKR cohesion energy density = 3e+04 J/m^3 (grains and walls)"
  double rmse_N = 0.0;        // RMS(REAL - DEM) on the diagnosis grid [N]
  double seconds = 0.0;       // wall time of the run(s) [s]
  int seeds = 1;              // bed seeds averaged
};

struct ConfirmResult {
  bool confirmable = false;   // the DEM has a switch for the verdict's effect
  std::string effect;
  std::string note;           // why not confirmable, or what was done
  double rmse_sim_N = 0.0;    // RMS(REAL - SIM) on the same grid points [N]
  std::vector<ConfirmRun> runs;
  int best = -1;              // index into runs
  Curve best_curve;           // re-simulated curve of the best run (mean over the seeds)
  nlohmann::json to_json() const;
};

// The ladder confirm_in_dem would run for verdict `d` on SIM's scenario JSON text: (setting, scenario JSON) per
// magnitude, at most options.max_runs; empty when the effect has no DEM switch or needed metadata is missing.
// Cheap (no DEM run); throws InputError for an unreadable scenario or a build without the DEM.
std::vector<std::pair<std::string, std::string>> confirm_ladder(const Diagnosis& d, const std::string& scenario_json,
                                                                const ConfirmOptions& options);

// Throws InputError for an unreadable scenario or invalid options; SolverError if a DEM run fails.
ConfirmResult confirm_in_dem(const Diagnosis& d, const Curve& real, const ConfirmOptions& options);

}  // namespace terrafit::diagnosis
