// The concealed benchmark of the diagnosis: an analytic, physically derived intrusion simulator (used because
// terrafit's DEM is too slow for ~50 pairs in a generator run; docs/diagnosis.md says so), the generator of
// test_data/concealed (SIM/REAL pairs + a separate answer key) and the scorer (`terrafit diagnose-bench`).
//
// The simulator's effect laws are deliberately NOT the diagnosis' fitting forms where physics leaves a choice
// (floor, wall, cohesion depth factor, inertia transient), so the benchmark tests recognition of a physical
// signature, not recovery of a formula. Equations: docs/diagnosis.md ("Concealed suite").
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "terrafit/diagnosis/diagnosis.h"
#include "terrafit/geometry/foot.h"
#include "terrafit/io/curve.h"

namespace terrafit::diagnosis {

// Per-curve noise: F (1 + rel_corr u(z) + rel_white e) + abs e', u an AR(1) process with correlation length
// corr_length_m (force-chain fluctuations of a granular bed), e, e' independent N(0, 1).
struct NoiseSpec {
  double rel_corr = 0.02;          // [-]
  double corr_length_m = 1.0e-3;   // [m]
  double rel_white = 0.01;         // [-]
  double abs_N = 0.02;             // [N]
};

// Base law F0 = K A(z) z^n (Bernstein-Goriatchkin on the exact cross-section) and the effects, each 0 = off.
struct AnalyticScenario {
  geometry::Foot foot = geometry::Foot::paper(geometry::FootShape::kCircular);
  double K_Pa = 2.5e5;             // [Pa m^-n]
  double n = 1.0;                  // [-]
  double max_depth_m = 0.05;       // [m]
  std::size_t points = 500;        // samples per curve [-]
  bool constant_area = false;      // F0 = K A_full z^n (the constant-area model of Han et al. Table 6)
  // Cohesion with the Brinch Hansen depth factor: + q_c A(z) (1 + 0.4 z / B).
  double cohesion_q_Pa = 0.0;      // [Pa]
  // Overburden: + g_v V(z) (1 + 0.2 z / B).
  double overburden_g_N_m3 = 0.0;  // [N/m^3]
  // Rigid floor at depth H: x (1 + beta B / (4 h) exp(-h / B)), h = H - z (squeeze-flow-like, docs).
  double floor_depth_m = 0.0;      // [m]; 0 = no floor
  double floor_beta = 1.0;         // [-]
  // Walls: x (1 + wall_strength ((z - z_w)_+ / B)^1.5).
  double wall_onset_m = -1.0;      // [m]; < 0 = no walls
  double wall_strength = 0.0;      // [-]
  double shape_factor = 1.0;       // x s [-]
  // Compaction: K -> K alpha, n -> n + delta, about z_ref = max_depth / 2: x alpha (z / z_ref)^delta.
  double compaction_alpha = 1.0, compaction_delta = 0.0;
  // Inertia: + rho v^2 [C_d A(z) + C_t A(z + l_t) exp(-z / l_t)].
  double speed_m_per_s = 0.002;    // [m/s]
  double drag_coefficient = 0.0;   // C_d [-]
  double transient_coefficient = 0.0;  // C_t [-]
  double transient_length_m = 0.002;   // l_t [m]
  double bulk_density_kg_m3 = 1450.0;  // rho [kg/m^3]
  // Measurement: recorded depth = true depth + datum_shift + compliance * F.
  double datum_shift_m = 0.0;      // [m]
  double compliance_m_per_N = 0.0; // [m/N]
  NoiseSpec noise;
  bool noise_free = false;         // no noise at all (a model curve)
  std::uint64_t seed = 1;
  bool IsValid(std::string* error) const;
};

// Noise-free force of the scenario at recorded depth z [m] -> [N].
double analytic_force(const AnalyticScenario& s, double z_recorded_m);
// One curve (replicate) with noise from `seed` (+ replicate index), uniform recorded depths (0, max_depth].
Curve simulate_analytic(const AnalyticScenario& s, int replicate = 0);

// The paper's case SIM: the constant-area Bernstein-Goriatchkin model F = K A_full Z^n with Table 4's K, n for
// this foot and sand (1-3), 0.25 mm steps to 60 mm, no noise (a model curve). Throws InputError for a sand
// outside 1-3.
Curve paper_constant_area_curve(geometry::FootShape foot, int sand = 2);

struct ConcealOptions {
  std::string out_dir = "test_data/concealed";
  std::uint64_t seed = 20261212;
  bool IsValid(std::string* error) const;
};
// Writes <out>/pairs/<case>/{sim.csv, real.csv, foot}, <out>/answer_key.json, <out>/paper/ and <out>/README.md;
// returns the number of pairs. Case ids are shuffled so that file order reveals nothing.
int generate_concealed_suite(const ConcealOptions& options);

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
  std::string magnitude;                        // "" both; "small" / "large": only that magnitude's effect pairs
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

struct BenchCase {
  std::string id;                  // "<sub-suite>/<case>" for a sub-suite's case
  std::string suite;               // "." (the folder's own key) or the sub-suite folder's name
  std::string truth;               // effect id from the answer key (a label outside the catalogue is kept as given)
  std::string foot;                // the foot diagnosed with (from the curves' metadata, else the key)
  std::string verdict;             // diagnosed effect; "error" when the pair could not be read or diagnosed
  std::string error;               // that one-line reason (empty otherwise)
  std::vector<std::string> ambiguous_with;
  double score = 0.0;              // 1 correct, 0.5 truth listed as ambiguous alternative, 0 wrong
  double rmse_before_N = 0.0, rmse_after_N = 0.0;
  double seconds = 0.0;
};
struct BenchResult {
  std::vector<BenchCase> cases;
  std::vector<std::string> labels;              // row/column order of the confusion matrix
  std::vector<std::vector<int>> confusion;      // [truth][verdict]
  double top1 = 0.0;                            // mean score over all pairs
  double top1_effects = 0.0;                    // mean score over non-null pairs
  double false_alarm_rate = 0.0;                // nulls diagnosed as an effect
  int n_null = 0;
  int n_errors = 0;                             // pairs not read or not diagnosed (scored 0, not false alarms)
  double rmse_reduction = 0.0;                  // mean (1 - after/before) over true positives
  double max_seconds = 0.0;
  std::map<std::string, std::pair<double, int>> by_foot;   // foot -> (mean score, pairs)
  std::map<std::string, std::pair<double, int>> by_suite;  // "." or sub-suite -> (mean score, pairs)
  std::string table() const;                    // printable summary
  nlohmann::json to_json() const;
};
// Runs the diagnosis on every case of `dir`'s answer key (answer_key.json, key.json or answers.json: a
// {"cases": [{"case", "effect"}]} document, a bare array, or {id: effect}) and scores it. Pairs may be laid out
// as pairs/<id>_sim.csv + pairs/<id>_real.csv (terrafit conceal), <id>_sim.csv + <id>_real.csv, <id>/sim.csv +
// <id>/real.csv or pairs/<id>/{sim,real}.csv. The foot comes from the curves' `# foot` / `# foot_scale` metadata
// (else the key's "foot" / "foot_scale"); the key's effect is used only for scoring. With `subsuites`, every
// folder directly under `dir` that holds its own answer key (test_data/concealed/dem) is scored too, its case
// ids prefixed "<folder>/": the suite is scored as a whole, and by sub-suite. `only` (may be empty) restricts
// the run to these case ids.
BenchResult run_bench(const std::string& dir, const DiagnoseOptions& options = {},
                      const std::vector<std::string>& only = {}, bool subsuites = true);
// The scores of a list of diagnosed cases (confusion matrix, top-1 overall, by foot and by sub-suite, ...).
BenchResult summarise_bench(std::vector<BenchCase> cases);

}  // namespace terrafit::diagnosis
