// `terrafit simulate`: DEM intrusion of a foot into a sand bed (docs/dem.md). Writes a force-depth CSV that
// `terrafit fit` reads, the full scenario as JSON beside it, optional VTK particle snapshots, and a bed file.
//   terrafit simulate --foot NAME --sand quartz-sand-N [--shape irregular|spheres] [--compacted] [--speed M_PER_S]
//                     [--out curve.csv] [--vtk DIR] [--bed FILE] [--seed N] [--threads N]
//   terrafit simulate --scenario FILE.json [same flags override the file]
//   terrafit simulate ... --engine liggghts [--np N] [--run-dir DIR]   the same scenario run by LIGGGHTS
//   terrafit simulate ... --engine liggghts --export DIR               deck + job script only (docs/liggghts.md)
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>
#include <thread>

#include "command.h"
#include "read_flags.h"
#include "terrafit/dem/scenario.h"
#include "terrafit/error.h"
#include "terrafit/io/csv.h"
#include "terrafit/io/output_set.h"
#include "terrafit/liggghts/deck.h"
#include "terrafit/liggghts/run.h"

namespace terrafit::cli {
namespace {

struct SimulateCliOptions {
  std::string scenario, sand = "quartz-sand-3", shape, out, json, vtk, bed;
  FootFlags foot;
  std::string rolling;  // --rolling: the rolling-resistance sub-model (overrides the scenario)
  std::string engine = "thin", export_dir, run_dir;
  int np = 1;
  bool compacted = false, loose = false, progress = false, no_progress = false, print_scenario = false;
  double speed = 0.0, max_depth = 0.0, size_scale = 0.0;
  long long seed = -1;
  int threads = -1;
};

std::string default_out(const dem::Scenario& s, const std::string& engine) {
  return (engine == "liggghts" ? "liggghts_" : "dem_") + s.intrusion.foot + "_" + s.sand.name + (s.shape == dem::ShapeMix::kSpheres ? "_spheres" : "") +
         (s.bed.compacted ? "_compacted" : "") + ".csv";
}

// "circular foot (scale 0.25)", or for a foot given by its dimensions "circular foot (5026.5 mm^2 sole)".
std::string foot_text(const dem::Scenario& s) {
  std::ostringstream t;
  t << std::setprecision(5) << s.intrusion.foot << " foot (";
  if (s.intrusion.foot_geometry)
    t << "given by its dimensions, " << s.intrusion.foot_geometry->full_area_m2() * 1e6 << " mm^2 cross-section)";
  else
    t << "scale " << s.intrusion.foot_scale << ")";
  return t.str();
}

std::string sidecar(const std::string& csv) {
  std::filesystem::path p(csv);
  p.replace_extension(".scenario.json");
  return p.string();
}

// A multi-threaded run on cores that other processes keep busy waits at every step's barriers for a
// descheduled thread: measured 181 s instead of 11 s with one competing process (docs/dem.md). Warn, do not refuse.
void warn_if_cores_busy(int threads) {
  const int cores = std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  if (threads == 0) threads = cores;
  double load = 0.0;
  if (threads > 1 && getloadavg(&load, 1) == 1 && load > cores - threads + 0.5)
    std::cerr << "terrafit: warning: " << threads << " threads on " << cores << " cores while other processes keep them busy"
              << " (load average " << load << "): the run may be many times slower than with --threads 1\n";
}

// --engine liggghts: the library renders the deck (refusing unmappable keys), then either exports the run folder
// or runs LIGGGHTS in it and writes the curve and scenario JSON as a thin-DEM run does.
int run_liggghts_engine(const dem::Scenario& s, const SimulateCliOptions& o) {
  liggghts::RunOptions ro;
  ro.ranks = o.np;
  const liggghts::Deck deck = liggghts::render_deck(s, {.ranks = o.np});
  if (!o.export_dir.empty()) {
    if (!o.out.empty() || !o.json.empty() || !o.run_dir.empty())
      throw InputError("simulate: --export writes only the run folder; --out, --json and --run-dir are for a run");
    io::OutputSet outputs;
    outputs.add_dir(o.export_dir, "--export");
    liggghts::write_run_dir(outputs.staging_dir(o.export_dir), s, deck, ro);
    outputs.commit();
    std::cout << "LIGGGHTS run folder: " << o.export_dir << " (" << liggghts::kDeckFile << ", " << liggghts::kJobFile
              << ", " << deck.insert_bodies << " bodies to insert, dt " << deck.dt_s * 1e6 << " us)\n"
              << "run it: cd " << o.export_dir << " && sbatch " << liggghts::kJobFile << "   (or mpirun -np " << o.np
              << " liggghts -in " << liggghts::kDeckFile << " -log " << liggghts::kLogFile << ")\n"
              << "then:   terrafit ingest " << o.export_dir << "\n";
    return kExitOk;
  }
  const std::string out = o.out.empty() ? default_out(s, o.engine) : o.out;
  const std::string json = o.json.empty() ? sidecar(out) : o.json;
  std::string run_dir = o.run_dir;
  if (run_dir.empty()) run_dir = std::filesystem::path(out).replace_extension(".run").string();
  io::OutputSet outputs;
  outputs.add_file(out, "--out");
  outputs.add_file(json, "--json");
  io::check_output_dir(run_dir, "--run-dir");
  // The run folder is written in place and kept when LIGGGHTS fails: its log says why.
  liggghts::write_run_dir(run_dir, s, deck, ro);
  std::cerr << "terrafit: running LIGGGHTS on " << o.np << (o.np == 1 ? " rank" : " ranks") << "; log: " << run_dir << "/"
            << liggghts::kLogFile << "\n";
  const liggghts::RunResult r = liggghts::run_liggghts(run_dir, ro);
  outputs.stage_with(out, [&r](const std::string& tmp) { io::write_curve_csv(tmp, r.curve); });
  outputs.stage(json, json_text(nlohmann::json::parse(r.scenario_json)));
  outputs.commit();
  std::cout << std::setprecision(4) << "LIGGGHTS (" << r.liggghts_version << ", " << r.ranks << (r.ranks == 1 ? " rank" : " ranks")
            << "): " << foot_text(s) << " into " << s.sand.name << " ("
            << dem::to_string(s.shape) << ", " << (s.bed.compacted ? "compacted" : "loose") << ", seed " << s.bed.seed << ")\n"
            << "  " << r.n_bodies << " particles (" << r.n_spheres << " spheres), dt " << r.dt_s * 1e6 << " us, " << r.steps
            << " steps (" << r.intrusion_steps << " intrusion), " << std::setprecision(3) << r.wall_seconds << " s wall\n"
            << std::setprecision(4) << "  free surface " << r.free_surface_z_m * 1e3 << " mm above the floor, max inertial number "
            << r.max_inertial_number << (r.quasi_static ? " (quasi-static)" : " (ABOVE the quasi-static limit)") << "\n";
  if (!r.curve.force_N.empty())
    std::cout << "  force at " << r.curve.depth_m.back() * 1e3 << " mm: " << r.curve.force_N.back() << " N\n";
  std::cout << "curve:    " << out << "\nscenario: " << json << "\nrun:      " << run_dir << "\n";
  return kExitOk;
}

int run_simulate(const SimulateCliOptions& o, CLI::App& sub) {
  dem::Scenario s;
  if (!o.scenario.empty()) {
    // A scenario file names its foot and sand: they select the preset every key not given keeps, and a default
    // foot is never what an unattended run meant (docs/robustness.md).
    s = dem::scenario_from_json_text(io::read_file(o.scenario), o.scenario, {.require_foot_and_sand = true});
    if (o.foot.named()) throw InputError("simulate: give --foot or --scenario, not both");
    o.foot.check();
  } else {
    // The foot: --foot NAME (the paper's, at --foot-scale, default 0.25), with its dimensions, or --foot-json.
    const std::optional<geometry::Foot> foot = o.foot.from_options();
    if (!foot) throw InputError("simulate: --foot NAME or --scenario FILE.json is required");
    s = dem::Scenario::preset(foot->name(), o.sand);
    if (o.foot.dimensioned() || !o.foot.foot_json.empty()) s.intrusion.foot_geometry = *foot;
  }
  if (!o.scenario.empty() && sub.count("--sand")) throw InputError("simulate: give --sand or --scenario, not both");
  if (!o.shape.empty()) s.shape = dem::shape_mix_from_string(o.shape);
  if (!o.rolling.empty()) s.physics.rolling = dem::rolling_model_from_string(o.rolling);
  if (o.compacted) s.bed.compacted = true;
  if (o.loose) s.bed.compacted = false;
  if (sub.count("--speed")) s.intrusion.speed_m_per_s = o.speed;
  if (sub.count("--max-depth")) s.intrusion.max_depth_m = o.max_depth;
  if (sub.count("--size-scale")) s.sand.size_scale = o.size_scale;
  if (o.foot.scale() > 0) {
    if (s.intrusion.foot_geometry)
      throw InputError("simulate: --foot-scale scales the paper's foot; the scenario gives its foot by its dimensions");
    s.intrusion.foot_scale = o.foot.scale();
  }
  if (sub.count("--seed")) s.bed.seed = static_cast<uint64_t>(o.seed);
  if (sub.count("--threads")) s.numerics.threads = o.threads;
  if (!o.vtk.empty()) s.output.vtk_dir = o.vtk;
  // --bed FILE: reuse the prepared bed if the file exists, otherwise prepare one and save it there.
  if (!o.bed.empty()) {
    if (std::filesystem::exists(o.bed)) {
      s.bed_file = o.bed;
    } else {
      s.bed_file.clear();
      s.output.save_bed = o.bed;
      s.output.save_bed_format = std::filesystem::path(o.bed).extension() == ".json" ? dem::BedFileFormat::kJson
                                                                                    : dem::BedFileFormat::kBinary;
    }
  }
  std::string why;
  if (!s.IsValid(&why)) throw InputError((o.scenario.empty() ? std::string("simulate") : o.scenario) + ": " + why);
  if (o.print_scenario) {
    std::cout << dem::scenario_to_json_text(s);
    return kExitOk;
  }
  if (o.engine == "liggghts") return run_liggghts_engine(s, o);
  if (sub.count("--np") || !o.export_dir.empty() || !o.run_dir.empty())
    throw InputError("simulate: --np, --export and --run-dir need --engine liggghts");
  // Every output is checked before the run and written only after it, all together (docs/robustness.md).
  const std::string out = o.out.empty() ? default_out(s, o.engine) : o.out;
  const std::string json = o.json.empty() ? sidecar(out) : o.json;
  const std::string vtk = s.output.vtk_dir, bed_out = s.output.save_bed;
  io::OutputSet outputs;
  outputs.add_file(out, "--out");
  outputs.add_file(json, "--json");
  outputs.add_file(bed_out, o.bed.empty() ? "output.save_bed" : "--bed");
  outputs.add_dir(vtk, o.vtk.empty() ? "output.vtk_dir" : "--vtk");
  if (!vtk.empty()) s.output.vtk_dir = outputs.staging_dir(vtk);
  if (!bed_out.empty()) s.output.save_bed = outputs.staging_file(bed_out);
  warn_if_cores_busy(s.numerics.threads);
  const bool show = !o.no_progress && (o.progress || s.output.progress || isatty(STDERR_FILENO));
  dem::ProgressFn progress;
  int last_pct = -1;
  if (show) {
    progress = [&last_pct](double f, const std::string& phase) {
      const int pct = static_cast<int>(std::floor(100.0 * std::clamp(f, 0.0, 1.0)));
      if (pct == last_pct) return;
      last_pct = pct;
      const int width = 40, filled = pct * width / 100;
      std::fprintf(stderr, "\r[%s%s] %3d%% %-8s", std::string(filled, '#').c_str(),
                   std::string(width - filled, '.').c_str(), pct, phase.c_str());
      std::fflush(stderr);
    };
  }
  const dem::IntrusionResult r = dem::run_intrusion_detailed(s, progress);
  if (show) std::fprintf(stderr, "\n");
  // The scenario JSON names the outputs as the user gave them, not their temporary stand-ins.
  nlohmann::json sj = nlohmann::json::parse(r.scenario_json);
  sj["output"]["vtk_dir"] = vtk;
  sj["output"]["save_bed"] = bed_out;
  outputs.stage_with(out, [&r](const std::string& tmp) { dem::write_intrusion_csv(tmp, r); });
  outputs.stage(json, json_text(sj));
  outputs.commit();
  std::cout << std::setprecision(4);
  std::cout << "DEM: " << foot_text(s) << " into " << s.sand.name
            << " (" << dem::to_string(s.shape) << ", " << (s.bed.compacted ? "compacted" : "loose") << ", seed "
            << s.bed.seed << ")\n";
  std::cout << "  " << r.n_bodies << " particles (" << r.n_spheres << " spheres), dt " << r.dt_s * 1e6
            << " us (" << r.dt_s / r.rayleigh_time_s << " Rayleigh), " << r.steps << " steps, "
            << std::setprecision(3) << r.wall_seconds << " s (CPU " << r.cpu_seconds << " s)\n";
  if (r.intrusion_wall_seconds > 0.0)
    std::cout << "  intrusion: " << r.intrusion_steps << " steps in " << r.intrusion_wall_seconds << " s = "
              << std::setprecision(4)
              << static_cast<double>(r.n_spheres) * static_cast<double>(r.intrusion_steps) / r.intrusion_wall_seconds
              << " particle-timesteps/s (CPU " << std::setprecision(3) << r.intrusion_cpu_seconds << " s)\n";
  if (r.threads > 1)  // the contention fallback may run steps on one thread (docs/dem.md); the result is the same
    std::cout << "  threads: " << r.threads << " requested, " << r.threads_used << " used (intrusion steps on "
              << r.threads << ": " << r.intrusion_steps_parallel << ", on 1: " << r.intrusion_steps_one_thread << ")\n";
  std::cout << std::setprecision(4) << "  free surface " << r.free_surface_z_m * 1e3 << " mm above the floor, packing "
            << r.packing_fraction << "\n";
  std::cout << "  speed " << s.intrusion.speed_m_per_s * 1e3 << " mm/s, max inertial number " << r.max_inertial_number
            << (r.quasi_static ? " (quasi-static, limit " : " (ABOVE the quasi-static limit ")
            << s.intrusion.inertial_number_limit << ")\n";
  if (!r.curve.force_N.empty())
    std::cout << "  force at " << r.curve.depth_m.back() * 1e3 << " mm: " << r.curve.force_N.back() << " N\n";
  std::cout << "curve:    " << out << "\nscenario: " << json << "\n";
  if (!bed_out.empty()) std::cout << "bed:      " << bed_out << " (saved)\n";
  if (!s.bed_file.empty()) std::cout << "bed:      " << s.bed_file << " (reused)\n";
  if (!vtk.empty()) std::cout << "vtk:      " << vtk << "/particles.pvd\n";
  if (!r.quasi_static)
    std::cerr << "terrafit: warning: the run exceeded the quasi-static inertial-number limit; lower --speed\n";
  return kExitOk;
}

const bool registered = register_command(
    "simulate", "DEM intrusion of a foot into a simulated sand bed; writes a force-depth CSV for `fit`",
    [](CLI::App& sub) {
      auto o = std::make_shared<SimulateCliOptions>();
      sub.add_option("--scenario", o->scenario, "scenario JSON (docs/dem.md lists the keys)");
      add_foot_flags(sub, o->foot, {.foot_default = "",
                                    .scale_default = "default 0.25",
                                    .scale_alias = false,
                                    .shape_only = false});
      sub.add_option("--sand", o->sand, "sand preset: " + dem::sand_preset_list())->capture_default_str();
      sub.add_option("--shape", o->shape, "particle shapes: irregular (sphere/strip/polygon mix) | spheres");
      sub.add_option("--rolling", o->rolling,
                     "rolling resistance: edem-cdt (EDEM's, the presets' default) | constant-torque (LIGGGHTS's cdt) | none");
      sub.add_flag("--compacted", o->compacted, "compact the bed with a plate before the intrusion");
      sub.add_flag("--loose", o->loose, "no compaction (overrides the scenario file)");
      sub.add_option("--speed", o->speed, "intrusion speed [m/s] (default 0.05; the paper: 0.002)")->check(kPositive);
      sub.add_option("--max-depth", o->max_depth, "final depth below the free surface [m]")->check(kPositive);
      sub.add_option("--size-scale", o->size_scale, "coarse-graining factor on particle diameters (>= 1)")
          ->check(kPositive);
      sub.add_option("--out,-o", o->out, "curve CSV to write (default dem_<foot>_<sand>.csv)");
      sub.add_option("--json", o->json, "scenario JSON to write (default beside the curve: .scenario.json)");
      sub.add_option("--vtk", o->vtk, "folder for VTK particle snapshots (ParaView: open particles.pvd)");
      sub.add_option("--bed", o->bed, "prepared bed file: reused if it exists, else prepared and saved there");
      sub.add_option("--seed", o->seed, "random seed of the bed")->check(kSeed);
      sub.add_option("--threads", o->threads, "OpenMP threads (default 1; 0 = all cores; use 2 only when the cores are free)")
          ->check(kThreads);
      sub.add_flag("--progress", o->progress, "progress bar on stderr even when it is not a terminal");
      sub.add_flag("--no-progress", o->no_progress, "no progress bar");
      sub.add_flag("--print-scenario", o->print_scenario, "print the scenario JSON and exit");
      sub.add_option("--engine", o->engine, "thin (terrafit's DEM) | liggghts (the same scenario as a LIGGGHTS deck, run)")
          ->check(CLI::IsMember({"thin", "liggghts"}))
          ->capture_default_str();
      sub.add_option("--np", o->np, "LIGGGHTS: MPI ranks (1 runs without mpirun)")->check(integer_in(1, 4096));
      sub.add_option("--export", o->export_dir,
                     "LIGGGHTS: write the deck, its meshes and a SLURM job script to this folder and exit (no run)");
      sub.add_option("--run-dir", o->run_dir, "LIGGGHTS: run folder (default beside the curve: <curve>.run)");
      CLI::App* app = &sub;
      return Runner([o, app] { return run_simulate(*o, *app); });
    });

}  // namespace
}  // namespace terrafit::cli
