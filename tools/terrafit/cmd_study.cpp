// `terrafit study speed|size|compaction|shape`: one of the seed paper's DEM studies (docs/studies.md). Runs each
// level on --replicates bed seeds in the DEM, caching every run in --out/runs (an interrupted study continues from
// its finished runs), and writes the study's JSON and the level means' curves beside them.
//   terrafit study KIND --foot F --sand S [--replicates R] [--levels X,Y,...] [--out DIR] [--scenario FILE.json]
#include <unistd.h>

#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>

#include "command.h"
#include "terrafit/dem/scenario.h"
#include "terrafit/error.h"
#include "terrafit/io/csv.h"
#include "terrafit/io/number_format.h"
#include "terrafit/study/study.h"

namespace terrafit::cli {
namespace {

struct StudyCliOptions {
  std::string kind, scenario, foot, sand = "quartz-sand-3", out;
  std::vector<double> levels;
  int replicates = 3;
  long long seed = 1;
  double size_scale = 0.0, max_depth = 0.0;
  int threads = 1;
};

// The level means' curves, long form: level, depth_m, mean_force_N, sd_force_N.
std::string curves_csv(const study::StudyResult& r) {
  std::ostringstream os;
  os << "# study: " << study::to_string(r.kind) << "\nlevel,depth_m,mean_force_N,sd_force_N\n";
  for (const auto& l : r.levels)
    for (std::size_t i = 0; i < l.depth_m.size(); ++i)
      os << l.label << "," << io::number::significant(l.depth_m[i], 9) << ","
         << io::number::significant(l.mean_force_N[i], 9) << "," << io::number::significant(l.sd_force_N[i], 9) << "\n";
  return os.str();
}

int run_study_cmd(const StudyCliOptions& o, CLI::App& sub) {
  const study::StudyKind kind = study::study_kind_from_string(o.kind);
  dem::Scenario base;
  if (!o.scenario.empty()) {
    if (sub.count("--foot") || sub.count("--sand")) throw InputError("study: give --foot/--sand or --scenario, not both");
    base = dem::scenario_from_json_text(io::read_file(o.scenario), o.scenario, {.require_foot_and_sand = true});
  } else {
    if (o.foot.empty()) throw InputError("study: --foot NAME or --scenario FILE.json is required");
    base = dem::Scenario::preset(o.foot, o.sand);
  }
  if (sub.count("--size-scale")) base.sand.size_scale = o.size_scale;
  if (sub.count("--max-depth")) base.intrusion.max_depth_m = o.max_depth;
  base.numerics.threads = o.threads;
  study::StudyOptions so;
  so.kind = kind;
  so.replicates = o.replicates;
  so.seed = static_cast<std::uint64_t>(o.seed);
  so.levels = o.levels;
  const study::StudyPlan plan = study::plan_study(base, so);
  const std::string dir = o.out.empty() ? "study_" + std::string(study::to_string(kind)) : o.out;
  const bool tty = isatty(STDERR_FILENO);
  std::cerr << "terrafit: study " << study::to_string(kind) << ": " << plan.levels.size() << " levels x "
            << o.replicates << " bed seeds; runs cached in " << dir << "/runs\n";
  const study::StudyResult r = study::run_study(plan, dir, [tty](int done, int total, const std::string& run, bool cached) {
    std::cerr << (tty ? "\r" : "") << "  [" << done << "/" << total << "] " << run << (cached ? " (cached)" : "")
              << (tty ? "        " : "\n") << std::flush;
  });
  if (tty) std::cerr << "\n";
  io::write_file_atomic((std::filesystem::path(dir) / "study.json").string(), json_text(r.to_json()));
  io::write_file_atomic((std::filesystem::path(dir) / "curves.csv").string(), curves_csv(r));
  std::cout << std::setprecision(4) << "study " << study::to_string(kind) << " (" << plan.levels.front().scenario.intrusion.foot
            << " foot, " << base.sand.name << ", " << o.replicates << " bed seeds per level; response: the depth-averaged force)\n";
  for (const auto& l : r.levels)
    std::cout << "  " << std::left << std::setw(16) << l.label << std::right << " " << l.mean_N << " N  [95 %: "
              << l.ci95_low_N << ", " << l.ci95_high_N << "]  SD " << l.sd_N << " N\n";
  for (const auto& t : r.tests)
    std::cout << "  " << t.name << ": statistic " << t.statistic << ", p = " << t.p_value << ", " << t.effect_name << " "
              << t.effect << "\n";
  std::cout << "paper: " << r.conclusion << "\nverdict: " << r.verdict << " -- " << r.evidence << "\n"
            << "runs: " << r.runs_done << " made (" << std::setprecision(3) << r.cpu_seconds << " s CPU of intrusion, beds not counted), " << r.runs_cached
            << " from the cache\nstudy: " << dir << "/study.json, " << dir << "/curves.csv\n";
  return kExitOk;
}

const bool registered = register_command(
    "study", "run one of the paper's DEM studies (speed, size, compaction, shape) with replicates and its statistic",
    [](CLI::App& sub) {
      auto o = std::make_shared<StudyCliOptions>();
      sub.add_option("kind", o->kind, "speed | size | compaction | shape")->required();
      sub.add_option("--foot", o->foot, "foot: hemispherical, semicylindrical, rectangular, circular");
      sub.add_option("--sand", o->sand, "sand preset: " + dem::sand_preset_list())->capture_default_str();
      sub.add_option("--scenario", o->scenario, "base scenario JSON instead of --foot/--sand (docs/dem.md)");
      sub.add_option("--replicates", o->replicates, "bed seeds per level (2-20)")->capture_default_str();
      sub.add_option("--seed", o->seed, "first bed seed; replicate r uses seed + r on every level")->capture_default_str();
      sub.add_option("--levels", o->levels,
                     "speed: speeds [m/s] (default 0.025,0.05,0.1); compaction: plate pressures [Pa] (default 5000)")
          ->delimiter(',');
      sub.add_option("--size-scale", o->size_scale, "coarse-graining factor of the grains (>= 1)")->check(kPositive);
      sub.add_option("--max-depth", o->max_depth, "intrusion depth [m]")->check(kPositive);
      sub.add_option("--threads", o->threads, "OpenMP threads of each DEM run")->capture_default_str();
      sub.add_option("--out,-o", o->out, "study folder (default study_<kind>; runs/ inside is the cache)");
      sub.footer(
          "Examples:\n"
          "  terrafit study speed --foot circular --sand quartz-sand-1 --replicates 3 --levels 0.025,0.05,0.1\n"
          "  terrafit study shape --foot hemispherical --sand quartz-sand-3 --out study_shape   # rerun: continues");
      CLI::App* self = &sub;
      return Runner([o, self] { return run_study_cmd(*o, *self); });
    });

}  // namespace
}  // namespace terrafit::cli
