// The pages of the study results given to the report (ReportInput::studies, see sections.h): per study.json
// its verdict and the sentence behind it, the paper's claim, the conditions with their means and 95 %
// intervals, the tests, the runs, the engine and resolution, and a chart of its own measured curves and
// means; per bulk_test.json its angle and density beside Table 2.
#include <algorithm>
#include <cmath>
#include <string>

#include "internal.h"
#include "sections.h"
#include "terrafit/io/number_format.h"
#include "terrafit/models/han2020.h"
#include "terrafit/report/svg.h"

namespace terrafit::report::sections {

using nlohmann::json;
namespace number = io::number;

namespace {

// What the paper found for each kind of study, and how the chart's level axis is drawn.
struct KindInfo {
  const char* kind;
  const char* title;
  const char* claim;       // quoted from the paper (../shared/seed/tables.md); its figure is not reproduced
  const char* axis_label;  // the level's value on the chart
  const char* axis_unit;
  double axis_scale;  // value in the file's unit -> axis unit
};

const KindInfo kKinds[] = {
    {"speed", "intrusion speed",
     "Figure 5 (circular foot, quartz sand 1): speeds of 40, 80, 120, 160 and 200 mm/min gave no significant "
     "difference in the intrusion force, so the tests are quasi-static.",
     "Intrusion speed", "m/s", 1.0},
    {"size", "particle size",
     "Figure 9: the force first rises, then falls with particle size: quartz sand 2 (the middle size) gives "
     "the highest force for the semicylindrical, rectangular and circular feet.",
     "Mean simulated grain diameter", "mm", 1e3},
    {"compaction", "compaction",
     "Figures 10-11: beds compacted by a steel sheet pressed on the surface (checked by cone index) resist "
     "more than loose beds, and the difference grows with depth.",
     "Compaction pressure (0 = loose)", "kPa", 1e-3},
    {"shape", "particle shape",
     "Figure 13 (quartz sand 3 in the DEM): the realistic shape mix (strips and polygons as clumps of "
     "spheres) gave more force than spheres only, for all four feet.",
     "Particles (0 = spheres, 1 = clump mix)", "", 1.0},
};

const KindInfo& kind_info(const std::string& kind) {
  for (const KindInfo& k : kKinds)
    if (kind == k.kind) return k;
  return kKinds[0];  // unreachable: study_document admits only these kinds
}

// Table 2's numbers of the three sands, from the one table in code.
std::string table2_claim() {
  std::string d, a;
  for (const auto& s : models::han2020::kSands) {
    d += (d.empty() ? "" : " / ") + number::readable_trimmed(s.bulk_density_kg_m3, 6);
    a += (a.empty() ? "" : " / ") + number::readable_trimmed(s.angle_of_stability_deg, 4);
  }
  return "Table 2 (quartz sands 1 / 2 / 3, finest first): bulk density " + d +
         " kg/m^3, angle of stability " + a +
         " deg (mean of the drawing-plate and funnel methods): finer sand is denser and has the lower angle.";
}

html::Mark verdict_mark(const std::string& v) {
  if (v == "yes") return html::Mark::kGood;
  if (v == "no") return html::Mark::kBad;
  return html::Mark::kNeutral;
}

// The number at a path of nested keys, NaN when any key is missing or not a number.
double number_at(const json& j, std::initializer_list<const char*> path) {
  const json* p = &j;
  for (const char* k : path) {
    if (!p->is_object() || !p->contains(k)) return std::nan("");
    p = &(*p)[k];
  }
  return p->is_number() ? p->get<double>() : std::nan("");
}

std::string text_at(const json& j, std::initializer_list<const char*> path) {
  const json* p = &j;
  for (const char* k : path) {
    if (!p->is_object() || !p->contains(k)) return {};
    p = &(*p)[k];
  }
  return p->is_string() ? p->get<std::string>() : std::string();
}

std::string mm(double m) { return number::readable_trimmed(m * 1e3, 3); }

// The engine a study ran on, from its first run's scenario.
std::string study_engine(const StudyDocument& s) {
  if (s.scenario.is_null())
    return "not recorded (no runs/<first level>_r1.scenario.json beside the study file)";
  const std::string engine = text_at(s.scenario, {"run", "engine"});
  const std::string version = text_at(s.scenario, {"version"});
  return (engine.empty() ? "terrafit thin DEM" : engine) + (version.empty() ? "" : " (" + version + ")");
}

// The resolution a study ran at (its first level's first run): foot and scale, sand, shapes, coarse
// graining, box, bed, stroke, bodies.
std::string study_resolution(const StudyDocument& s) {
  const json& sc = s.scenario;
  if (sc.is_null()) return "not recorded";
  std::string r = text_at(sc, {"foot"}) + " foot at " +
                  number::readable_trimmed(number_at(sc, {"intrusion", "foot_scale"}), 3) + " scale, " +
                  text_at(sc, {"sand"}) + ", " + text_at(sc, {"shape"}) + ", size scale " +
                  number::readable_trimmed(number_at(sc, {"sand_parameters", "size_scale"}), 3) + ", box " +
                  mm(number_at(sc, {"bed", "box_x_m"})) + " x " + mm(number_at(sc, {"bed", "box_y_m"})) +
                  " mm, bed " + mm(number_at(sc, {"bed", "bed_depth_m"})) + " mm, stroke " +
                  mm(number_at(sc, {"intrusion", "max_depth_m"})) + " mm in " +
                  mm(number_at(sc, {"intrusion", "depth_step_m"})) + " mm steps";
  const double bodies = number_at(sc, {"run", "bodies"});
  if (std::isfinite(bodies)) r += ", " + number::readable_trimmed(bodies, 9) + " bodies";
  return r + " (the first level's first run)";
}

// The conditions: each level's responses per bed, mean, 95 % t-interval and SD.
html::Table conditions_table(const json& d) {
  html::Table t;
  t.caption = "Conditions: " + d["response"].get<std::string>() + " per bed, mean with its 95 % t-interval";
  t.header = {"level", "condition", "beds", "response per bed [N]", "mean [95 % interval] [N]", "SD [N]"};
  for (const json& l : d["levels"]) {
    std::string per;
    for (const json& x : l["response_N"])
      per += (per.empty() ? "" : ", ") + number::readable(x.get<double>(), 4);
    const std::string unit = l["unit"].get<std::string>();
    t.rows.push_back(
        {html::text_cell(l["label"].get<std::string>()),
         html::Cell{number::readable_trimmed(l["value"].get<double>(), 4) + (unit.empty() ? "" : " " + unit)},
         detail::int_cell(static_cast<long>(l["response_N"].size())), html::Cell{per},
         html::Cell{number::readable_interval(l["mean_N"].get<double>(), l["ci95_N"][0].get<double>(),
                                              l["ci95_N"][1].get<double>(), 4)},
         detail::num_cell(l["sd_N"].get<double>(), 3)});
  }
  return t;
}

// The tests: statistic, degrees of freedom, p, effect size with its interval.
html::Table tests_table(const json& d) {
  html::Table t;
  t.caption = "Tests";
  t.header = {"test", "statistic", "dof", "p", "effect size", "effect 95 % interval"};
  for (const json& x : d["tests"]) {
    const double d1 = x["dof"][0].get<double>(), d2 = x["dof"][1].get<double>();
    const double lo = x["effect_ci95"][0].get<double>(), hi = x["effect_ci95"][1].get<double>();
    const double stat = x["statistic"].is_number() ? x["statistic"].get<double>() : std::nan("");
    t.rows.push_back(
        {html::text_cell(x["name"].get<std::string>()), detail::num_cell(stat, 4),
         html::Cell{number::readable_trimmed(d1, 3) + (d2 > 0 ? ", " + number::readable_trimmed(d2, 3) : "")},
         html::Cell{number::significant(x["p_value"].get<double>(), 2)},
         html::Cell{x["effect_name"].get<std::string>() + " = " +
                    number::readable(x["effect"].get<double>(), 3)},
         html::Cell{lo == hi ? "n/a"
                             : "[" + number::readable(lo, 3) + ", " + number::readable(hi, 3) + "]"}});
  }
  t.note =
      "p: one-way ANOVA's F tail, or Welch's one-sided t tail (docs/studies.md); two tests of one "
      "study are Holm-corrected in the verdict.";
  return t;
}

// The runs: how many, made now or taken from the study folder, and their CPU time.
std::string runs_text(const json& d) {
  const json& r = d["runs"];
  const long made = r["made"].get<long>(), cached = r["cached"].get<long>();
  return std::to_string(made + cached) + " runs (" + std::to_string(d["levels"].size()) + " levels; " +
         std::to_string(made) + " made by the last command, " + std::to_string(cached) +
         " from the study folder's cache; CPU of the runs made " +
         number::readable_trimmed(r["cpu_seconds"].get<double>(), 4) + " s)";
}

// The speeds of a speed study in the paper's unit, mm/min.
std::string speeds_in_mm_per_min(const json& d) {
  std::string v;
  for (const json& l : d["levels"])
    v += (v.empty() ? "" : ", ") + number::readable_trimmed(l["value"].get<double>() * 60e3, 4);
  return " This study's speeds are " + v + " mm/min.";
}

// The study's own measurements: its levels' mean curves (+/- SD over the beds) when curves.csv was there, and
// each level's mean response with its 95 % interval and the beds' responses.
std::string study_chart(const StudyDocument& s) {
  const KindInfo& k = kind_info(s.kind);
  svg::Figure fig;
  fig.share_x = fig.share_y = false;
  if (!s.curves.empty()) {
    svg::Plot p = depth_plot("Mean force per level, band = +/- 1 SD over the beds", {"Force F", "N"}, true);
    for (std::size_t i = 0; i < s.curves.size(); ++i) {
      const StudyCurve& c = s.curves[i];
      const std::vector<double> z = detail::scaled(c.depth_m, 1e3);
      p.series.push_back(sd_band("", z, c.mean_force_N, c.sd_force_N, svg::palette_color(i)));
      p.series.push_back(svg::Series::line(c.level, z, c.mean_force_N, svg::palette_color(i)));
    }
    fig.panels.push_back(p);
  }
  svg::Plot m;
  m.title = "Response per level: mean, 95 % interval, beds";
  m.x = {k.axis_label, k.axis_unit};
  m.y = {"Depth-averaged force", "N"};
  std::vector<double> x, mean, bx, by;
  for (const json& l : s.doc["levels"]) {
    const double v = l["value"].get<double>() * k.axis_scale;
    x.push_back(v);
    mean.push_back(l["mean_N"].get<double>());
    m.series.push_back(svg::Series::line(x.size() == 1 ? "95 % interval" : "", {v, v},
                                         {l["ci95_N"][0].get<double>(), l["ci95_N"][1].get<double>()},
                                         "#999999"));
    m.series.back().line_width_px = 3.0;
    for (const json& r : l["response_N"]) {
      bx.push_back(v);
      by.push_back(r.get<double>());
    }
  }
  // The end levels off the frame, so that their intervals are not drawn on the axes.
  const auto [lo, hi] = std::minmax_element(x.begin(), x.end());
  const double pad = 0.1 * (*hi - *lo);
  if (pad > 0) {
    m.x.min = *lo - pad;
    m.x.max = *hi + pad;
  }
  m.series.push_back(svg::Series::scatter("beds", bx, by, "#000000"));
  m.series.back().opacity = 0.45;
  m.series.push_back(svg::Series::line("mean", x, mean, svg::palette_color(0)));
  m.series.push_back(svg::Series::scatter("", x, mean, svg::palette_color(0)));
  m.series.back().marker_radius_px = 4.0;
  fig.panels.push_back(m);
  fig.columns = static_cast<int>(fig.panels.size());
  return svg::render(fig);
}

// A study.json's page; returns its sidecar entry.
json study_page(html::Page& page, const StudyDocument& s, std::size_t index) {
  const json& d = s.doc;
  const json& c = d["conclusion"];
  const KindInfo& k = kind_info(s.kind);
  html::Section& sec = page.add_section("study-" + std::to_string(index + 1),
                                        "Study: " + std::string(k.title) + " (" + s.name + ")");
  const std::string verdict = c["verdict"].get<std::string>();
  sec.verdict(verdict, verdict_mark(verdict), c["statement"].get<std::string>(),
              c["evidence"].get<std::string>());
  const std::string claim = std::string(k.claim) + (s.kind == "speed" ? speeds_in_mm_per_min(d) : "");
  sec.raw("<p><strong>The paper:</strong> " + html::escape(claim) + "</p>");
  sec.table(conditions_table(d));
  sec.table(tests_table(d));
  const std::string engine = study_engine(s), resolution = study_resolution(s);
  sec.bullets({"runs: " + runs_text(d), "engine: " + engine, "resolution: " + resolution});
  sec.figure(study_chart(s),
             "The study's own measurements (the paper's figure is not reproduced; its finding is "
             "quoted above).");
  return {{"name", s.name},       {"kind", s.kind},   {"conclusion_id", c["id"]}, {"verdict", verdict},
          {"paper_claim", claim}, {"engine", engine}, {"resolution", resolution}, {"study", d}};
}

// One quantity of a bulk test beside Table 2: n, mean +/- SD, 95 % interval, the paper's value, difference.
std::vector<html::Cell> bulk_row(const json& d, const char* key, const char* name, const char* paper_key,
                                 const char* paper_sd_key) {
  const json& st = d[key];
  const double mean = st["mean"].get<double>();
  auto num = [](const json& v) { return v.is_number() ? v.get<double>() : std::nan(""); };
  const double paper = d.contains("table2") ? d["table2"][paper_key].get<double>() : std::nan("");
  const double paper_sd = d.contains("table2") ? d["table2"][paper_sd_key].get<double>() : std::nan("");
  const std::string unit = st.contains("unit") && st["unit"].is_string() ? st["unit"].get<std::string>() : "";
  return {html::text_cell(std::string(name) + " [" + unit + "]"),
          detail::int_cell(st["n"].get<long>()),
          html::Cell{number::readable(mean, 4) + " +/- " + number::readable(num(st["sd"]), 3)},
          html::Cell{number::readable_interval(mean, num(st["t95_lo"]), num(st["t95_hi"]), 4)},
          html::Cell{number::readable_trimmed(paper, 6) + " +/- " + number::readable_trimmed(paper_sd, 3)},
          detail::num_cell(mean - paper, 4)};
}

// A bulk_test.json's page; returns its sidecar entry.
json bulk_page(html::Page& page, const StudyDocument& s, std::size_t index) {
  const json& d = s.doc;
  const std::string method = d["method"].get<std::string>(), sand = d["sand"].get<std::string>();
  html::Section& sec = page.add_section("study-" + std::to_string(index + 1),
                                        "Bulk test: " + method + ", " + sand + " (" + s.name + ")");
  sec.raw("<p><strong>The paper:</strong> " + html::escape(table2_claim()) + "</p>");
  html::Table t;
  t.caption = "Measured in the DEM, beside Table 2 (" + method + " method)";
  t.header = {"quantity",  "beds", "mean +/- SD", "mean [95 % t-interval]", "Table 2 mean +/- SD",
              "difference"};
  if (d["angle_deg"]["n"].get<long>() > 0)
    t.rows.push_back(bulk_row(d, "angle_deg", "angle of stability", "angle_deg", "angle_sd"));
  if (d["bulk_density_kg_m3"]["n"].get<long>() > 0)
    t.rows.push_back(
        bulk_row(d, "bulk_density_kg_m3", "bulk density", "bulk_density_kg_m3", "bulk_density_sd"));
  t.note =
      "One bulk test alone judges no conclusion: finer-sand-denser is judged in the summary over the "
      "bulk tests of several sands.";
  sec.table(t);
  const std::string engine = "terrafit thin DEM (`terrafit bulk-test`)";
  const long beds = std::max(d["angle_deg"]["n"].get<long>(), d["bulk_density_kg_m3"]["n"].get<long>());
  const std::string resolution = d["shape_mix"].get<std::string>() + ", size scale " +
                                 number::readable_trimmed(d["size_scale"].get<double>(), 3) + ", " +
                                 std::to_string(beds) + (beds == 1 ? " bed" : " beds");
  sec.bullets({"engine: " + engine, "resolution: " + resolution});
  return {{"name", s.name},   {"kind", s.kind},           {"paper_claim", table2_claim()},
          {"engine", engine}, {"resolution", resolution}, {"bulk_test", d}};
}

}  // namespace

json study_sections(html::Page& page, const SectionContext& ctx) {
  json out = json::array();
  for (std::size_t i = 0; i < ctx.input.studies.size(); ++i) {
    const StudyDocument& s = ctx.input.studies[i];
    out.push_back(s.bulk_test() ? bulk_page(page, s, i) : study_page(page, s, i));
  }
  return out;
}

}  // namespace terrafit::report::sections
