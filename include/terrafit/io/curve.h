// Force-depth curves: the data type every terrafit module reads and writes. SI units throughout.
#pragma once

#include <cstddef>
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

// A recording: one or more replicates of the same test, and their combination.
struct Recording {
  std::string path;                 // file it was read from ("" if built in memory)
  std::vector<Curve> replicates;    // as read, unloading parts removed
  Curve combined;                   // mean +/- SD on a common depth grid (equals replicates[0] if only one)
  std::vector<std::string> warnings;  // non-fatal remarks made while reading (cut unloading, ...)
};

// Mean +/- sample SD of several replicates on a common depth grid. The grid spans the depth range that every
// replicate covers, with `n_points` equally spaced points (0 = the median replicate length); each replicate
// is interpolated linearly. With a single replicate it is returned unchanged (no SD column is invented).
// Throws InputError if the replicates share no depth range.
Curve combine_replicates(const std::vector<Curve>& replicates, std::size_t n_points = 0);

// Linear interpolation of a tabulated y(x) (x strictly increasing) at xq; clamps outside [x.front, x.back].
double interpolate_linear(const std::vector<double>& x, const std::vector<double>& y, double xq);

}  // namespace terrafit
