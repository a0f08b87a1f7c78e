// `terrafit diagnose`: locate where a recording differs from a simulation, name the physical effect left out,
// fit it and show the improvement (docs/diagnosis.md). Exit 0 with a verdict (including `none`), 2 on bad input.
#include <iostream>
#include <memory>

#include "command.h"
#include "read_flags.h"
#include "terrafit/diagnosis/paper_case.h"
#include "terrafit/diagnosis/confirm.h"
#include "terrafit/diagnosis/diagnosis.h"
#include "terrafit/diagnosis/joint.h"
#include "terrafit/error.h"
#include "terrafit/io/csv.h"
#include "terrafit/io/output_set.h"

namespace terrafit::cli {
namespace {

struct DiagnoseCli {
  std::string sim, real, json, report;
  FootFlags foot;
  std::string pairs;  // PAIRS.json: several conditions diagnosed jointly
  double speed = -1, bed_depth = -1, container_width = -1, bed_density = -1;  // < 0 = not given
  bool quiet = false;
  bool ignore_metadata = false;
  bool confirm = false;
  int confirm_runs = 6;
  std::string confirm_effect;
  int confirm_replicates = 3;
  bool paper_case = false;
  bool joint = false;  // with --paper-case: the paper's 12 curves jointly
  std::string data_dir = "test_data";
  std::string scenario;  // "" = SIM's path with .csv -> .scenario.json
  int dem_threads = 1;
  io::ReadOptions read;
};

diagnosis::DiagnoseOptions options_of(const DiagnoseCli& o) {
  diagnosis::DiagnoseOptions opt;
  if (o.speed >= 0) opt.speed_m_per_s = o.speed;
  if (o.bed_depth >= 0) opt.bed_depth_m = o.bed_depth;
  if (o.container_width >= 0) opt.container_width_m = o.container_width;
  if (o.bed_density >= 0) opt.bulk_density_kg_m3 = o.bed_density;
  opt.use_curve_metadata = !o.ignore_metadata;
  std::string err;
  if (!opt.IsValid(&err)) throw InputError("diagnose: " + err);
  return opt;
}

// --pairs: every condition of PAIRS.json diagnosed jointly (joint.h).
int run_joint(const DiagnoseCli& o) {
  if (o.joint && (!o.paper_case || !o.pairs.empty()))
    throw InputError("diagnose --joint: goes with --paper-case (the paper's 12 curves); use --pairs for your own");
  if (!o.sim.empty() || !o.real.empty() || (o.paper_case && !o.joint) || o.confirm || o.foot.named() ||
      o.foot.dimensioned() || o.foot.scale() > 0)
    throw InputError(
        "diagnose --pairs: the pairs file gives the curves and feet; --sim, --real, --paper-case, the foot "
        "options (--foot, --foot-scale, dimensions) and --confirm do not combine with it");
  const diagnosis::DiagnoseOptions opt = options_of(o);
  io::OutputSet outputs;
  outputs.add_file(o.json, "--json");
  outputs.add_file(o.report, "--report");
  const diagnosis::JointDiagnosis d = diagnosis::diagnose_joint(
      o.joint ? diagnosis::paper_joint_entries(o.data_dir, o.read) : diagnosis::read_joint_pairs(o.pairs, o.read), opt);
  if (!o.json.empty()) outputs.stage(o.json, cli::json_text(diagnosis::to_json(d)));
  if (!o.report.empty())
    outputs.stage(o.report, diagnosis::render_html(d, "Joint mismatch diagnosis: " +
                                                          (o.joint ? std::string("the paper's 12 curves") : o.pairs)));
  outputs.commit();
  if (!o.quiet) std::cout << diagnosis::summary_text(d);
  return kExitOk;
}

int run(const DiagnoseCli& o) {
  if (!o.pairs.empty() || o.joint) return run_joint(o);
  const diagnosis::DiagnoseOptions opt = options_of(o);
  io::OutputSet outputs;  // checked now, written together at the end (docs/robustness.md)
  outputs.add_file(o.json, "--json");
  outputs.add_file(o.report, "--report");
  Recording sim, real;
  o.foot.check();
  if (o.paper_case) {
    // The paper's own case: the constant-area B-G model (Table 4) against the bundled curved-foot curve.
    if (o.foot.dimensioned() || !o.foot.foot_json.empty() || o.foot.scale() > 0)
      throw InputError("diagnose --paper-case: the paper's case is the paper's full-size feet: give --foot NAME only");
    const geometry::FootShape shape = geometry::foot_shape_from_string(o.foot.foot.empty() ? "hemispherical" : o.foot.foot);
    sim.path = "constant-area model (Han et al. 2020 Table 4, sand 2)";
    sim.combined = diagnosis::paper_constant_area_curve(shape, 2);
    sim.replicates = {sim.combined};
    const std::string rp = o.real.empty() ? o.data_dir + "/han2020/" + std::string(geometry::to_string(shape)) +
                                                "_quartz-sand-2.csv"
                                          : o.real;
    real = io::read_curve_csv(rp, o.read);
  } else {
    if (o.sim.empty() || o.real.empty()) throw InputError("diagnose: expected --sim and --real (or --paper-case)");
    sim = io::read_curve_csv(o.sim, o.read);
    real = io::read_curve_csv(o.real, o.read);
  }
  // REAL's metadata wins over SIM's: the foot and its scale are facts of the test.
  const double meta_scale = geometry::foot_scale_from_metadata(
      real.combined.meta, geometry::foot_scale_from_metadata(sim.combined.meta, 1.0, o.sim), o.real);
  geometry::Foot foot;
  if (o.paper_case) {
    foot = geometry::Foot::paper(o.foot.foot.empty() ? "hemispherical" : o.foot.foot);
  } else if (o.foot.named()) {
    foot = *o.foot.from_options(meta_scale);
  } else {
    auto names_foot = [](const CurveMetadata& m) { return !m.foot.empty() || m.extra.count("foot_json"); };
    const CurveMetadata* m = nullptr;
    std::string src;
    if (names_foot(real.combined.meta)) m = &real.combined.meta, src = o.real;
    else if (names_foot(sim.combined.meta)) m = &sim.combined.meta, src = o.sim;
    else if (!real.replicates.empty() && names_foot(real.replicates.front().meta)) m = &real.replicates.front().meta, src = o.real;
    if (!m) throw InputError("diagnose: expected --foot (the curves carry no '# foot' metadata)");
    foot = o.foot.for_curve(*m, src, meta_scale);
  }
  const diagnosis::Diagnosis d =
      diagnosis::diagnose(sim.combined, real.combined, foot, opt, diagnosis::ReplicateCurves{sim.replicates, real.replicates, diagnosis::rig_evidence(sim), diagnosis::rig_evidence(real)});
  // Render everything first, then write: no partial output when something fails.
  std::string json_text, html_text;
  nlohmann::json j = diagnosis::to_json(d);
  std::string confirm_note;
  if (o.confirm) {
    diagnosis::ConfirmOptions co;
    co.scenario_path = o.scenario;
    if (co.scenario_path.empty() && o.paper_case)
      throw InputError("--confirm: the paper case has no DEM scenario");
    if (co.scenario_path.empty()) {
      co.scenario_path = o.sim;
      const auto dot = co.scenario_path.rfind(".csv");
      if (dot != std::string::npos) co.scenario_path.erase(dot);
      co.scenario_path += ".scenario.json";
    }
    co.threads = o.dem_threads;
    co.max_runs = o.confirm_runs;
    co.effect = o.confirm_effect;
    co.replicates = o.confirm_replicates;
    const diagnosis::ConfirmResult cr = diagnosis::confirm_in_dem(d, real.combined, co);
    j["confirm"] = cr.to_json();
    confirm_note = "confirm: " + cr.note + "\n";
  }
  if (!o.json.empty()) json_text = cli::json_text(j);
  if (!o.report.empty())
    html_text = diagnosis::render_html(d, "Mismatch diagnosis: " + (o.paper_case ? real.path : o.real) + " vs " +
                                              (o.paper_case ? sim.path : o.sim));
  if (!o.json.empty()) outputs.stage(o.json, json_text);
  if (!o.report.empty()) outputs.stage(o.report, html_text);
  outputs.commit();
  if (!o.quiet) std::cout << diagnosis::summary_text(d) << confirm_note;
  return kExitOk;
}

const bool registered = register_command(
    "diagnose", "Locate and explain the mismatch between a simulated and a recorded force-depth curve",
    [](CLI::App& sub) {
      auto o = std::make_shared<DiagnoseCli>();
      sub.add_option("--sim", o->sim, "simulated curve CSV (SIM)");
      sub.add_option("--real", o->real, "recorded curve CSV (REAL)");
      sub.add_option("--pairs", o->pairs, "PAIRS.json: several test conditions (SIM/REAL pairs) diagnosed jointly (docs/data-format.md)");
      add_read_flags(sub, o->read);
      add_foot_flags(sub, o->foot,
                     {.foot_default = "default: the curves' # foot",
                      .scale_default = "default: the curves' # foot_scale, else 1",
                      .scale_alias = false,
                      .shape_only = false});
      sub.add_flag("--paper-case", o->paper_case,
                   "the paper's case: SIM = constant-area model (Table 4), REAL = test_data/han2020/<foot>_quartz-sand-2.csv");
      sub.add_flag("--joint", o->joint, "with --paper-case: the paper's 12 curves (4 feet x 3 sands) diagnosed jointly");
      sub.add_option("--data-dir", o->data_dir, "bundled data folder for --paper-case")->capture_default_str();
      sub.add_option("--speed", o->speed, "REAL's intrusion speed [m/s] (plausibility of inertia; default: REAL's # speed_m_per_s)")->check(kPositive);
      sub.add_option("--bed-depth", o->bed_depth, "REAL's bed depth, surface to floor [m] (plausibility of floor; default: REAL's # bed_depth_m)")->check(kPositive);
      sub.add_option("--container-width", o->container_width, "REAL's container inner width [m] (plausibility of wall; default: REAL's # container_width_m)")->check(kPositive);
      sub.add_option("--bed-density", o->bed_density, "REAL's bed dry bulk density [kg/m^3] (plausibility of compaction, rho of inertia; default: REAL's # bulk_density_kg_m3)")->check(kPositive);
      sub.add_flag("--ignore-metadata", o->ignore_metadata,
                   "ignore the curves' speed, bed depth, container width and bulk density metadata (SIM's conditions are then unknown)");
      sub.add_option("--json", o->json, "write the diagnosis as JSON here");
      sub.add_option("--report", o->report, "write the HTML report here");
      sub.add_flag("--quiet", o->quiet, "print nothing on success");
      sub.add_flag("--confirm", o->confirm, "re-simulate the verdict's physics in the DEM (DEM-made SIM with its scenario JSON; slow)");
      sub.add_option("--scenario", o->scenario, "SIM's scenario JSON for --confirm (default: SIM.scenario.json)");
      sub.add_option("--confirm-effect", o->confirm_effect,
                     "the effect --confirm re-simulates (default: the verdict's; e.g. a look-alike it is ambiguous with)");
      sub.add_option("--confirm-runs", o->confirm_runs,
                     "DEM settings --confirm runs at most: the ladder, then the calibration search")
          ->capture_default_str()
          ->check(CLI::Range(1, 10));
      sub.add_option("--confirm-replicates", o->confirm_replicates,
                     "bed seeds per --confirm setting at most (SIM's replicate seeds)")
          ->capture_default_str()
          ->check(CLI::Range(1, 10));
      sub.add_option("--dem-threads", o->dem_threads, "OpenMP threads of the --confirm DEM runs")
          ->capture_default_str()
          ->check(kThreads);
      return Runner([o] { return run(*o); });
    });

}  // namespace
}  // namespace terrafit::cli
