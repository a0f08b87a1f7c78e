// Terrain library: load, look up, locate the bundled file, and build it from curve files.
#include "terrafit/predict/terrain.h"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>

#include "predict_internal.h"
#include "terrafit/calibration/fit.h"
#include "terrafit/error.h"
#include "terrafit/geometry/foot_json.h"
#include "terrafit/io/csv.h"

#ifndef TERRAFIT_DATA_DIR
#define TERRAFIT_DATA_DIR ""
#endif
#ifndef TERRAFIT_SOURCE_DATA_DIR
#define TERRAFIT_SOURCE_DATA_DIR ""
#endif
#ifndef TERRAFIT_BUILD_DIR
#define TERRAFIT_BUILD_DIR ""
#endif

namespace terrafit::predict {

using nlohmann::json;
namespace fs = std::filesystem;

namespace {

constexpr const char* kFormat = "terrafit-terrain-library";
constexpr int kVersion = 1;
constexpr const char* kBundledName = "terrain/han2020.json";

std::string normalize_medium(std::string_view s) {
  std::string out;
  for (char c : s) {
    const unsigned char u = static_cast<unsigned char>(c);
    if (c == ' ' || c == '_') out += '-';
    else out += static_cast<char>(std::tolower(u));
  }
  return out;
}

void check_keys(const json& j, const std::set<std::string>& allowed, const std::string& where) {
  for (auto it = j.begin(); it != j.end(); ++it)
    if (!allowed.count(it.key())) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      throw InputError(where + ": unknown key '" + it.key() + "' (expected one of " + list + ")");
    }
}

const json& require(const json& j, const char* key, const std::string& where) {
  if (!j.contains(key)) throw InputError(where + ": missing key '" + std::string(key) + "'");
  return j.at(key);
}

std::string require_string(const json& j, const char* key, const std::string& where) {
  const json& v = require(j, key, where);
  if (!v.is_string()) throw InputError(where + ": '" + key + "' must be a string, found " + v.dump());
  return v.get<std::string>();
}

std::string exe_dir() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string() : p.parent_path().string();
}

// Last component of a folder path, "test_data/han2020/" -> "han2020".
std::string source_dir_name(const std::string& dir) {
  fs::path p = fs::path(dir).lexically_normal();
  if (p.filename().empty()) p = p.parent_path();
  return p.filename().string();
}

std::vector<std::string> fit_warnings(const json& fit, const std::string& where) {
  std::vector<std::string> out;
  if (!fit.contains("warnings")) return out;
  const json& w = fit.at("warnings");
  if (!w.is_array()) throw InputError(where + ".fit: 'warnings' must be an array of strings");
  for (const json& x : w) {
    if (!x.is_string()) throw InputError(where + ".fit: 'warnings' must be an array of strings");
    out.push_back(x.get<std::string>());
  }
  return out;
}

}  // namespace

TerrainLibrary TerrainLibrary::parse(std::string_view json_text, const std::string& name,
                                     const PredictorOptions& options) {
  const json j = detail::parse_json_text(json_text, name);
  if (!j.is_object()) throw InputError(name + ": expected a terrain library object, found " +
                                       std::string(j.type_name()));
  check_keys(j, {"format", "version", "description", "generated_by", "source_dir", "model", "entries"}, name);
  if (require_string(j, "format", name) != kFormat)
    throw InputError(name + ": 'format' must be \"" + std::string(kFormat) + "\", found " + j.at("format").dump());
  const json& ver = require(j, "version", name);
  if (!ver.is_number_integer() || ver.get<int>() != kVersion)
    throw InputError(name + ": 'version' must be " + std::to_string(kVersion) + ", found " + ver.dump());
  const json& entries = require(j, "entries", name);
  if (!entries.is_array() || entries.empty())
    throw InputError(name + ": 'entries' must be a non-empty array, found " + entries.dump().substr(0, 60));
  TerrainLibrary lib;
  lib.path_ = name;
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const json& e = entries[i];
    const std::string where = name + ": entries[" + std::to_string(i) + "]";
    if (!e.is_object()) throw InputError(where + ": expected an object, found " + e.dump().substr(0, 60));
    check_keys(e, {"medium", "foot", "source_file", "fit"}, where);
    const std::string medium = require_string(e, "medium", where);
    const std::string foot_name = require_string(e, "foot", where);
    const json& fit = require(e, "fit", where);
    Predictor pred = detail::predictor_from_json(fit, nullptr, options, where + ".fit");
    const geometry::Foot& foot = pred.parameters().foot;
    geometry::FootShape shape;
    try {
      shape = geometry::foot_shape_from_string(foot_name);
    } catch (const InputError& ex) {
      throw InputError(where + ": " + ex.what());
    }
    if (shape != foot.shape)
      throw InputError(where + ": 'foot' is \"" + foot_name + "\" but the fit's context.foot is " + foot.name());
    const json& st = fit.contains("statistics") ? fit.at("statistics") : json::object();
    auto num = [&](const char* key) {
      return st.contains(key) && st.at(key).is_number() ? st.at(key).get<double>() : kNaN;
    };
    lib.entries_.push_back(TerrainEntry{normalize_medium(medium), foot, std::string(models::to_string(
                                            pred.parameters().model)),
                                        e.contains("source_file") && e.at("source_file").is_string()
                                            ? e.at("source_file").get<std::string>()
                                            : std::string(),
                                        num("r2"), num("rmse"), static_cast<int>(num("n_points")), pred,
                                        fit_warnings(fit, where), fit});
  }
  for (std::size_t i = 0; i < lib.entries_.size(); ++i)
    for (std::size_t k = 0; k < i; ++k)
      if (lib.entries_[i].medium == lib.entries_[k].medium && lib.entries_[i].foot.shape == lib.entries_[k].foot.shape)
        throw InputError(name + ": entries[" + std::to_string(i) + "] repeats " + lib.entries_[i].medium + " / " +
                         lib.entries_[i].foot.name());
  return lib;
}

