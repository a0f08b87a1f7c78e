// The comparison report: Han et al. (2020) Figures 7, 8, 14, residuals, Tables 4-6, model-vs-test metrics and
// the paper's conclusions checked on the data (see include/terrafit/report/report.h, docs/report.md). The
// sections themselves are in sections_*.cpp (sections.h).
#include "terrafit/report/report.h"

#include <algorithm>
#include <filesystem>

#include "internal.h"
#include "sections.h"
#include "terrafit/error.h"
#include "terrafit/io/csv.h"

#ifndef TERRAFIT_DATA_DIR
#define TERRAFIT_DATA_DIR "test_data/han2020"
#endif

namespace terrafit::report {

bool ReportOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  CompareOptions co;
  co.depth_band_edges_m = depth_band_edges_m;
  std::string why;
  if (!co.IsValid(&why)) return fail(why);
  if (!(close_follow_nrmse > 0.0 && close_follow_nrmse < 1.0))
    return fail("close_follow_nrmse must be in (0, 1)");
  if (!(min_area_fraction_for_pressure >= 0.0 && min_area_fraction_for_pressure < 1.0))
    return fail("min_area_fraction_for_pressure must be in [0, 1)");
  if (model_points < 10 || model_points > 10000) return fail("model_points must be in 10..10000");
  if (!model.fit.IsValid(&why)) return fail("model.fit: " + why);
  return true;
}

std::string default_data_dir() { return TERRAFIT_DATA_DIR; }

std::vector<Recording> load_curve_dir(const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw InputError(dir + ": not a folder (expected a folder of curve CSV files)");
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.is_regular_file() && e.path().extension() == ".csv") files.push_back(e.path());
  if (ec) throw InputError(dir + ": cannot list the folder: " + ec.message());
  if (files.empty()) throw InputError(dir + ": no *.csv curve file in the folder");
  std::sort(files.begin(), files.end());
  std::vector<Recording> out;
  for (const auto& f : files) {
    Recording r = io::read_curve_csv(f.string());
    const std::string stem = f.stem().string();
    const auto us = stem.find('_');
    if (us != std::string::npos) {
      if (r.combined.meta.foot.empty()) r.combined.meta.foot = stem.substr(0, us);
      if (r.combined.meta.medium.empty()) r.combined.meta.medium = stem.substr(us + 1);
    }
    out.push_back(std::move(r));
  }
  return out;
}

namespace {

// The report before its sections: the page's title and subtitle, and the sidecar's schema, title, source,
// inputs, conventions and options.
Report report_head(const sections::SectionContext& ctx) {
  const ReportInput& input = ctx.input;
  const ReportOptions& opt = ctx.opt;
  Report report;
  html::Page& page = report.page;
  page.title = opt.title;
  page.subtitle = input.source.empty() ? std::to_string(ctx.items.size()) + " curve(s), " +
                                             std::to_string(input.fits.size()) + " fit result(s)"
                                       : input.source;
  nlohmann::json& J = report.json;
  J["schema"] = "terrafit-report/1";
  J["title"] = opt.title;
  J["source"] = input.source;
  J["inputs"] = sections::inputs_json(ctx.items);
  J["conventions"] = {
      {"units", "SI in this file: depth [m], force [N], pressure [Pa], area [m^2], K [Pa m^-n]"},
      {"error", "model - test (positive bias = model over-predicts)"},
      {"residual", "test - model (FitResult convention)"},
      {"nrmse", "RMSE / max |test| over the same points"},
      {"ci", "95 % confidence interval: value +/- t(0.975, dof) * stderr"}};
  J["options"] = {{"depth_band_edges_m", detail::vec_json(opt.depth_band_edges_m)},
                  {"close_follow_nrmse", opt.close_follow_nrmse},
                  {"min_area_fraction_for_pressure", opt.min_area_fraction_for_pressure},
                  {"model_points", opt.model_points}};
  return report;
}

}  // namespace

Report build_comparison_report(const ReportInput& input, const ReportOptions& opt) {
  std::string why;
  if (!opt.IsValid(&why)) throw InputError("report options: " + why);
  if (input.curves.empty() && input.fits.empty())
    throw InputError("report: no curves and no fits to report on");

  // The shared inputs of every section: the recordings (ordered by medium then foot, fitted), their media,
  // the area laws of the curved feet and the supplied fits matched to curves.
  sections::SectionContext ctx{input, opt};
  ctx.items = sections::make_items(input);
  ctx.media = sections::media_of(ctx.items);
  sections::fit_items(ctx.items, opt.model);
  ctx.area = sections::fit_area_laws(ctx.items, opt.model);
  ctx.supplied = sections::match_supplied_fits(input, ctx.items);

  Report report = report_head(ctx);
  html::Page& page = report.page;
  nlohmann::json& J = report.json;
  // The sections in page order; each returns its part of the sidecar.
  J["conclusions"] = sections::summary_section(page, ctx, sections::check_conclusions(ctx));
  sections::figure_7_section(page, ctx);
  sections::figure_8_section(page, ctx);
  sections::figure_9_section(page, ctx);
  J["curves"] = sections::curves_json(ctx);
  J["figure_14"] = sections::figure_14_section(page, ctx);
  J["residuals"] = sections::residuals_section(page, ctx);
  J["table_4"] = sections::table_4_section(page, ctx);
  J["table_5"] = sections::table_5_section(page, ctx);
  J["table_6"] = sections::table_6_section(page, ctx);
  J["model_vs_test"] = sections::model_vs_test_section(page, ctx);
  if (!input.fits.empty()) J["supplied_fits"] = sections::supplied_fits_section(page, ctx);
  if (!input.studies.empty()) J["studies"] = sections::study_sections(page, ctx);
  J["warnings"] = sections::warnings_section(page, ctx);
  return report;
}

}  // namespace terrafit::report
