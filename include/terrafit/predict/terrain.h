// The terrain library: calibrated force models for named media and feet, bundled as one JSON file
// (data/terrain/han2020.json in the source tree, share/terrafit/terrain/han2020.json once installed) and
// built from curve files by `terrafit terrain build`. Format and provenance: docs/predict.md.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "terrafit/predict.h"

namespace terrafit::predict {

struct TerrainEntry {
  std::string medium;        // e.g. "quartz-sand-2"
  geometry::Foot foot;       // the foot the model was fitted for
  std::string model;         // "revised", "pressure-sinkage", ...
  std::string source_file;   // curve file the fit came from (as named when the library was built)
  double r2 = kNaN;          // fit's coefficient of determination [-]
  double rmse = kNaN;        // fit's root-mean-square residual, in the fitted quantity's unit (N or Pa)
  int n_points = 0;          // points fitted
  Predictor predictor;
  std::vector<std::string> warnings;  // the fit's warnings (e.g. autocorrelated residuals: intervals too narrow)
  nlohmann::json fit;        // the fit result document (FitResult::from_json): for another foot of this shape
};

class TerrainLibrary {
 public:
  // Throws InputError (file, what was expected, what was found) on a missing or malformed library.
  static TerrainLibrary load(const std::string& path, const PredictorOptions& options = {});
  static TerrainLibrary parse(std::string_view json_text, const std::string& name,
                              const PredictorOptions& options = {});
  // The bundled library file. Searched in order: $TERRAFIT_DATA_DIR/terrain/han2020.json, <exe dir>/../share/
  // terrafit/terrain/han2020.json, the install prefix's share/terrafit (compile time), the source tree's
  // data/ (compile time; searched before the install prefix by programs running from terrafit's own build
  // tree). Throws InputError listing the places searched if none exists.
  static std::string bundled_path();
  static TerrainLibrary load_bundled(const PredictorOptions& options = {}) {
    return load(bundled_path(), options);
  }

  const std::vector<TerrainEntry>& entries() const { return entries_; }
  const std::string& path() const { return path_; }
  // Media names in library order, each once.
  std::vector<std::string> media() const;
  // Lookup by medium ("quartz-sand-2"; case, spaces and underscores ignored) and foot name (any spelling
  // geometry::foot_shape_from_string accepts). Throws InputError listing what the library holds.
  const TerrainEntry& find(std::string_view medium, std::string_view foot) const;

 private:
  std::vector<TerrainEntry> entries_;
  std::string path_;
};

struct TerrainBuildOptions {
  // Force model fitted per (foot, medium): "revised" (Han 2020 Table 6) or "pressure-sinkage".
  std::string model = "revised";
  bool IsValid(std::string* error) const;
};

// Fits `options.model` to the combined (mean) curve of every `<foot>_<medium>.csv` in `dir` and returns the
// library JSON text (what `terrafit terrain build DIR --out FILE` writes). `log` (if given) receives one line
// per fit. Every file is tried: each one that cannot be read or gives no usable fit is appended to `problems`
// (if given; one line naming the file), and at the end the call throws InputError if any file was unreadable
// (or the folder is empty), else SolverError if any fit was not usable; no partial library is returned.
std::string build_terrain_library(const std::string& dir, const TerrainBuildOptions& options = {},
                                  std::vector<std::string>* log = nullptr,
                                  std::vector<std::string>* problems = nullptr);

}  // namespace terrafit::predict
