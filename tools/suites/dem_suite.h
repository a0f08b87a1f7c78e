// The DEM-made suite of the concealed benchmark (terrafit's own DEM; `terrafit conceal --dem`):
// docs/concealed-dem.md. Part of terrafit::suites (not installed). Without the DEM module the planner and the
// generator throw InputError.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

namespace terrafit::suites {

// ---- DEM-made pairs (terrafit's own DEM) in <out>/dem: docs/concealed-dem.md. -----------------------------------
// Every pair: SIM = the base physics on beds A (replicates = bed seeds), REAL = one effect switched on, on
// other beds (B, or beds prepared with the effect: compaction, floor, wall), or nothing switched on (null pairs:
// beds B or C). Each DEM-producible effect (cohesion, shape, compaction, floor, wall, inertia) for two feet x two
// magnitudes, plus null pairs. Beds and single runs are cached in a work folder; a pair whose two curves exist is
// kept (resumable); `shard`/`shards` split the work (whole bed groups) between processes.
struct DemSuiteOptions {
  std::string out_dir = "test_data/concealed";  // pairs go to <out_dir>/dem
  std::string work_dir;                         // beds and single runs; "" = <out_dir>/dem/work (git-ignored)
  std::uint64_t seed = 20261212;
  int threads = 1;                              // OpenMP threads per DEM run
  bool run_dem = true;                          // false: write the key and the planned scenarios only
  int shard = 0, shards = 1;                    // this process runs the bed groups g with g % shards == shard
  int replicates = 5;                           // bed seeds per curve (replicate columns of one CSV; the paper: 5 repeats)
  std::string magnitude;                        // "" both; "small" / "large": only that magnitude's effect pairs;
                                                // "random": magnitudes drawn from continuous ranges + decoys
                                                // (null pairs always), e.g. for a cheaper fresh validation draw
  std::vector<std::string> feet = {"circular", "hemispherical"};  // paper feet at 1/4 scale, each with every effect
  bool IsValid(std::string* error) const;
};
struct DemRunInfo {
  std::string key;                // work/runs/<key>.csv
  std::string bed;                // work/beds/<bed>.bin
  std::string scenario_json;      // the intrusion scenario (bed_file set to the bed)
};
struct DemPairSpec {
  std::string id, effect, foot, magnitude;  // magnitude "small" / "large" ("-" for null pairs)
  nlohmann::json truth;                     // what was switched on, with its value
  std::vector<std::string> sim_runs, real_runs;  // run keys (replicates)
};
struct DemSuitePlan {
  std::vector<DemPairSpec> pairs;
  std::vector<DemRunInfo> runs;
  std::vector<std::pair<std::string, std::string>> beds;  // key, scenario JSON used to prepare it
  nlohmann::json settings;                                // resolution and base physics (for the key/README)
};
// The plan (deterministic in the options' seed and replicates). Throws InputError without the DEM.
DemSuitePlan dem_suite_plan(const DemSuiteOptions& options);
// Runs (this shard's part of) the plan and writes <out>/dem/{pairs/<id>/{sim.csv, real.csv, foot,
// sim.scenario.json}, answer_key.json, README.md}. Returns the number of pairs planned. Slow (~20 s of CPU per
// run, docs/concealed-dem.md). Throws InputError when the library was built without the DEM.
int generate_dem_pairs(const DemSuiteOptions& options);

}  // namespace terrafit::suites
