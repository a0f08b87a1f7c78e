// Comparison reports: the seed paper's figures and tables for any set of force-depth recordings (and fit
// results), as one self-contained HTML page plus a JSON sidecar holding every number shown.
//
//   terrafit::report::ReportInput in;
//   in.curves = terrafit::report::load_curve_dir(terrafit::report::default_data_dir());
//   terrafit::report::Report r = terrafit::report::build_comparison_report(in, {});
//   r.add_section(my_section, my_json);          // e.g. the diagnosis module's verdicts
//   r.write("report.html", "report.json");        // atomic writes
//
// What the comparison report contains (docs/report.md): the analogues of Han et al. (2020) Figure 7
// (force-depth, mean +/- SD band, one panel per medium), Figure 8 (pressure-depth), Figure 14 (revised model
// against the test for the curved feet, with the model's 95 % confidence band and the paper's own model),
// residual plots, Tables 4/5/6 with R^2 and 95 % confidence intervals beside the paper's values
// (terrafit/models/han2020.h), a model-vs-test table (RMSE, maximum error, bias by depth band), and the
// paper's conclusions, each checked on the data (yes / no / not testable, with the numbers behind the
// answer), and one page per study result given (terrafit/report/study.h).
#pragma once

#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "terrafit/calibration/fit.h"
#include "terrafit/io/curve.h"
#include "terrafit/report/html.h"
#include "terrafit/report/metrics.h"
#include "terrafit/report/study.h"

namespace terrafit::report {

// A page and its sidecar. Sections added by other modules go to both.
struct Report {
  html::Page page;
  nlohmann::json json = nlohmann::json::object();

  // Appends a section to the page and its data to json["extra_sections"] as {"id", "title", "data"}.
  // This is how other modules (e.g. diagnosis verdicts) extend a report.
  html::Section& add_section(html::Section section, nlohmann::json data = nlohmann::json::object());
  // Writes the HTML (and the JSON if json_path is not empty) atomically (terrafit::io::write_file_atomic).
  void write(const std::string& html_path, const std::string& json_path = {}) const;
};

struct ReportOptions {
  std::string title = "terrafit comparison report";
  // Depth bands of the model-vs-test table [m] (0-10, 10-20, 20-35 mm, > 35 mm by default).
  std::vector<double> depth_band_edges_m = {0.0, 0.010, 0.020, 0.035,
                                            std::numeric_limits<double>::infinity()};
  // Conclusion 5 ("the revised model follows the curved feet closely up to 35 mm") holds for a curve when the
  // revised model's NRMSE (RMSE / peak test force) over Z <= Z_t is at most this [-].
  double close_follow_nrmse = 0.05;
  // Pressure F / A(Z) is plotted only where A(Z) is at least this share of the foot's full cross-section:
  // the ratio of two near-zero numbers at the first contact of a curved foot is noise [-].
  double min_area_fraction_for_pressure = 0.05;
  // Number of depths at which fitted models are drawn.
  int model_points = 161;
  // Options of the fits the report makes (pressure-sinkage, revised model, area law).
  calibration::ModelOptions model;
  bool IsValid(std::string* error) const;
};

struct ReportInput {
  // Recordings; each one's combined curve (mean +/- SD) is used. meta.foot names the foot (the paper's foot
  // of that shape) and meta.medium the sand; recordings without a foot are plotted but not fitted.
  std::vector<Recording> curves;
  // Fit results (FitResult::to_json documents, e.g. from `terrafit fit --json`) to tabulate and to compare
  // against the curve of the same foot and medium, if any.
  std::vector<calibration::FitResult> fits;
  std::vector<std::string> fit_paths;  // where each fit came from (same order; may be empty)
  std::string source;                  // one line on where the data came from (shown under the title)
  // Study results (read_study_document): one page each, beside the paper's claim, and the evidence of the
  // conclusions force-depth curves cannot test (finer-sand-denser from bulk tests of several sands,
  // shape-and-compaction from a shape and a compaction study). Empty: the report is what it is without them.
  std::vector<StudyDocument> studies;
};

// Builds the comparison report. Throws InputError for invalid options or if there is nothing to report on;
// a fit that fails is reported as such in the page (and the sidecar), not thrown.
Report build_comparison_report(const ReportInput& input, const ReportOptions& options = {});

// `terrafit compare`: curve A (candidate: simulation or model) against curve B (reference: test) — overlay,
// difference, ratio, and the metrics of metrics.h.
Report build_curve_comparison_report(const Recording& a, const Recording& b,
                                     const CompareOptions& options = {},
                                     const std::string& title = "terrafit curve comparison");

// A report section from a mismatch-diagnosis JSON document (diagnosis::to_json, as `terrafit diagnose --json`
// writes it): the verdict sentence, effect(s) with parameters and CIs, ambiguity and the measurement that
// would settle it, RMSE before/after, the located mismatch intervals and the ranked candidates. Only the JSON
// is read (the report module does not depend on the diagnosis module). `name` titles the section (e.g. the
// file). Accepts one document, or an object holding it under "diagnosis". Throws InputError without a
// "verdict" object carrying "text".
html::Section diagnosis_section(const nlohmann::json& doc, const std::string& name);

// The folder of the bundled reconstructed Han et al. (2020) curves (compile-time TERRAFIT_DATA_DIR, i.e.
// <source>/test_data/han2020).
std::string default_data_dir();
// Reads every *.csv of a folder (sorted by name). Missing foot/medium metadata are taken from a file name of
// the form <foot>_<medium>.csv. Throws InputError if the folder has no CSV file.
std::vector<Recording> load_curve_dir(const std::string& dir);

}  // namespace terrafit::report
