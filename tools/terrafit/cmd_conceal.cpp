// `terrafit conceal`: regenerate the concealed diagnosis suite (pairs + separate answer key), deterministic.
#include <iostream>
#include <memory>

#include "command.h"
#include "terrafit/diagnosis/concealed.h"

namespace terrafit::cli {
namespace {

const bool registered = register_command(
    "conceal", "Generate the concealed mismatch-diagnosis suite (SIM/REAL pairs and a separate answer key)",
    [](CLI::App& sub) {
      auto o = std::make_shared<diagnosis::ConcealOptions>();
      sub.add_option("--out", o->out_dir, "output folder")->capture_default_str();
      sub.add_option("--seed", o->seed, "random seed")->capture_default_str();
      auto dem = std::make_shared<bool>(false);
      auto threads = std::make_shared<int>(1);
      sub.add_flag("--dem", *dem, "also run the DEM-made pairs into <out>/dem (slow: minutes per pair)");
      sub.add_option("--threads", *threads, "OpenMP threads of the DEM runs")->capture_default_str();
      auto dry = std::make_shared<bool>(false);
      sub.add_flag("--dem-dry-run", *dry, "with --dem: write the DEM scenarios and key only, run nothing");
      return Runner([o, dem, threads, dry] {
        const int n = diagnosis::generate_concealed_suite(*o);
        std::cout << "wrote " << n << " pairs and answer_key.json to " << o->out_dir << "\n";
        if (*dem) {
          const int m = diagnosis::generate_dem_pairs(o->out_dir, o->seed, *threads, !*dry);
          std::cout << "wrote " << m << " DEM-made pairs to " << o->out_dir << "/dem\n";
        }
        return kExitOk;
      });
    });

}  // namespace
}  // namespace terrafit::cli
