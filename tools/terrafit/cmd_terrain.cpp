// `terrafit terrain build DIR --out FILE`: the checked-in command that builds the terrain library (one calibrated
// force model per foot and medium) from a folder of <foot>_<medium>.csv curves;
// `terrafit terrain list [--library FILE]`: what a library holds. Format: docs/predict.md.
#include <cstdio>
#include <iostream>
#include <memory>

#include "command.h"
#include "terrafit/error.h"
#include "terrafit/io/csv.h"
#include "terrafit/io/number_format.h"
#include "terrafit/io/output_set.h"
#include "terrafit/predict/terrain.h"

namespace terrafit::cli {
namespace {

struct TerrainOptions {
  std::string dir;
  std::string out;
  std::string library;  // "" = bundled
  predict::TerrainBuildOptions build;
};

int run_build(const TerrainOptions& o) {
  io::OutputSet outputs;  // checked before the fits (docs/robustness.md)
  outputs.add_file(o.out, "--out");
  std::vector<std::string> log, problems;
  std::string text;
  try {
    text = predict::build_terrain_library(o.dir, o.build, &log, &problems);
  } catch (const std::runtime_error&) {  // InputError or SolverError
    // A batch: the good fits and then every bad file, one line each, before the summary error (exit 2 or 1).
    for (const std::string& line : log) std::cout << line << "\n";
    for (const std::string& p : problems) std::cerr << "terrafit: error: " << p << "\n";
    throw;
  }
  for (const std::string& line : log) std::cout << line << "\n";
  // Load what is about to be written, so a library that cannot be read back is never written.
  const predict::TerrainLibrary lib = predict::TerrainLibrary::parse(text, o.out);
  outputs.stage(o.out, text);
  outputs.commit();
  std::cout << "wrote " << o.out << " (" << lib.entries().size() << " models)\n";
  return kExitOk;
}

int run_list(const TerrainOptions& o) {
  const predict::TerrainLibrary lib = o.library.empty() ? predict::TerrainLibrary::load_bundled()
                                                        : predict::TerrainLibrary::load(o.library);
  std::cout << "terrain library " << lib.path() << "\n";
  std::printf("%-16s %-16s %-17s %9s %10s %9s %7s\n", "medium", "foot", "model", "R^2", "RMSE", "depths mm",
              "points");
  for (const predict::TerrainEntry& e : lib.entries()) {
    const auto& p = e.predictor.parameters();
    const std::string range =
        io::number::fixed(p.depth_min_m * 1e3, 1) + "-" + io::number::fixed(p.depth_max_m * 1e3, 1);
    std::printf("%-16s %-16s %-17s %9.5f %10.4g %9s %7d\n", e.medium.c_str(), e.foot.name().c_str(),
                e.model.c_str(), e.r2, e.rmse, range.c_str(), e.n_points);
  }
  return kExitOk;
}

const bool registered = register_command(
    "terrain", "Build or list the terrain library of calibrated models (used by `terrafit predict --terrain`)",
    [](CLI::App& sub) {
      auto o = std::make_shared<TerrainOptions>();
      sub.require_subcommand(1);
      CLI::App* build = sub.add_subcommand("build", "Fit one model per <foot>_<medium>.csv in DIR and write the "
                                                    "library JSON");
      build->add_option("dir", o->dir, "folder of curve CSV files, e.g. test_data/han2020")->required();
      build->add_option("--out", o->out, "library JSON to write, e.g. data/terrain/han2020.json")->required();
      build->add_option("--model", o->build.model, "force model: revised or pressure-sinkage")
          ->capture_default_str();
      build->footer("Example:\n  terrafit terrain build test_data/han2020 --out data/terrain/han2020.json\n"
                    "Every file is tried and each bad one named; the library is written only when all give a usable model.\n"
                    "Exit codes: 0 written, 1 a fit not usable, 2 bad input (nothing is written).");
      CLI::App* list = sub.add_subcommand("list", "List the media and feet a terrain library holds");
      list->add_option("--library", o->library, "library JSON (default: the bundled one)");
      return Runner([o, build] {
        std::string error;
        if (build->parsed()) {
          if (!o->build.IsValid(&error)) throw InputError("terrain build: " + error);
          return run_build(*o);
        }
        return run_list(*o);
      });
    });

}  // namespace
}  // namespace terrafit::cli
