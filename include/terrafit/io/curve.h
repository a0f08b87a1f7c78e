// Force-depth curves: the data type every terrafit module reads and writes. SI units throughout.
#pragma once

#include <cstddef>
#include <limits>
#include <map>
#include <string>
#include <vector>

namespace terrafit {

// Free-text description of where a curve came from. Written to and read from `# key: value` comment lines
// at the top of a curve CSV (see docs/data-format.md).
struct CurveMetadata {
  std::string foot;     // foot name as geometry::to_string spells it, e.g. "hemispherical"; may be empty
  std::string medium;   // e.g. "quartz-sand-2"
  std::string source;   // e.g. "measured", "dem", "reconstructed from Han et al. 2020 Table 4"
  double speed_m_per_s = 0.0;      // intrusion speed [m/s]; 0 = unknown
  double bed_depth_m = 0.0;        // bed depth, free surface to container floor [m]; 0 = unknown
  double container_width_m = 0.0;  // smallest inner width of the container [m]; 0 = unknown
  double bulk_density_kg_m3 = 0.0; // dry bulk density of the prepared bed [kg/m^3]; 0 = unknown
  std::map<std::string, std::string> extra;  // every other `# key: value` pair, kept verbatim

  // The sources that are a prepared bed of their own (a DEM run, a measurement), as opposed to a model's curve:
  // two such curves differ by the preparation spread (docs/diagnosis.md 1.5).
  static constexpr const char* kSourceDem = "dem";
  static constexpr const char* kSourceMeasured = "measured";
  bool from_prepared_bed() const { return source == kSourceDem || source == kSourceMeasured; }
};

// One force-depth (and/or pressure-depth) curve, one replicate or a combined mean.
// Invariants (checked by validate()): depth strictly increasing and >= 0; every non-empty column has the
// same length as depth; all values finite.
struct Curve {
  std::vector<double> depth_m;      // sinkage below the free surface, positive down [m]
  std::vector<double> force_N;      // vertical reaction force, compression positive [N]; may be empty
  std::vector<double> pressure_Pa;  // force / cross-section [Pa]; may be empty
  std::vector<double> sd_N;         // per-point standard deviation of force_N [N]; may be empty
  std::vector<double> sd_Pa;        // per-point standard deviation of pressure_Pa [Pa]; may be empty
  std::vector<double> time_s;       // acquisition time of each point [s]; may be empty (a combined curve of
                                    // several replicates has none: their clocks are not one time axis)
  std::string replicate;            // replicate id ("" for a single or combined curve)
  int n_replicates = 1;             // how many replicates were averaged into this curve
  CurveMetadata meta;

  std::size_t size() const { return depth_m.size(); }
  bool has_force() const { return !force_N.empty(); }
  bool has_pressure() const { return !pressure_Pa.empty(); }
  bool has_sd() const { return !sd_N.empty(); }
  // Throws InputError naming `what` if an invariant does not hold.
  void validate(const std::string& what = "curve") const;
};

// One monotone stretch of a recording in acquisition order (docs/data-format.md, "Reading policy"): loading
// (the virgin envelope), unloading (depth falls by more than the reversal tolerance while the force falls) or
// reloading (depth rises again below the deepest point so far). Rows as read, in SI, with the replicate's sign
// turns and (if asked) tare removal applied; depth may fall or be negative here (a foot lifted out).
enum class BranchKind { kLoading, kUnloading, kReloading };
const char* to_string(BranchKind kind);  // "loading", "unloading", "reloading"
struct Branch {
  BranchKind kind = BranchKind::kLoading;
  long first_line = 0, last_line = 0;  // file lines of its first and last row (1-based; 0 if built in memory)
  std::vector<double> depth_m;      // [m]
  std::vector<double> force_N;      // [N]; empty if the file has no force
  std::vector<double> pressure_Pa;  // [Pa]; empty if the file has no pressure
  std::vector<double> time_s;       // [s]; empty if the file has no time column
};

// How one replicate was read: what the reading policy measured and did (docs/data-format.md).
struct ReplicateReading {
  std::vector<Branch> branches;        // every row of the replicate, in acquisition order
  double depth_resolution_m = 0.0;     // finest step the depth cells are written with [m]
  double depth_noise_m = 0.0;          // robust SD of the depth jitter (difference-based, MAD) [m]
  double depth_tolerance_m = 0.0;      // largest depth reversal resolved as jitter [m] (estimated or given)
  bool tolerance_from_data = true;     // false when ReadOptions::depth_tolerance_m set it
  std::size_t reversals = 0;           // loading rows below an earlier loading row's depth
  double largest_reversal_m = 0.0;     // largest such drop [m]
  std::size_t pooled_rows = 0;         // rows merged into a neighbour by the isotonic fit (repeats included)
  std::size_t creep_rows = 0;          // rows > tolerance below the envelope reached by slow creep-back (each
                                       // step within the tolerance, force holding: a hold), pooled as loading
  double largest_creep_m = 0.0;        // deepest such creep-back below the envelope [m]
  std::size_t precontact_rows = 0;     // rows trimmed because their resolved depth is < 0
  double tare_N = std::numeric_limits<double>::quiet_NaN();   // force at zero depth [N]; NaN: not measurable
  double tare_Pa = std::numeric_limits<double>::quiet_NaN();  // pressure at zero depth [Pa]; NaN: idem
  double force_noise_N = 0.0;          // force noise SD the tare is compared with [N]
  std::size_t tare_rows = 0;           // pre-contact rows tare_N is the median of (0: extrapolated from the
                                       // shallowest loading rows, so not independent of the loading curve)
  bool tare_removed = false;           // true when ReadOptions::remove_tare subtracted tare_N / tare_Pa
};

// A recording: one or more replicates of the same test, and their combination.
struct Recording {
  std::string path;                 // file it was read from ("" if built in memory)
  std::vector<Curve> replicates;    // loading envelope of each replicate (reversals resolved, pre-contact
                                    // rows trimmed, unloading/reloading branches left out)
  Curve combined;                   // mean +/- SD on a common depth grid (equals replicates[0] if only one)
  std::vector<std::string> warnings;  // non-fatal remarks made while reading (one per rule that acted)
  std::vector<ReplicateReading> reading;  // reading[i] describes replicates[i] (empty if built in memory)
};

// Mean +/- sample SD of several replicates on a common depth grid. The grid spans the depth range that every
// replicate covers, with `n_points` equally spaced points (0 = the median replicate length); each replicate
// is interpolated linearly. With a single replicate it is returned unchanged (no SD column is invented).
// Throws InputError if the replicates share no depth range.
Curve combine_replicates(const std::vector<Curve>& replicates, std::size_t n_points = 0);

// Linear interpolation of a tabulated y(x) (x strictly increasing) at xq; clamps outside [x.front, x.back].
double interpolate_linear(const std::vector<double>& x, const std::vector<double>& y, double xq);

}  // namespace terrafit
