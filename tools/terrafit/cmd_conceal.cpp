// `terrafit conceal`: regenerate the concealed diagnosis suite (pairs + separate answer key), deterministic.
#include <iostream>
#include <memory>

#include "command.h"
#include "suites/analytic.h"
#include "suites/dem_suite.h"
#include "terrafit/error.h"
#include "terrafit/io/output_set.h"

namespace terrafit::cli {
namespace {

const bool registered = register_command(
    "conceal", "Generate the concealed mismatch-diagnosis suite (SIM/REAL pairs and a separate answer key)",
    [](CLI::App& sub) {
      auto o = std::make_shared<suites::ConcealOptions>();
      auto d = std::make_shared<suites::DemSuiteOptions>();
      sub.add_option("--out", o->out_dir, "output folder")->capture_default_str();
      sub.add_option("--seed", o->seed, "random seed")->capture_default_str()->check(kSeed);
      auto dem = std::make_shared<bool>(false);
      auto dem_only = std::make_shared<bool>(false);
      sub.add_flag("--dem", *dem,
                   "also run the DEM-made pairs into <out>/dem (slow: ~55 min of CPU in all with 5 replicates; resumable, existing pairs "
                   "are kept; docs/concealed-dem.md)");
      sub.add_flag("--dem-only", *dem_only, "with --dem: skip the analytic suite");
      sub.add_option("--threads", d->threads, "OpenMP threads of each DEM run")->capture_default_str()->check(kThreads);
      sub.add_option("--replicates", d->replicates, "bed seeds (replicates) per DEM curve")->capture_default_str();
      sub.add_option("--work", d->work_dir, "folder for prepared beds and single DEM runs (default <out>/dem/work)");
      sub.add_option("--shard", d->shard, "with --shards: run the bed groups g with g % shards == shard")
          ->capture_default_str();
      sub.add_option("--shards", d->shards, "split the DEM work between this many processes")->capture_default_str();
      sub.add_option("--dem-magnitude", d->magnitude,
                     "with --dem: only the 'small' or the 'large' effect pairs (null pairs always); with another --seed "
                     "a cheaper fresh draw for validation; 'random': a validation draw with magnitudes drawn from "
                     "continuous ranges and decoy conditions on other pairs (docs/concealed-dem.md); 'series': the same, each effect's "
                     "magnitude drawn once and pressed by every foot on the same beds (a test series for diagnose --pairs)");
      sub.add_option("--dem-feet", d->feet,
                     "with --dem: the feet, comma-separated (hemispherical, semicylindrical, rectangular, circular); with "
                     "another --seed a fresh draw on other feet")
          ->delimiter(',')
          ->capture_default_str();
      auto dry = std::make_shared<bool>(false);
      sub.add_flag("--dem-dry-run", *dry, "with --dem: write the DEM key and pair folders only, run nothing");
      sub.footer(
          "Examples:\n"
          "  terrafit conceal --out test_data/concealed\n"
          "  terrafit conceal --out test_data/concealed --dem --dem-only                 # the DEM pairs, one process\n"
          "  terrafit conceal --out test_data/concealed --dem --dem-only --shards 2 --shard 0 &\n"
          "  terrafit conceal --out test_data/concealed --dem --dem-only --shards 2 --shard 1   # two processes\n"
          "  terrafit conceal --out /tmp/dem-fresh --dem --dem-only --seed 7 --dem-magnitude large  # fresh subset\n"
          "  terrafit conceal --out /tmp/dem-rand --dem --dem-only --seed 41 --replicates 3 --dem-magnitude random\n"
          "  terrafit conceal --out /tmp/dem-feet --dem --dem-only --seed 8 --dem-magnitude large \\\n"
          "      --dem-feet rectangular,semicylindrical                                     # the other two feet");
      CLI::App* app = &sub;
      return Runner([o, d, dem, dem_only, dry, app] {
        // Every option is checked before anything is written (docs/robustness.md): the DEM options too, although
        // the analytic suite is written first; a DEM option without --dem is refused, not ignored.
        std::string why;
        if (!o->IsValid(&why)) throw InputError("conceal: " + why);
        if (!*dem)
          for (const char* opt : {"--threads", "--replicates", "--work", "--shard", "--shards", "--dem-magnitude",
                                  "--dem-feet", "--dem-only", "--dem-dry-run"})
            if (app->count(opt)) throw InputError(std::string("conceal: ") + opt + " applies only with --dem");
        suites::DemSuiteOptions opt = *d;
        opt.out_dir = o->out_dir;
        opt.seed = o->seed;
        opt.run_dem = !*dry;
        if (*dem && !opt.IsValid(&why)) throw InputError("conceal --dem: " + why);
        io::check_output_dir(o->out_dir, "--out");
        if (!d->work_dir.empty()) io::check_output_dir(d->work_dir, "--work");
        if (!(*dem && *dem_only)) {
          const int n = suites::generate_concealed_suite(*o);
          std::cout << "wrote " << n << " pairs and answer_key.json to " << o->out_dir << "\n";
        }
        if (*dem) {
          const int m = suites::generate_dem_pairs(opt);
          std::cout << "planned " << m << " DEM-made pairs in " << o->out_dir << "/dem (see " << o->out_dir
                    << "/dem/README.md for how many are written)\n";
        }
        return kExitOk;
      });
    });

}  // namespace
}  // namespace terrafit::cli
