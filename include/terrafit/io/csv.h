// Curve CSV reader and writer. Header names carry units and are converted to SI (docs/data-format.md):
//   depth_mm depth_cm depth_m sinkage_mm sinkage_m z_mm z_m        -> depth [m]
//   force_N force_kN force_mN                                       -> force [N]
//   pressure_Pa pressure_kPa pressure_MPa                           -> pressure [Pa]
//   sd_N sd_kN force_sd_N / sd_kPa sd_Pa sd_MPa                     -> per-point SD
//   trial / replicate                                               -> replicate id
//   several force columns (force_N, force_N.2, force_2_N, ...)      -> replicates
// Lines starting with '#' before the header are metadata `# key: value`. Extra columns are ignored.
// A UTF-8 BOM and CRLF line ends are accepted. Every problem throws InputError with file, line and column.
#pragma once

#include <string>

#include "terrafit/io/curve.h"

namespace terrafit::io {

struct ReadOptions {
  // Rows whose depth does not increase within a replicate (unloading or a pause) are cut from the first such
  // row on, with a warning. With `strict_monotone` they are an error instead.
  bool strict_monotone = false;
  // Points closer than this to the previous kept depth are dropped (sensor repeats) [m].
  double min_depth_step_m = 0.0;
  // Fewest points a replicate must keep.
  std::size_t min_points = 3;
  // Number of grid points for combining replicates (0 = median replicate length).
  std::size_t combine_points = 0;
};

Recording read_curve_csv(const std::string& path, const ReadOptions& options = {});
// Parses CSV text already in memory; `name` is used in error messages.
Recording parse_curve_csv(const std::string& text, const std::string& name, const ReadOptions& options = {});

// Writes depth_m, force_N [, sd_N] [, pressure_Pa] columns with metadata comments. The file is written to a
// temporary name and renamed, so a failure leaves no partial output.
void write_curve_csv(const std::string& path, const Curve& curve);
// Writes every replicate in long form with a `replicate` column.
void write_replicates_csv(const std::string& path, const std::vector<Curve>& replicates);

// Atomic text output used by every writer: temp file in the same folder, then rename. Throws InputError if
// the folder cannot be written.
void write_file_atomic(const std::string& path, const std::string& content);
std::string read_file(const std::string& path);

}  // namespace terrafit::io
