// The comparison report's figures: Figures 7, 8, 9 and 14 analogues, the residual plots, and the curves of
// the sidecar (see sections.h).
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "internal.h"
#include "sections.h"
#include "terrafit/io/number_format.h"
#include "terrafit/models/pressure_sinkage.h"
#include "terrafit/report/svg.h"

namespace terrafit::report::sections {

using detail::num_json;
using detail::scaled;
using detail::vec_json;
using nlohmann::json;

namespace {

// Centred running mean over 2 * half + 1 points (shorter windows at the ends).
std::vector<double> running_mean(const std::vector<double>& v, std::size_t half) {
  std::vector<double> out(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) {
    const std::size_t lo = i >= half ? i - half : 0, hi = std::min(v.size() - 1, i + half);
    double s = 0;
    for (std::size_t k = lo; k <= hi; ++k) s += v[k];
    out[i] = s / static_cast<double>(hi - lo + 1);
  }
  return out;
}

// n depths evenly spaced on (0, z_max], z_max included: where the model curves are drawn.
std::vector<double> depth_grid(double z_max, int n) {
  std::vector<double> z;
  n = std::max(n, 2);
  for (int i = 1; i <= n; ++i) z.push_back(z_max * i / n);
  return z;
}

// Panels per row: one per panel, at least 1, at most max_columns.
int columns(std::size_t panels, int max_columns) {
  return std::min<int>(max_columns, std::max<int>(1, static_cast<int>(panels)));
}

// A curve's pressure and its SD [Pa]: the measured pressure column if the curve has one, else the force over
// the foot's A(Z) (pressure_of), the SD likewise if the curve has a force SD; none without either.
struct Pressure {
  std::vector<double> mean, sd;
  bool measured = false;
};
std::optional<Pressure> curve_pressure(const Item& it, double min_area_fraction) {
  if (it.c.has_pressure()) return Pressure{it.c.pressure_Pa, it.c.sd_Pa, true};
  if (!it.foot) return std::nullopt;
  Pressure p;
  p.mean = pressure_of(it, it.c.force_N, min_area_fraction);
  if (it.c.has_sd()) p.sd = pressure_of(it, it.c.sd_N, min_area_fraction);
  return p;
}

// Figures 7 (force) and 8 (pressure): one panel per medium, each item's mean line with its +/- SD band.
svg::Figure medium_figure(const SectionContext& ctx, bool pressure) {
  svg::Figure fig;
  fig.columns = columns(ctx.media.size(), 3);
  for (const std::string& m : ctx.media) {
    svg::Plot p =
        depth_plot(medium_title(m),
                   pressure ? svg::Axis{"Pressure P = F / A(Z)", "kPa"} : svg::Axis{"Force F", "N"}, true);
    int nrep = 0;
    for (const Item& it : ctx.items) {
      if (it.medium != m) continue;
      nrep = std::max(nrep, it.c.n_replicates);
      const std::vector<double> z = scaled(it.c.depth_m, 1e3);
      std::vector<double> y = it.c.force_N, sd = it.c.sd_N;
      if (pressure) {
        const auto pr = curve_pressure(it, ctx.opt.min_area_fraction_for_pressure);
        if (!pr) continue;
        y = scaled(pr->mean, 1e-3);
        sd = scaled(pr->sd, 1e-3);
      }
      if (sd.size() == y.size()) p.series.push_back(sd_band(it.label(), z, y, sd, it.color));
      p.series.push_back(svg::Series::line(it.label(), z, y, it.color));
    }
    if (nrep > 1) p.note = "mean of " + std::to_string(nrep) + " replicates, band = +/- 1 SD";
    fig.panels.push_back(p);
  }
  return fig;
}

// Residual plots: one panel per medium, each item's residuals of the revised (N) or pressure-sinkage (kPa)
// fit.
svg::Figure residual_figure(const SectionContext& ctx, bool revised) {
  svg::Figure fig;
  fig.columns = columns(ctx.media.size(), 3);
  fig.share_y = false;
  for (const std::string& m : ctx.media) {
    svg::Plot p =
        depth_plot(medium_title(m), svg::Axis{"Residual, test - model", revised ? "N" : "kPa"}, false);
    for (const Item& it : ctx.items) {
      if (it.medium != m) continue;
      const auto& f = revised ? it.rv : it.ps;
      if (!f) continue;
      const std::vector<double> zr = scaled(f->x, 1e3), er = scaled(f->residuals, revised ? 1.0 : 1e-3);
      // Raw residuals faint, their running mean bold: a systematic misfit shows as a bold line away from 0.
      p.series.push_back(svg::Series::line("", zr, er, it.color));
      p.series.back().line_width_px = 0.8;
      p.series.back().opacity = 0.35;
      p.series.push_back(svg::Series::line(it.label(), zr, running_mean(er, 7), it.color));
      p.series.back().line_width_px = 2.0;
    }
    p.lines.push_back({true, 0.0, "", "#222222"});
    fig.panels.push_back(p);
  }
  return fig;
}

// One panel of Figure 14 (a curved foot's test curve, its revised fit with the 95 % band, the paper's model,
// matched supplied fits) and its sidecar entry.
svg::Plot figure_14_panel(const SectionContext& ctx, const Item& it, json* entry) {
  svg::Plot p = depth_plot(it.label() + ", " + medium_title(it.medium), {"Force F", "N"}, true);
  const double zt = it.foot->transition_depth_m();
  const std::vector<double> zmm = scaled(it.c.depth_m, 1e3);
  if (it.c.has_sd())
    p.series.push_back(sd_band("test mean +/- SD", zmm, it.c.force_N, it.c.sd_N, "#777777", 0.25));
  p.series.push_back(svg::Series::line("test mean +/- SD", zmm, it.c.force_N, "#444444"));
  p.series.back().line_width_px = 1.5;
  const std::vector<double> z = depth_grid(it.c.depth_m.back(), ctx.opt.model_points);
  *entry = {{"foot", it.label()}, {"medium", it.medium}, {"depth_m", vec_json(z)}};
  if (it.rv) {
    try {
      const calibration::Band b = calibration::confidence_band(*it.rv, z);
      const std::string name = marked(*it.rv, "revised model, 95 % CI");
      p.series.push_back(svg::Series::band(name, scaled(z, 1e3), b.low, b.high, it.color, 0.3));
      p.series.push_back(svg::Series::line(name, scaled(z, 1e3), b.y, it.color));
      (*entry)["revised_fit_N"] = vec_json(b.y);
      (*entry)["revised_ci95_low_N"] = vec_json(b.low);
      (*entry)["revised_ci95_high_N"] = vec_json(b.high);
    } catch (const std::exception& e) {
      p.note = std::string("model not drawn: ") + e.what();
    }
  }
  if (auto pf = paper_force(it, z)) {
    p.series.push_back(svg::Series::line("paper's model (Tables 4-6)", scaled(z, 1e3), *pf, "#000000", true));
    p.series.back().line_width_px = 1.5;
    (*entry)["paper_model_N"] = vec_json(*pf);
  }
  for (const auto& [k, m] : ctx.supplied) {
    if (m != &it) continue;
    std::vector<double> y;
    try {
      y = predict_force(ctx.input.fits[k], *it.foot, z);
    } catch (const std::exception&) {
      continue;
    }
    p.series.push_back(
        svg::Series::line(supplied_fit_name(ctx.input, k), scaled(z, 1e3), y, svg::palette_color(5), true));
  }
  // Shaded: the foot is fully immersed (geometry). Dashed: the model's breakpoint Z_t (fitted with
  // --zt-auto, else the same depth).
  double model_zt = zt;
  if (it.rv)
    if (const auto* q = find_param(*it.rv, "Z_t"); q && std::isfinite(q->value)) model_zt = q->value;
  p.intervals.push_back(
      {zt * 1e3, std::numeric_limits<double>::infinity(), "constant A(Z)", "#888888", 0.10});
  p.lines.push_back(
      {false, model_zt * 1e3, "Z_t = " + detail::short_number(model_zt * 1e3) + " mm", "#555555"});
  (*entry)["model_zt_m"] = model_zt;
  p.legend = svg::LegendPosition::kTopLeft;
  return p;
}

}  // namespace

void figure_7_section(html::Page& page, const SectionContext& ctx) {
  page.add_section("figure-7", "Figure 7 analogue: force against depth")
      .figure(
          svg::render(medium_figure(ctx, false)),
          "Intrusion resistive force of each foot, one panel per medium (Han et al. 2020, Figure 7). Line = "
          "mean of the replicates, band = +/- 1 SD. Panels share their axes.");
}

void figure_8_section(html::Page& page, const SectionContext& ctx) {
  page.add_section("figure-8", "Figure 8 analogue: pressure against depth")
      .figure(
          svg::render(medium_figure(ctx, true)),
          "Intrusion pressure P = F / A(Z) with A(Z) the foot's exact cross-section at depth Z (Figure 8). "
          "Points where A(Z) < " +
              io::number::readable(100 * ctx.opt.min_area_fraction_for_pressure, 3) +
              " % of the full cross-section are not drawn: there the ratio of two near-zero numbers "
              "is noise.");
}

void figure_9_section(html::Page& page, const SectionContext& ctx) {
  std::vector<std::string> feet;
  for (const Item& it : ctx.items)
    if (std::find(feet.begin(), feet.end(), it.label()) == feet.end()) feet.push_back(it.label());
  svg::Figure fig;
  fig.columns = columns(feet.size(), 4);
  fig.share_y = false;
  bool any_pair = false;
  for (const std::string& foot : feet) {
    svg::Plot p = depth_plot(foot, {"Force F", "N"}, true);
    p.width_px = 315;
    p.height_px = 300;
    int n = 0;
    for (std::size_t k = 0; k < ctx.media.size(); ++k) {
      for (const Item& it : ctx.items) {
        if (it.label() != foot || it.medium != ctx.media[k]) continue;
        const std::vector<double> z = scaled(it.c.depth_m, 1e3);
        // Medium colours are the last palette entries, distinct from the feet's.
        const std::string color = svg::palette_color(svg::palette().size() - 1 - (k % 3));
        if (it.c.has_sd())
          p.series.push_back(sd_band(medium_title(it.medium), z, it.c.force_N, it.c.sd_N, color));
        p.series.push_back(svg::Series::line(medium_title(it.medium), z, it.c.force_N, color, k == 1));
        ++n;
      }
    }
    any_pair |= n > 1;
    fig.panels.push_back(p);
  }
  if (any_pair)
    page.add_section("figure-9", "Figure 9 analogue: influence of the sand on the force")
        .figure(
            svg::render(fig),
            "The same mean curves as Figure 7, grouped by foot: one panel per foot, one line per medium "
            "(quartz sands 1-3 have increasing particle size, Table 1). Panels have their own force axes.");
}

json curves_json(const SectionContext& ctx) {
  json cj = json::array();
  for (const Item& it : ctx.items) {
    json c = {{"foot", it.label()},
              {"medium", it.medium},
              {"path", it.rec->path},
              {"n_replicates", it.c.n_replicates},
              {"depth_m", vec_json(it.c.depth_m)},
              {"force_mean_N", vec_json(it.c.force_N)},
              {"force_sd_N", vec_json(it.c.sd_N)}};
    if (const auto p = curve_pressure(it, ctx.opt.min_area_fraction_for_pressure)) {
      c["pressure_mean_Pa"] = vec_json(p->mean);
      if (p->measured || !p->sd.empty())
        c["pressure_sd_Pa"] = vec_json(p->sd);  // a measured SD even if empty
    }
    cj.push_back(c);
  }
  return cj;
}

json figure_14_section(html::Page& page, const SectionContext& ctx) {
  svg::Figure fig;
  fig.columns = 3;
  fig.share_y = false;
  json fj = json::array();
  for (const Item& it : ctx.items) {
    if (!it.curved()) continue;
    json entry;
    fig.panels.push_back(figure_14_panel(ctx, it, &entry));
    fj.push_back(entry);
  }
  html::Section& s =
      page.add_section("figure-14", "Figure 14 analogue: revised model against the test, curved feet");
  if (fig.panels.empty())
    s.paragraph("No hemispherical or semicylindrical foot among the inputs: nothing to show.");
  else
    s.figure(
        svg::render(fig),
        "Revised force model F = a K Z^(n+b) for Z <= Z_t, F = a Z_t^b K Z^n beyond (Table 6), fitted to the "
        "mean curve, with its 95 % confidence band (delta method); dashed black = the paper's model with its "
        "published K, n (Table 4) and a, b (Table 5); grey = test mean +/- SD. Shaded: the foot is fully "
        "immersed and its cross-section is constant.");
  return fj;
}

json residuals_section(html::Page& page, const SectionContext& ctx) {
  html::Section& s = page.add_section("residuals", "Residuals");
  s.figure(
      svg::render(residual_figure(ctx, true)),
      "Residuals (test mean - fitted revised model) of the Table 6 fits against depth: faint = every point, "
      "bold = running mean over 15 points. A bold line away from zero (runs of one sign, a trend) means the "
      "model form misses something the noise does not explain.");
  s.figure(svg::render(residual_figure(ctx, false)),
           "Residuals of the " + std::string(models::PressureSinkage::kName) + " fits " +
               std::string(models::PressureSinkage::kEquation) +
               " (Table 4) against depth, in kPa. Near Z = 0 the pressure of a curved foot divides by a vanishing "
               "area, so large scatter there is expected.");
  json rj = json::array();
  for (const Item& it : ctx.items) {
    json e = {{"foot", it.label()}, {"medium", it.medium}};
    if (it.rv) {
      e["revised_depth_m"] = vec_json(it.rv->x);
      e["revised_residual_N"] = vec_json(it.rv->residuals);
      e["revised_durbin_watson"] = num_json(it.rv->statistics.durbin_watson);
      e["revised_runs_p"] = num_json(it.rv->statistics.runs_p);
    }
    if (it.ps) {
      e["pressure_depth_m"] = vec_json(it.ps->x);
      e["pressure_residual_Pa"] = vec_json(it.ps->residuals);
      e["pressure_durbin_watson"] = num_json(it.ps->statistics.durbin_watson);
      e["pressure_runs_p"] = num_json(it.ps->statistics.runs_p);
    }
    rj.push_back(e);
  }
  return rj;
}

}  // namespace terrafit::report::sections