TerrainLibrary TerrainLibrary::load(const std::string& path, const PredictorOptions& options) {
  return parse(io::read_file(path), path, options);
}

std::string TerrainLibrary::bundled_path() {
  std::vector<std::string> dirs;
  if (const char* env = std::getenv("TERRAFIT_DATA_DIR"); env && *env) dirs.emplace_back(env);
  const std::string exe = exe_dir();
  // A program running from terrafit's own build tree uses the source tree's data, not an older install.
  const std::string build = TERRAFIT_BUILD_DIR;
  const bool in_build_tree = !build.empty() && exe.compare(0, build.size(), build) == 0 &&
                             (exe.size() == build.size() || exe[build.size()] == '/');
  if (!exe.empty()) dirs.push_back(exe + "/../share/terrafit");
  if (in_build_tree && *TERRAFIT_SOURCE_DATA_DIR) dirs.emplace_back(TERRAFIT_SOURCE_DATA_DIR);
  if (*TERRAFIT_DATA_DIR) dirs.emplace_back(TERRAFIT_DATA_DIR);
  if (!in_build_tree && *TERRAFIT_SOURCE_DATA_DIR) dirs.emplace_back(TERRAFIT_SOURCE_DATA_DIR);
  std::string tried;
  for (const std::string& d : dirs) {
    const fs::path p = fs::path(d) / kBundledName;
    std::error_code ec;
    if (fs::is_regular_file(p, ec)) return p.lexically_normal().string();
    tried += (tried.empty() ? "" : ", ") + p.string();
  }
  throw InputError("bundled terrain library not found: searched " + (tried.empty() ? "nothing" : tried) +
                   " (set TERRAFIT_DATA_DIR or pass a library file)");
}

std::vector<std::string> TerrainLibrary::media() const {
  std::vector<std::string> out;
  for (const TerrainEntry& e : entries_)
    if (std::find(out.begin(), out.end(), e.medium) == out.end()) out.push_back(e.medium);
  return out;
}

const TerrainEntry& TerrainLibrary::find(std::string_view medium, std::string_view foot) const {
  const std::string m = normalize_medium(medium);
  const geometry::FootShape shape = geometry::foot_shape_from_string(foot);
  for (const TerrainEntry& e : entries_)
    if (e.medium == m && e.foot.shape == shape) return e;
  std::string have;
  for (const TerrainEntry& e : entries_) have += (have.empty() ? "" : ", ") + e.medium + "/" + e.foot.name();
  throw InputError(path_ + ": no terrain '" + std::string(medium) + "' with a " +
                   std::string(geometry::to_string(shape)) + " foot; the library holds " + have);
}

bool TerrainBuildOptions::IsValid(std::string* error) const {
  if (model == models::Revised::kName || model == models::PressureSinkage::kName) return true;
  if (error) *error = "terrain build model must be 'revised' or 'pressure-sinkage', got '" + model + "'";
  return false;
}

