// `terrafit report [CURVES.csv... FITS.json...] --out REPORT.html [--json REPORT.json]`: the comparison
// report (Han et al. 2020 Figures 7, 8, 14, residuals, Tables 4-6, model-vs-test metrics, the paper's
// conclusions checked on the data; with --study, one page per study result) as one self-contained HTML file
// plus a JSON sidecar. With no input it
// reports on the bundled reconstructed curves (test_data/han2020, or --data DIR). See docs/report.md.
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "command.h"
#include "read_flags.h"
#include "terrafit/error.h"
#include "terrafit/io/csv.h"
#include "terrafit/io/json_input.h"
#include "terrafit/io/output_set.h"
#include "terrafit/report/report.h"

namespace terrafit::cli {
namespace {

struct ReportCliOptions {
  std::vector<std::string> inputs;
  std::string out;
  std::string json;
  std::string data;
  std::string title;
  std::vector<std::string> diagnoses;
  std::vector<std::string> studies;
  bool zt_auto = false;
  std::string weights = "none";
  double close_follow_nrmse = report::ReportOptions{}.close_follow_nrmse;
  io::ReadOptions read;
};

std::string lower_ext(const std::string& path) {
  std::string e = std::filesystem::path(path).extension().string();
  for (char& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

// A fit file holds one FitResult document, an array of them, or an object with a "fits" array.
void read_fits(const std::string& path, report::ReportInput& in) {
  const nlohmann::json j = io::read_json_file(path);
  std::vector<nlohmann::json> docs;
  if (j.is_array()) {
    for (const auto& d : j) docs.push_back(d);
  } else if (j.is_object() && j.contains("fits") && j["fits"].is_array()) {
    for (const auto& d : j["fits"]) docs.push_back(d);
  } else {
    docs.push_back(j);
  }
  for (std::size_t k = 0; k < docs.size(); ++k) {
    try {
      in.fits.push_back(calibration::FitResult::from_json(docs[k]));
    } catch (const InputError& e) {
      throw InputError(path + (docs.size() > 1 ? " (fit " + std::to_string(k + 1) + ")" : "") +
                       ": expected a fit result written by `terrafit fit --json`: " + e.what());
    }
    in.fit_paths.push_back(path);
  }
}

int run_report(const ReportCliOptions& o) {
  report::ReportInput in;
  report::ReportOptions opt;
  if (!o.title.empty()) opt.title = o.title;
  opt.close_follow_nrmse = o.close_follow_nrmse;
  if (o.zt_auto) opt.model.zt_mode = calibration::ZtMode::kAuto;
  opt.model.fit.weights = calibration::weight_kind_from_string(o.weights);
  std::string why;
  if (!opt.IsValid(&why)) throw InputError("report: " + why);
  io::OutputSet outputs;  // checked now, written together at the end (docs/robustness.md)
  outputs.add_file(o.out, "--out");
  outputs.add_file(o.json, "--json");
  if (o.inputs.empty()) {
    const std::string dir = o.data.empty() ? report::default_data_dir() : o.data;
    in.curves = report::load_curve_dir(dir);
    in.source = "Curves: " + std::to_string(in.curves.size()) + " files in " + dir;
    if (o.title.empty()) opt.title = "terrafit comparison report: Han et al. (2020) feet in quartz sand";
  } else {
    if (!o.data.empty()) throw InputError("report: give either input files or --data DIR, not both");
    for (const std::string& p : o.inputs) {
      const std::string e = lower_ext(p);
      if (e == ".json")
        read_fits(p, in);
      else if (e == ".csv" || e == ".txt")
        in.curves.push_back(io::read_curve_csv(p, o.read));
      else
        throw InputError(p + ": expected a curve (.csv) or a fit result (.json), found extension '" + e +
                         "'");
    }
    in.source = std::to_string(in.curves.size()) + " curve file(s), " + std::to_string(in.fits.size()) +
                " fit result(s)";
  }
  // Read the diagnosis and study documents before building anything, so a bad one fails fast and writes
  // nothing.
  std::vector<std::pair<std::string, nlohmann::json>> diags;
  for (const std::string& p : o.diagnoses) diags.emplace_back(p, io::read_json_file(p));
  for (const std::string& p : o.studies) in.studies.push_back(report::read_study_document(p));
  report::Report r = report::build_comparison_report(in, opt);
  for (const auto& [p, j] : diags)
    r.add_section(report::diagnosis_section(j, std::filesystem::path(p).filename().string()), j);
  outputs.stage(o.out, r.page.render());
  if (!o.json.empty()) outputs.stage(o.json, json_text(r.json));
  outputs.commit();
  std::cout << "report: " << std::filesystem::absolute(o.out).string() << "\n";
  if (!o.json.empty()) std::cout << "data:   " << std::filesystem::absolute(o.json).string() << "\n";
  for (const auto& c : r.json["conclusions"])
    std::cout << "  [" << c["verdict"].get<std::string>() << "] " << c["statement"].get<std::string>()
              << "\n";
  return kExitOk;
}

const bool registered = register_command(
    "report", "Comparison report (paper figures 7/8/14, tables 4-6, model vs test) as self-contained HTML",
    [](CLI::App& sub) {
      auto o = std::make_shared<ReportCliOptions>();
      sub.add_option("inputs", o->inputs,
                     "curve CSV files and fit-result JSON files (none: the bundled data)");
      sub.add_option("--out,-o", o->out, "HTML file to write")->required();
      sub.add_option("--json", o->json, "JSON sidecar with every number of the report");
      add_read_flags(sub, o->read);
      sub.add_option("--data", o->data, "folder of curve CSVs to report on when no input is given");
      sub.add_option("--title", o->title, "page title");
      sub.add_option("--diagnosis", o->diagnoses,
                     "diagnosis JSON (terrafit diagnose --json) to append as a section")
          ->expected(1)
          ->take_all();
      sub.add_option("--study", o->studies,
                     "study result to add as a page: DIR/study.json (terrafit study) or bulk_test.json "
                     "(terrafit bulk-test); repeatable")
          ->expected(1)
          ->take_all();
      sub.add_flag("--zt-auto", o->zt_auto,
                   "revised model: fit the breakpoint Z_t (default: the foot thickness)");
      sub.add_option("--weights", o->weights, "fit weights: none | sd (1/SD^2 of the mean curve)")
          ->capture_default_str();
      sub.add_option("--close-follow-nrmse", o->close_follow_nrmse,
                     "NRMSE up to Z_t at or below which the revised model 'follows the test closely' [-]")
          ->capture_default_str()
          ->check(kPositive);
      return Runner([o] { return run_report(*o); });
    });

}  // namespace
}  // namespace terrafit::cli
