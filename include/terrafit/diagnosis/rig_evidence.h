// What a recording's own rows say about the rig, beyond its loading curve (issue 16 part 4). The reader
// (docs/data-format.md, "Reading policy") keeps every row: the pre-contact rows, the unloading branches and the
// time column. Three measurements come from them, each independent of the loading envelope the candidates
// are fitted to, so each can separate an instrument effect from its physical look-alike:
//
//   tare before contact   F_tare [N]   median force of >= 3 rows with the foot above the surface. An offset
//                                      (tare) is there before contact; cohesion and a datum shift are not.
//   rebound on unloading  C_max [m/N]  min over unloading branches of (z_turn - z_low) / (F_turn - F_low): the
//                                      depth recovered per newton released. Rig compliance C springs back
//                                      by C dF on unloading, the sand's own elastic rebound adds to it, so
//                                      C <= C_max (an upper bound on the rig's compliance).
//   zero drift            D [N]        median force of rows with the foot lifted out again (depth < 0 after
//                                      the deepest row) minus F_tare: the load cell's zero shift over the
//                                      test (a drift), with its rate D / dt [N/s] when there is a time column.
//   speed                 v [m/s]      Theil-Sen slope of depth against time over the loading rows (a
//                                      median of pairwise slopes: robust to holds and jitter).
// Units SI; NaN where the recording does not allow the measurement. Docs: docs/diagnosis.md ("Evidence from
// the recording's own rows").
#pragma once

#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include "terrafit/io/curve.h"

namespace terrafit::diagnosis {

struct RigEvidence {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  double tare_N = kNaN;            // force before contact [N] (median over replicates of their pre-contact medians)
  double tare_noise_N = kNaN;      // SD of that median [N]: force noise / sqrt(rows), combined over replicates
  std::size_t tare_replicates = 0;  // replicates with >= 3 pre-contact rows
  bool tare_removed = false;        // the reader subtracted it (ReadOptions::remove_tare): the curve has none
  double max_compliance_m_per_N = kNaN;  // C_max: upper bound on the rig's compliance [m/N]
  std::size_t unloading_branches = 0;    // branches whose force fell by > 3 noise SDs (used for C_max)
  double zero_drift_N = kNaN;      // zero after lift-off minus tare before contact [N]
  double zero_drift_noise_N = kNaN;  // its SD [N]
  double drift_rate_N_per_s = kNaN;  // zero_drift_N over the time between the two zeros [N/s]
  double drift_rate_noise_N_per_s = kNaN;  // its SD, zero_drift_noise_N over that time [N/s]
  double speed_m_per_s = kNaN;     // Theil-Sen intrusion speed of the loading rows [m/s]
  std::vector<std::string> notes;  // one sentence per measurement made, with its numbers
};

// The rig evidence of a recording read from a file (Recording::reading filled by io::read_curve_csv);
// a recording built in memory (no reading) gives an empty RigEvidence.
RigEvidence rig_evidence(const Recording& recording);

// Theil-Sen slope of y against x: the median of (y_j - y_i) / (x_j - x_i) over pairs with x_j > x_i (at most
// `max_points` points, taken evenly, for O(max_points^2) work); NaN with fewer than 2 distinct x.
double theil_sen_slope(const std::vector<double>& x, const std::vector<double>& y, std::size_t max_points = 400);

}  // namespace terrafit::diagnosis
