// Step 5 of the diagnosis: confirm a verdict in terrafit's DEM. For a DEM-made SIM curve with its scenario
// JSON, the named physics is switched on (cohesion: SJKR; shape: irregular grains / more rolling friction;
// compaction: plate-compacted bed; floor: the fitted bed depth; wall: the container width implied by the fitted
// onset; inertia: REAL's speed), a short ladder of magnitudes is re-simulated on SIM's bed seed, and the run that
// best matches REAL is reported with its RMSE against REAL next to SIM's. Effects the DEM cannot produce
// (overburden, variable-area, datum, compliance) are reported as not confirmable. docs/diagnosis.md.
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
  bool IsValid(std::string* error) const;
};

struct ConfirmRun {
  std::string setting;        // e.g. "cohesion_energy_density_J_m3 = 3e5"
  double rmse_N = 0.0;        // RMS(REAL - DEM) on the diagnosis grid [N]
  double seconds = 0.0;       // wall time of the run [s]
};

struct ConfirmResult {
  bool confirmable = false;   // the DEM has a switch for the verdict's effect
  std::string effect;
  std::string note;           // why not confirmable, or what was done
  double rmse_sim_N = 0.0;    // RMS(REAL - SIM) on the same grid points [N]
  std::vector<ConfirmRun> runs;
  int best = -1;              // index into runs
  Curve best_curve;           // re-simulated curve of the best run
  nlohmann::json to_json() const;
};

// Throws InputError for an unreadable scenario or invalid options; SolverError if a DEM run fails.
ConfirmResult confirm_in_dem(const Diagnosis& d, const Curve& real, const ConfirmOptions& options);

}  // namespace terrafit::diagnosis
