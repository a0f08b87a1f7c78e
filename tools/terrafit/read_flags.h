// The flags several commands share: the curve-reading flags of every command that reads curve CSVs
// (docs/data-format.md, "Reading policy") and the foot options of every command that takes a foot
// (docs/cli.md, "The foot").
#pragma once

#include <CLI/CLI.hpp>
#include <optional>
#include <string>

#include "terrafit/geometry/foot.h"
#include "terrafit/io/csv.h"

namespace terrafit::cli {

// Registers --depth-tolerance, --remove-tare and --strict-depth on `sub`; they fill `options`, which must
// outlive the parse (a member of the command's option struct).
void add_read_flags(CLI::App& sub, io::ReadOptions& options);

// The foot as the options give it, the one rule every command follows:
//   --foot NAME [--foot-scale S]                  the paper's foot of that shape at linear scale S
//   --foot circular --diameter D | --radius R     a flat disc          [--height H: thickness, default 35 mm]
//   --foot rectangular --length L --width W       a flat box           [--height H]
//   --foot hemispherical --radius R --height H    a spherical cap (sphere radius R, cap height H)
//   --foot semicylindrical --radius R --height H --length L   a cylinder segment
//   --foot-json FILE                              the foot's JSON form (geometry/foot_json.h)
// Lengths in m. Dimensions override the curve file's `# foot:` / `# foot_scale:` metadata.
struct FootFlags {
  std::string foot;       // --foot NAME ("" = not given)
  std::string foot_json;  // --foot-json FILE
  double foot_scale = 0;  // --foot-scale (0 = not given)
  double alias_scale = 0; // --scale, the deprecated spelling of --foot-scale (fit, tables)
  double diameter = 0, radius = 0, length = 0, width = 0, height = 0;  // 0 = not given [m]
  mutable bool alias_noted = false;  // the --scale note printed

  // Any dimension given (--diameter, --radius, --length, --width, --height).
  bool dimensioned() const;
  // The foot named on the command line at all (--foot or --foot-json).
  bool named() const { return !foot.empty() || !foot_json.empty(); }
  // The scale the options give (--foot-scale or --scale), 0 when neither. --scale prints its one-line
  // deprecation note on stderr the first time (after check(), so a conflict is one line alone).
  double scale() const;
  // Throws InputError (exit 2, one line) on a conflict: a dimension without --foot, a dimension the shape does
  // not take, --diameter with --radius, dimensions or --foot-json with --foot-scale, --foot-json with --foot.
  void check() const;
  // The foot the options name by themselves (--foot-json, or --foot with dimensions, or --foot NAME at
  // --foot-scale, else at `default_scale`), validated (Foot::validate); nullopt when neither --foot nor
  // --foot-json is given. Runs check().
  std::optional<geometry::Foot> from_options(double default_scale = 1.0) const;
  // The foot for a curve file: the options' when they name one (the scale defaulting to the file's
  // `# foot_scale:`), else the file's `# foot:` metadata (a shape name at its `# foot_scale:` or the
  // options' --foot-scale, or the foot's JSON form) at `default_scale`. Throws InputError naming `source`
  // when neither gives a foot.
  geometry::Foot for_curve(const CurveMetadata& meta, const std::string& source, double default_scale = 1.0) const;
};

struct FootFlagsHelp {
  std::string foot_default;   // e.g. "default: the file's '# foot:' line"; "" = none
  std::string scale_default;  // e.g. "default: the file's '# foot_scale:', else 1"
  bool scale_alias = false;   // also register the deprecated --scale (fit, tables)
  bool shape_only = false;    // --foot-scale (and --scale) only: the command fits the paper's feet by name
};

// Registers --foot, --foot-json, --foot-scale, --diameter, --radius, --length, --width, --height (and, when
// asked, the deprecated --scale) on `sub`, filling `flags`, which must outlive the parse.
void add_foot_flags(CLI::App& sub, FootFlags& flags, const FootFlagsHelp& help = {});

}  // namespace terrafit::cli