std::string build_terrain_library(const std::string& dir, const TerrainBuildOptions& options,
                                  std::vector<std::string>* log, std::vector<std::string>* problems) {
  std::string error;
  if (!options.IsValid(&error)) throw InputError(error);
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw InputError(dir + ": expected a folder of <foot>_<medium>.csv curves");
  struct Item {
    int foot_rank;
    std::string medium;
    fs::path path;
    geometry::FootShape shape;
  };
  constexpr geometry::FootShape kShapes[] = {geometry::FootShape::kHemispherical,
                                             geometry::FootShape::kSemicylindrical,
                                             geometry::FootShape::kRectangular, geometry::FootShape::kCircular};
  std::vector<Item> items;
  for (const auto& de : fs::directory_iterator(dir, ec)) {
    if (!de.is_regular_file() || de.path().extension() != ".csv") continue;
    const std::string stem = de.path().stem().string();
    const auto us = stem.find('_');
    if (us == std::string::npos) continue;
    const std::string foot = stem.substr(0, us);
    for (int r = 0; r < 4; ++r)
      if (foot == geometry::to_string(kShapes[r]))
        items.push_back({r, normalize_medium(stem.substr(us + 1)), de.path(), kShapes[r]});
  }
  if (ec) throw InputError(dir + ": cannot list the folder: " + ec.message());
  if (items.empty())
    throw InputError(dir + ": no <foot>_<medium>.csv curve files (foot one of hemispherical, semicylindrical, "
                           "rectangular, circular)");
  std::sort(items.begin(), items.end(), [](const Item& a, const Item& b) {
    return a.medium != b.medium ? a.medium < b.medium : a.foot_rank < b.foot_rank;
  });
  json entries = json::array();
  // A batch: a bad file is recorded and the next one read, so one run names every problem; the library is one
  // document, so it is returned only when every file gave a usable model (docs/predict.md, "Building").
  std::vector<std::string> input_problems, solver_problems;
  for (const Item& it : items) {
    Recording rec;
    try {
      rec = io::read_curve_csv(it.path.string());
    } catch (const InputError& e) {
      input_problems.push_back(e.what());
      if (problems) problems->push_back(e.what());
      continue;
    }
    const geometry::Foot foot = geometry::Foot::paper(it.shape);
    const std::string medium = rec.combined.meta.medium.empty() ? it.medium : normalize_medium(rec.combined.meta.medium);
    const calibration::FitResult fit = options.model == models::Revised::kName
                                           ? calibration::fit_revised(rec.combined, foot)
                                           : calibration::fit_pressure_sinkage(rec.combined, foot);
    // Only a usable fit enters the library (the same rule predict applies when it loads one).
    if (!fit.usable()) {
      solver_problems.push_back(it.path.string() + ": the " + options.model + " fit is not usable (" +
                                fit.why_not_usable() + "); not put into the library");
      if (problems) problems->push_back(solver_problems.back());
      continue;
    }
    json fj = fit.to_json();
    if (!fj["context"].is_object()) fj["context"] = json::object();
    if (!fj["context"].contains("foot"))
      fj["context"]["foot"] = geometry::foot_to_json(foot);
    if (!fj["context"].contains("medium")) fj["context"]["medium"] = medium;
    // Check the document loads before it is written out.
    detail::predictor_from_json(fj, nullptr, {}, it.path.string());
    entries.push_back({{"medium", medium}, {"foot", foot.name()},
                       {"source_file", it.path.filename().string()}, {"fit", fj}});
    if (log) {
      char buf[256];
      std::snprintf(buf, sizeof buf, "%-16s %-16s %s: R^2 = %.5f, RMSE = %.4g, %d points", medium.c_str(),
                    foot.name().c_str(), options.model.c_str(), fit.statistics.r2, fit.statistics.rmse,
                    fit.statistics.n_points);
      log->push_back(buf);
    }
  }
  const std::size_t bad = input_problems.size() + solver_problems.size();
  if (bad > 0) {
    const std::string what = std::to_string(bad) + " of " + std::to_string(items.size()) +
                             " curve files gave no usable model (first: " +
                             (input_problems.empty() ? solver_problems : input_problems).front() +
                             "); no library written";
    if (!input_problems.empty()) throw InputError(dir + ": " + what);
    throw SolverError(dir + ": " + what);
  }
  json lib = {{"format", kFormat},
              {"version", kVersion},
              {"description", "Calibrated " + options.model + " force models, one per foot and medium, fitted to "
                              "the mean curve of each <foot>_<medium>.csv"},
              {"generated_by", "terrafit terrain build .../" + source_dir_name(dir) +
                               " --model " + options.model},
              {"source_dir", source_dir_name(dir)},
              {"model", options.model},
              {"entries", entries}};
  return lib.dump(1) + "\n";
}

}  // namespace terrafit::predict
