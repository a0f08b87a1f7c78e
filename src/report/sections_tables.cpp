// The comparison report's tables: Tables 4, 5 and 6 analogues, model against test, the supplied fits, and the
// warnings (see sections.h).
#include <cmath>
#include <optional>

#include "internal.h"
#include "sections.h"
#include "terrafit/io/number_format.h"
#include "terrafit/models/han2020.h"
#include "terrafit/models/pressure_sinkage.h"

namespace terrafit::report::sections {

using calibration::FitResult;
using detail::num_cell;
using detail::num_json;
using html::Mark;
using nlohmann::json;

namespace {

constexpr double kMPa = 1e6;

bool in_ci(const calibration::Parameter& p, double v) {
  return std::isfinite(p.ci95_low) && std::isfinite(p.ci95_high) && v >= p.ci95_low && v <= p.ci95_high;
}

// Green if the paper's value lies inside the fitted parameter's 95 % CI, red if not; unmarked without the
// parameter.
Mark ci_mark(const calibration::Parameter* p, double paper_value) {
  return p ? (in_ci(*p, paper_value) ? Mark::kGood : Mark::kBad) : Mark::kNone;
}

// "value [low, high]" of a fitted parameter divided by `unit` (4 digits), "n/a" without the parameter.
html::Cell interval_cell(const calibration::Parameter* p, double unit = 1.0) {
  return {
      p ? io::number::readable_interval(p->value / unit, p->ci95_low / unit, p->ci95_high / unit, 4) : "n/a",
      Mark::kNone,
      true,
      {}};
}

// The "usable" cell of a fit: "yes", or "no: <reasons>" marked bad (docs/statistics.md).
html::Cell usable_cell(const FitResult& f) {
  const std::string why = f.why_not_usable();
  return why.empty() ? html::text_cell("yes") : html::text_cell("no: " + why, Mark::kBad);
}

// What a Table 4 / Table 6 sidecar entry says of its fit: K, n, R^2, the RMSE (under rmse_key, with the fit's
// unit) and the whole fit.
void add_fit_json(json& e, const FitResult& f, const std::string& rmse_key) {
  e["K"] = param_json(f, "K");
  e["n"] = param_json(f, "n");
  e["r2"] = num_json(f.statistics.r2);
  e[rmse_key] = num_json(f.statistics.rmse);
  e["fit"] = f.to_json();
}

// The model-against-test table being built: one row (and one sidecar entry) per item and model.
struct ModelVsTest {
  const ReportOptions& opt;
  html::Table t;
  json tj = json::array();

