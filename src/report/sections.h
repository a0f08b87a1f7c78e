// The sections of the comparison report (build_comparison_report, report.cpp), private to the report module.
//
// report.cpp prepares the shared inputs once -- the recordings as Items (ordered, coloured, fitted), the
// media, the area-law fits and the supplied fits matched to curves -- into a SectionContext, then calls one
// function per section in page order. Each section function reads only the context (and what an earlier
// section hands it explicitly, e.g. the verdicts), appends its section to the page and returns its part of
// the JSON sidecar.
//
//   report_items.cpp          Items, the context's preparation and the helpers the sections share
//   sections_conclusions.cpp  the paper's conclusions checked on the data, and the summary section
//   sections_figures.cpp      Figures 7, 8, 9, 14, the residual plots and the curves of the sidecar
//   sections_tables.cpp       Tables 4, 5, 6, model against test, supplied fits, warnings
//   sections_studies.cpp      the pages of the study results given (terrafit study, terrafit bulk-test)
#pragma once

#include <cstddef>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "terrafit/calibration/fit.h"
#include "terrafit/geometry/foot.h"
#include "terrafit/report/html.h"
#include "terrafit/report/report.h"
#include "terrafit/report/svg.h"

namespace terrafit::report::sections {

// One recording as the report sees it.
struct Item {
  std::size_t index = 0;
  const Recording* rec = nullptr;
  Curve c;
  std::string foot_name;               // as in the metadata
  std::optional<geometry::Foot> foot;  // the paper's foot of that shape (if the name is known)
  std::string medium;
  int sand = 0;  // 1..3 for "quartz-sand-N", else 0
  std::string color;
  std::optional<calibration::FitResult> ps, rv;  // pressure-sinkage (Table 4) and revised (Table 6) fits
  std::string ps_error, rv_error;
  std::string label() const { return (foot_name.empty() ? "curve " + std::to_string(index + 1) : foot_name); }
  std::string long_label() const { return label() + ", " + (medium.empty() ? "unknown medium" : medium); }
  bool curved() const { return foot && foot->variable_area(); }
};

// The area law A = a Z^b of each curved foot among the items (Table 5), by foot shape.
struct AreaFits {
  std::map<int, calibration::FitResult> fits;
  std::map<int, std::string> errors;
};

// A supplied fit (index into ReportInput::fits) and the curve of the same foot shape and medium.
using SuppliedMatch = std::pair<std::size_t, const Item*>;

// What every section may read. Built once by build_comparison_report; never changed by a section.
struct SectionContext {
  SectionContext(const ReportInput& in, const ReportOptions& o) : input(in), opt(o) {}
  const ReportInput& input;
  const ReportOptions& opt;
  std::vector<Item> items;              // one per recording, ordered by medium then foot, fitted
  std::vector<std::string> media;       // the items' media, in item order
  AreaFits area;                        // Table 5
  std::vector<SuppliedMatch> supplied;  // usable supplied force / pressure fits matched to items (pointers)
};

// A conclusion of the paper checked on the data (summary section, sidecar "conclusions").
struct Verdict {
  std::string id, statement, verdict, evidence;  // verdict: yes / no / partly / not testable
  bool paper = true;                             // the paper's claim (every listed one is "yes" in the paper)
  nlohmann::json numbers = nlohmann::json::object();
};

// ---- Preparation (report_items.cpp)
// ------------------------------------------------------------------------ The items of the input, validated,
// ordered by medium then foot and coloured (not yet fitted).
std::vector<Item> make_items(const ReportInput& input);
// Sidecar "inputs": one entry per recording, in input order.
nlohmann::json inputs_json(const std::vector<Item>& items);
// The media of the items, each once, in item order.
std::vector<std::string> media_of(const std::vector<Item>& items);
// Each item's pressure-sinkage and revised fit (or the reason it has none).
void fit_items(std::vector<Item>& items, const calibration::ModelOptions& model);
AreaFits fit_area_laws(const std::vector<Item>& items, const calibration::ModelOptions& model);
std::vector<SuppliedMatch> match_supplied_fits(const ReportInput& input, const std::vector<Item>& items);

// ---- Helpers the sections share (report_items.cpp)
// ---------------------------------------------------------
std::string medium_title(const std::string& medium);
// "quartz-sand-2", "quartz sand 2", "sand2" -> 2: the paper's sand of a medium's name (1..3), else 0.
int sand_number(const std::string& medium);
// A panel against depth in mm (from 0), titled, with the given y axis (from 0 if y_from_zero).
svg::Plot depth_plot(const std::string& title, svg::Axis y, bool y_from_zero);
// The band y +/- sd (same length) as a series.
svg::Series sd_band(const std::string& name, const std::vector<double>& x, const std::vector<double>& y,
                    const std::vector<double>& sd, const std::string& color, double opacity = 0.22);
// A fit result's context.foot.shape and context.medium ("" when absent).
std::pair<std::string, std::string> fit_foot_and_medium(const calibration::FitResult& f);
// "supplied <model> (<file name>)": a supplied fit's name in legends, tables and warnings.
std::string supplied_fit_name(const ReportInput& input, std::size_t k);
// Where the k-th supplied fit came from ("" if not known).
std::string supplied_fit_path(const ReportInput& input, std::size_t k);
// A fit's name in legends and model-against-test rows, marked when the fit is not usable.
std::string marked(const calibration::FitResult& f, const std::string& name);
// The fit's prediction at each depth (its own target: force or pressure).
std::vector<double> predict(const calibration::FitResult& f, const std::vector<double>& z);
// The force of a paper-model fit at each depth: force targets as is, pressure targets times the foot's A(z).
std::vector<double> predict_force(const calibration::FitResult& f, const geometry::Foot& foot,
                                  const std::vector<double>& z);
// The paper's own model with its published numbers (Tables 4-6) at each depth; none if the paper has no row
// for this foot and sand.
std::optional<std::vector<double>> paper_force(const Item& it, const std::vector<double>& z);
// values_N / A(Z) at the curve's depths; NaN where A(Z) < min_area_fraction of the full cross-section.
std::vector<double> pressure_of(const Item& it, const std::vector<double>& values_N,
                                double min_area_fraction);
const calibration::Parameter* find_param(const calibration::FitResult& f, const std::string& name);
nlohmann::json param_json(const calibration::FitResult& f, const std::string& name);

// ---- Sections, in page order
// ------------------------------------------------------------------------------- sections_conclusions.cpp
std::vector<Verdict> check_conclusions(const SectionContext& ctx);
// The summary section (the verdicts; a note when the data are reconstructed); returns sidecar "conclusions".
nlohmann::json summary_section(html::Page& page, const SectionContext& ctx,
                               const std::vector<Verdict>& verdicts);
// sections_figures.cpp
void figure_7_section(html::Page& page, const SectionContext& ctx);
void figure_8_section(html::Page& page, const SectionContext& ctx);
void figure_9_section(html::Page& page, const SectionContext& ctx);  // only if a foot has two media
nlohmann::json curves_json(const SectionContext& ctx);               // sidecar "curves" (no section)
nlohmann::json figure_14_section(html::Page& page, const SectionContext& ctx);
nlohmann::json residuals_section(html::Page& page, const SectionContext& ctx);
// sections_tables.cpp
nlohmann::json table_4_section(html::Page& page, const SectionContext& ctx);
nlohmann::json table_5_section(html::Page& page, const SectionContext& ctx);
nlohmann::json table_6_section(html::Page& page, const SectionContext& ctx);
nlohmann::json model_vs_test_section(html::Page& page, const SectionContext& ctx);
nlohmann::json supplied_fits_section(html::Page& page, const SectionContext& ctx);  // only with supplied fits
std::vector<std::string> warnings_section(html::Page& page, const SectionContext& ctx);  // only if any
// sections_studies.cpp: one page per study file (ReportInput::studies); returns sidecar "studies".
nlohmann::json study_sections(html::Page& page, const SectionContext& ctx);

}  // namespace terrafit::report::sections
