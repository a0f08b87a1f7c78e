// `terrafit compare`: two curves, overlay / difference / ratio and metrics (see report.h).
#include <cmath>
#include <filesystem>

#include "internal.h"
#include "terrafit/error.h"
#include "terrafit/io/csv.h"
#include "terrafit/io/number_format.h"
#include "terrafit/report/report.h"
#include "terrafit/report/svg.h"

namespace terrafit::report {

using detail::num_cell;
using detail::num_json;
using detail::scaled;
using detail::vec_json;
using nlohmann::json;

html::Section& Report::add_section(html::Section section, nlohmann::json data) {
  nlohmann::json& sidecar = this->json;
  if (!sidecar.contains("extra_sections")) sidecar["extra_sections"] = nlohmann::json::array();
  sidecar["extra_sections"].push_back(
      {{"id", section.id}, {"title", section.title}, {"data", std::move(data)}});
  page.sections.push_back(std::move(section));
  return page.sections.back();
}

void Report::write(const std::string& html_path, const std::string& json_path) const {
  if (html_path.empty()) throw InputError("report: no output path given for the HTML page");
  // Render both first, so that a failure leaves neither file half-made.
  const std::string page_text = page.render();
  const std::string json_text = json_path.empty() ? std::string() : this->json.dump(2) + "\n";
  io::write_file_atomic(html_path, page_text);
  if (!json_path.empty()) io::write_file_atomic(json_path, json_text);
}

namespace {

std::string curve_name(const Recording& r, const char* fallback) {
  const Curve& c = r.combined;
  std::string name;
  if (!c.meta.foot.empty()) name = c.meta.foot;
  if (!c.meta.medium.empty()) name += (name.empty() ? "" : ", ") + c.meta.medium;
  if (!c.meta.source.empty()) name += (name.empty() ? "" : ", ") + c.meta.source;
  const std::string file = r.path.empty() ? std::string() : std::filesystem::path(r.path).filename().string();
  if (!file.empty()) name = file + (name.empty() ? "" : " (" + name + ")");
  return name.empty() ? fallback : name;
}

}  // namespace

Report build_curve_comparison_report(const Recording& ra, const Recording& rb, const CompareOptions& options,
                                     const std::string& title) {
  const Curve& a = ra.combined;
  const Curve& b = rb.combined;
  const CurveComparison c = compare_curves(a, b, options);
  const std::string name_a = curve_name(ra, "curve A"), name_b = curve_name(rb, "curve B");
  const std::string col_a = svg::palette_color(1), col_b = svg::palette_color(0);

  Report r;
  r.page.title = title;
  r.page.subtitle = "A (candidate) = " + name_a + "; B (reference) = " + name_b +
                    ". Difference = A - B; ratio = A / B; metrics treat A as the prediction of B.";

  const std::vector<double> zmm = scaled(c.depth_m, 1e3);
  svg::Figure fig;
  fig.columns = 3;
  fig.share_y = false;
  {
    svg::Plot p;
    p.title = "Overlay";
    p.x = {"Depth", "mm"};
    p.y = {"Force", "N"};
    p.y.include_zero = true;
    p.x.include_zero = true;
    if (a.has_sd() && a.sd_N.size() == a.size()) {
      std::vector<double> lo, hi;
      for (std::size_t i = 0; i < a.size(); ++i) {
        lo.push_back(a.force_N[i] - a.sd_N[i]);
        hi.push_back(a.force_N[i] + a.sd_N[i]);
      }
      p.series.push_back(svg::Series::band("A", scaled(a.depth_m, 1e3), lo, hi, col_a));
    }
    if (b.has_sd() && b.sd_N.size() == b.size()) {
      std::vector<double> lo, hi;
      for (std::size_t i = 0; i < b.size(); ++i) {
        lo.push_back(b.force_N[i] - b.sd_N[i]);
        hi.push_back(b.force_N[i] + b.sd_N[i]);
      }
      p.series.push_back(svg::Series::band("B", scaled(b.depth_m, 1e3), lo, hi, col_b));
    }
    p.series.push_back(svg::Series::line("A", scaled(a.depth_m, 1e3), a.force_N, col_a));
    p.series.push_back(svg::Series::line("B", scaled(b.depth_m, 1e3), b.force_N, col_b, true));
    p.legend = svg::LegendPosition::kTopLeft;
    fig.panels.push_back(p);
  }
  {
    svg::Plot p;
    p.title = "Difference A - B";
    p.x = {"Depth", "mm"};
    p.y = {"A - B", "N"};
    p.x.include_zero = true;
    if (!c.b_sd_N.empty())
      p.series.push_back(svg::Series::band("+/- SD of B", zmm, scaled(c.b_sd_N, -1.0), c.b_sd_N, "#888888"));
    p.series.push_back(svg::Series::line("A - B", zmm, c.difference_N, col_a));
    p.lines.push_back({true, 0.0, "", "#333333"});
    fig.panels.push_back(p);
  }
  {
    svg::Plot p;
    p.title = "Ratio A / B";
    p.x = {"Depth", "mm"};
    p.y = {"A / B", ""};
    p.x.include_zero = true;
    p.series.push_back(svg::Series::line("A / B", zmm, c.ratio, col_a));
    p.lines.push_back({true, 1.0, "1", "#333333"});
    fig.panels.push_back(p);
  }
  html::Section& s = r.page.add_section("compare", "Overlay, difference and ratio");
  s.figure(
      svg::render(fig),
      "Left: both curves (band = +/- 1 SD where the file has replicates or an SD column). Middle: A - B on "
      "B's depths, grey band = B's SD (A inside it is within the test scatter). Right: A / B where |B| >= " +
          io::number::readable(options.ratio_floor_N, 3) + " N.");

  html::Table t;
  t.caption = "Metrics of A against B (error = A - B)";
  t.header = {"Depth band",    "points",   "RMSE [N]",  "max |A-B| [N]",
              "at depth [mm]", "bias [N]", "NRMSE [-]", "R^2 [-]"};
  auto row = [&](const std::string& label, const ErrorMetrics& m) {
    t.rows.push_back({html::text_cell(label), detail::int_cell(m.n), num_cell(m.rmse),
                      num_cell(m.max_abs_error), num_cell(m.x_at_max_error * 1e3), num_cell(m.bias),
                      num_cell(m.nrmse, 3), num_cell(m.r2)});
  };
  row("all (" + io::number::readable(c.overlap_low_m * 1e3, 3) + "-" +
          io::number::readable(c.overlap_high_m * 1e3, 3) + " mm)",
      c.metrics);
  for (const auto& band : c.bands) row(detail::band_label(band.low_m, band.high_m), band.metrics);
  t.note = "NRMSE = RMSE / max |B|. R^2 = 1 - sum (A-B)^2 / sum (B - mean B)^2. Median A/B = " +
           io::number::readable(c.median_ratio, 4) +
           (std::isfinite(c.within_sd_fraction)
                ? ". Share of depths with |A - B| <= SD of B: " +
                      io::number::readable(100.0 * c.within_sd_fraction, 3) + " %."
                : ". B has no SD, so the share within the test scatter is not computed.");
  r.page.add_section("metrics", "Metrics").table(t);

  r.json = {{"schema", "terrafit-compare/1"},
            {"title", title},
            {"a", {{"name", name_a}, {"path", ra.path}, {"n_replicates", a.n_replicates}}},
            {"b", {{"name", name_b}, {"path", rb.path}, {"n_replicates", b.n_replicates}}},
            {"convention", "difference = A - B, ratio = A / B, error = A - B (A is the prediction of B)"},
            {"overlap_m", {num_json(c.overlap_low_m), num_json(c.overlap_high_m)}},
            {"depth_m", vec_json(c.depth_m)},
            {"a_N", vec_json(c.a_N)},
            {"b_N", vec_json(c.b_N)},
            {"b_sd_N", vec_json(c.b_sd_N)},
            {"difference_N", vec_json(c.difference_N)},
            {"ratio", vec_json(c.ratio)},
            {"ratio_floor_N", options.ratio_floor_N},
            {"metrics", detail::metrics_json(c.metrics)},
            {"bands", detail::bands_json(c.bands)},
            {"median_ratio", num_json(c.median_ratio)},
            {"within_sd_fraction", num_json(c.within_sd_fraction)},
            {"warnings", json::array()}};
  for (const auto& w : ra.warnings) r.json["warnings"].push_back("A: " + w);
  for (const auto& w : rb.warnings) r.json["warnings"].push_back("B: " + w);
  return r;
}

}  // namespace terrafit::report