  void add(const Item& it, const std::string& model, const std::vector<double>& pred) {
    const ErrorMetrics m = error_metrics(it.c.depth_m, it.c.force_N, pred);
    const auto bands = metrics_by_depth_band(it.c.depth_m, it.c.force_N, pred, opt.depth_band_edges_m);
    std::vector<html::Cell> r = {
        html::text_cell(it.label()),
        html::text_cell(it.medium),
        html::text_cell(model),
        num_cell(m.rmse, 3),
        num_cell(m.max_abs_error, 3),
        num_cell(m.x_at_max_error * 1e3, 3),
        num_cell(m.bias, 3),
        num_cell(m.nrmse, 3, m.nrmse <= opt.close_follow_nrmse ? Mark::kGood : Mark::kBad),
        num_cell(m.r2, 4)};
    for (const auto& band : bands)
      r.push_back({band.metrics.n ? io::number::readable(band.metrics.rmse, 3) + " / " +
                                        io::number::readable(band.metrics.bias, 3)
                                  : "-",
                   Mark::kNone, true, std::to_string(band.metrics.n) + " points"});
    t.rows.push_back(r);
    tj.push_back({{"foot", it.label()},
                  {"medium", it.medium},
                  {"model", model},
                  {"metrics", detail::metrics_json(m)},
                  {"bands", detail::bands_json(bands)}});
  }
};

}  // namespace

json table_4_section(html::Page& page, const SectionContext& ctx) {
  html::Table t;
  t.caption = "Table 4 analogue: " + std::string(models::PressureSinkage::kEquation) + " fitted to the mean pressure (K in " +
              std::string(models::PressureSinkage::kParameters[0].paper_unit) + ")";
  t.header = {"Foot",    "Medium",  "K fit [95 % CI]", "K paper", "n fit [95 % CI]",
              "n paper", "R^2 fit", "R^2 paper",       "points",  "usable"};
  json tj = json::array();
  for (const Item& it : ctx.items) {
    json e = {{"foot", it.label()}, {"medium", it.medium}};
    std::optional<models::han2020::BernsteinRow> row;
    if (it.foot && it.sand) row = models::han2020::table4(it.foot->shape, it.sand);
    if (row) e["paper"] = {{"K_Pa", row->K_Pa()}, {"n", row->n}, {"r2", row->r2}};
    if (!it.ps) {
      t.rows.push_back({html::text_cell(it.label()), html::text_cell(it.medium),
                        html::text_cell("fit failed: " + it.ps_error, Mark::kBad), html::text_cell(""),
                        html::text_cell(""), html::text_cell(""), html::text_cell(""), html::text_cell(""),
                        html::text_cell(""), html::text_cell("no", Mark::kBad)});
      e["error"] = it.ps_error;
      tj.push_back(e);
      continue;
    }
    const FitResult& f = *it.ps;
    const auto* K = find_param(f, "K");
    const auto* n = find_param(f, "n");
    t.rows.push_back({html::text_cell(it.label()), html::text_cell(it.medium), interval_cell(K, kMPa),
                      row ? num_cell(row->K_MPa, 5, ci_mark(K, row->K_Pa())) : html::text_cell("-"),
                      interval_cell(n), row ? num_cell(row->n, 5, ci_mark(n, row->n)) : html::text_cell("-"),
                      num_cell(f.statistics.r2, 4), row ? num_cell(row->r2, 5) : html::text_cell("-"),
                      detail::int_cell(f.statistics.n_points), usable_cell(f)});
    add_fit_json(e, f, "rmse_Pa");
    if (row && K) e["paper_K_in_ci95"] = in_ci(*K, row->K_Pa());
    if (row && n) e["paper_n_in_ci95"] = in_ci(*n, row->n);
    tj.push_back(e);
  }
  t.note =
      "Green / red paper value: inside / outside the fit's 95 % confidence interval. Pressure = mean force / "
      "exact A(Z) (points with A(Z) = 0 skipped), unweighted least squares as in the paper. Paper values: "
      "Han et al. 2020, Table 4.";
  page.add_section("table-4", "Table 4 analogue: pressure-sinkage fits").table(t);
  return tj;
}

json table_5_section(html::Page& page, const SectionContext& ctx) {
  html::Table t;
  t.caption = "Table 5 analogue: A = a Z^b fitted to the foot's exact cross-section on (0, 35 mm]";
  t.header = {"Foot",     "a fit [95 % CI] [m^(2-b)]", "a paper", "b fit [95 % CI]", "b paper", "R^2 fit",
              "R^2 paper"};
  json tj = json::array();
  for (const auto& [shape, f] : ctx.area.fits) {
    const auto fs = static_cast<geometry::FootShape>(shape);
    const auto row = models::han2020::table5(fs);
    const auto* a = find_param(f, "a");
    const auto* b = find_param(f, "b");
    t.rows.push_back({html::text_cell(std::string(geometry::to_string(fs))), interval_cell(a),
                      row ? num_cell(row->a, 4, ci_mark(a, row->a)) : html::text_cell("-"), interval_cell(b),
                      row ? num_cell(row->b, 4, ci_mark(b, row->b)) : html::text_cell("-"),
                      num_cell(f.statistics.r2, 4), row ? num_cell(row->r2, 4) : html::text_cell("-")});
    json e = {{"foot", geometry::to_string(fs)},
              {"a", param_json(f, "a")},
              {"b", param_json(f, "b")},
              {"r2", num_json(f.statistics.r2)},
              {"fit", f.to_json()}};
    if (row) e["paper"] = {{"a", row->a}, {"b", row->b}, {"r2", row->r2}};
    tj.push_back(e);
  }
  for (const auto& [shape, err] : ctx.area.errors) {
    const std::string foot(geometry::to_string(static_cast<geometry::FootShape>(shape)));
    t.rows.push_back({html::text_cell(foot), html::text_cell("fit failed: " + err, Mark::kBad)});
    tj.push_back({{"foot", foot}, {"error", err}});
  }
  t.note =
      "The fit uses 200 points of the exact A(Z) of the foot as docs/geometry.md derives it from the paper's "
      "two dimensions (35 mm thick, 9815 mm^2 plantar area); the paper fitted its own foot drawings. A "
      "confidence interval here measures how well a power law describes the exact shape, not measurement "
      "error. Paper values: Table 5.";
  html::Section& s = page.add_section("table-5", "Table 5 analogue: cross-section fits");
  if (t.rows.empty())
    s.paragraph("No curved foot among the inputs.");
  else
    s.table(t);
  return tj;
}

json table_6_section(html::Page& page, const SectionContext& ctx) {
  html::Table t;
  t.caption = "Table 6 analogue: revised force model fitted to the mean force";
  t.header = {"Foot",
              "Medium",
              "form",
              "K [95 % CI] [MPa m^-n]",
              "n [95 % CI]",
              "K' = a K [N m^-(n+b)]",
              "K'' = K A [N m^-n]",
              "Z_t [mm]",
              "R^2",
              "RMSE [N]",
              "usable"};
  json tj = json::array();
  for (const Item& it : ctx.items) {
    json e = {{"foot", it.label()}, {"medium", it.medium}};
    if (!it.rv) {
      t.rows.push_back({html::text_cell(it.label()), html::text_cell(it.medium),
                        html::text_cell("fit failed: " + it.rv_error, Mark::kBad)});
      e["error"] = it.rv_error;
      tj.push_back(e);
      continue;
    }
    const FitResult& f = *it.rv;
    const auto* K = find_param(f, "K");
    const auto* n = find_param(f, "n");
    const auto* a = find_param(f, "a");
    const auto* zt = find_param(f, "Z_t");
    const bool curved = it.curved() && a;
    const double Kv = K ? K->value : std::nan("");
    const double Kp = curved ? a->value * Kv : std::nan("");
    const double A = it.foot->full_area_m2();
    const double Kpp = Kv * A;
    t.rows.push_back({html::text_cell(it.label()), html::text_cell(it.medium),
                      html::text_cell(curved ? "a K Z^(n+b) | K A Z^n" : "K A Z^n"), interval_cell(K, kMPa),
                      interval_cell(n), curved ? num_cell(Kp, 4) : html::text_cell("-"), num_cell(Kpp, 4),
                      zt ? num_cell(zt->value * 1e3, 4) : html::text_cell("-"), num_cell(f.statistics.r2, 5),
                      num_cell(f.statistics.rmse, 4), usable_cell(f)});
    add_fit_json(e, f, "rmse_N");
    if (curved) {
      e["a"] = param_json(f, "a");
      e["b"] = param_json(f, "b");
      e["K_prime_N_per_m^(n+b)"] = num_json(Kp);
    }
    if (zt) e["Z_t"] = param_json(f, "Z_t");
    e["K_double_prime_N_per_m^n"] = num_json(Kpp);
    e["full_area_m2"] = A;
    tj.push_back(e);
  }
  t.note =
      "Curved feet: a, b fixed from the Table 5 analogue fit, Z_t fixed at the foot thickness (35 mm), K and "
      "n fitted; K'' uses the foot's full cross-section A as the paper writes (the fitted model uses "
      "a Z_t^b, which keeps it continuous at Z_t). Flat feet: F = K A Z^n.";
  page.add_section("table-6", "Table 6 analogue: revised force model").table(t);
  return tj;
}

json model_vs_test_section(html::Page& page, const SectionContext& ctx) {
  const ReportOptions& opt = ctx.opt;
  ModelVsTest mt{opt, {}, json::array()};
  html::Table& t = mt.t;
  t.caption = "Model against test: error = model - test mean force";
  t.header = {"Foot",      "Medium",   "Model", "RMSE [N]", "max |error| [N]",
              "at Z [mm]", "bias [N]", "NRMSE", "R^2"};
  for (std::size_t b = 0; b + 1 < opt.depth_band_edges_m.size(); ++b)
    t.header.push_back(detail::band_label(opt.depth_band_edges_m[b], opt.depth_band_edges_m[b + 1]) +
                       ": RMSE / bias [N]");
  for (const Item& it : ctx.items) {
    const std::vector<double>& z = it.c.depth_m;
    if (it.rv) mt.add(it, marked(*it.rv, "revised fit"), predict(*it.rv, z));
    if (it.ps) mt.add(it, marked(*it.ps, "Table 4 fit x A(Z)"), predict_force(*it.ps, *it.foot, z));
    if (auto pf = paper_force(it, z)) mt.add(it, "paper (Tables 4-6)", *pf);
    for (const auto& [k, m] : ctx.supplied) {
      if (m != &it) continue;
      try {
        mt.add(it, supplied_fit_name(ctx.input, k), predict_force(ctx.input.fits[k], *it.foot, z));
      } catch (const std::exception&) {
      }
    }
  }
  t.note =
      "NRMSE = RMSE / peak test force (green: <= " + io::number::readable(100 * opt.close_follow_nrmse, 3) +
      " %). R^2 = 1 - SS_res / SS_tot of the test mean. 'revised fit' = the Table 6 analogue fit; 'Table 4 "
      "fit x A(Z)' = the pressure-sinkage fit times the exact area, K A(Z) Z^n; 'paper (Tables 4-6)' = "
      "Table 6 with the published Table 4 and 5 numbers.";
  page.add_section("model-vs-test", "Model against test").table(t);
  return mt.tj;
}

json supplied_fits_section(html::Page& page, const SectionContext& ctx) {
  const ReportInput& input = ctx.input;
  html::Table t;
  t.caption = "Supplied fit results";
  t.header = {"File", "Model", "Target", "Foot",         "Medium", "Parameters (value [95 % CI] unit)",
              "R^2",  "RMSE",  "usable", "matched curve"};
  json tj = json::array();
  for (std::size_t k = 0; k < input.fits.size(); ++k) {
    const FitResult& f = input.fits[k];
    std::string params;
    for (const auto& p : f.parameters)
      params += (params.empty() ? "" : "; ") + p.name + " = " +
                io::number::readable_interval(p.value, p.ci95_low, p.ci95_high, 4) +
                (p.unit.empty() || p.unit == "-" ? "" : " " + p.unit) + (p.vary ? "" : " (fixed)");
    const auto [shape, medium] = fit_foot_and_medium(f);
    bool matched = false;
    for (const auto& m : ctx.supplied) matched |= m.first == k;
    const std::string path = supplied_fit_path(input, k);
    t.rows.push_back({html::text_cell(path), html::text_cell(f.model), html::text_cell(f.target),
                      html::text_cell(shape), html::text_cell(medium), html::text_cell(params),
                      num_cell(f.statistics.r2, 4), num_cell(f.statistics.rmse, 4), usable_cell(f),
                      html::text_cell(matched ? "yes" : "no")});
    tj.push_back({{"path", path}, {"matched_curve", matched}, {"fit", f.to_json()}});
  }
  t.note =
      "A supplied fit is compared with the curve of the same foot shape and medium (context.foot.shape, "
      "context.medium); those comparisons are rows of the model-against-test table and dashed lines in "
      "Figure 14. A fit that is not usable (reason in the 'usable' column) is listed here only: it is "
      "neither drawn nor compared.";
  page.add_section("supplied-fits", "Supplied fit results").table(t);
  return tj;
}

std::vector<std::string> warnings_section(html::Page& page, const SectionContext& ctx) {
  std::vector<std::string> warns;
  for (const Item& it : ctx.items) {
    const std::string who = it.long_label();
    for (const auto& w : it.rec->warnings) warns.push_back(who + ": " + w);
    if (!it.foot) warns.push_back(who + ": foot '" + it.c.meta.foot + "' unknown: plotted, not fitted");
    if (it.ps)
      for (const auto& w : it.ps->warnings) warns.push_back(who + " (pressure-sinkage fit): " + w);
    if (it.rv)
      for (const auto& w : it.rv->warnings) warns.push_back(who + " (revised fit): " + w);
    if (it.ps && !it.ps->usable())
      warns.push_back(who + ": the pressure-sinkage fit is NOT USABLE: " + it.ps->why_not_usable());
    if (it.rv && !it.rv->usable())
      warns.push_back(who + ": the revised fit is NOT USABLE: " + it.rv->why_not_usable());
    if (!it.ps_error.empty() && it.foot)
      warns.push_back(who + ": pressure-sinkage fit failed: " + it.ps_error);
    if (!it.rv_error.empty() && it.foot) warns.push_back(who + ": revised fit failed: " + it.rv_error);
  }
  for (std::size_t k = 0; k < ctx.input.fits.size(); ++k)
    if (!ctx.input.fits[k].usable())
      warns.push_back(supplied_fit_name(ctx.input, k) + " is NOT USABLE (" +
                      ctx.input.fits[k].why_not_usable() + "): listed, not drawn or compared");
  if (!warns.empty()) page.add_section("warnings", "Warnings").bullets(warns);
  return warns;
}

}  // namespace terrafit::report::sections
