// The comparison report: Han et al. (2020) Figures 7, 8, 14, residuals, Tables 4-6, model-vs-test metrics and
// the paper's conclusions checked on the data (see include/terrafit/report/report.h, docs/report.md).
#include "terrafit/report/report.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <map>
#include <optional>
#include <set>

#include "internal.h"
#include "terrafit/error.h"
#include "terrafit/geometry/foot_json.h"
#include "terrafit/geometry/foot.h"
#include "terrafit/io/csv.h"
#include "terrafit/io/number_format.h"
#include "terrafit/models/han2020.h"
#include "terrafit/models/models.h"
#include "terrafit/report/svg.h"

#ifndef TERRAFIT_DATA_DIR
#define TERRAFIT_DATA_DIR "test_data/han2020"
#endif

namespace terrafit::report {

using calibration::FitResult;
using detail::num_cell;
using detail::num_json;
using detail::scaled;
using detail::vec_json;
using html::Mark;
using nlohmann::json;

namespace {

constexpr double kMPa = 1e6;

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
  std::optional<FitResult> ps, rv;  // pressure-sinkage (Table 4) and revised (Table 6) fits
  std::string ps_error, rv_error;
  std::string label() const { return (foot_name.empty() ? "curve " + std::to_string(index + 1) : foot_name); }
  std::string long_label() const { return label() + ", " + (medium.empty() ? "unknown medium" : medium); }
  bool curved() const { return foot && foot->variable_area(); }
};

int sand_number(const std::string& medium) {
  // "quartz-sand-2", "quartz sand 2", "sand2" -> 2 (only 1..3 map onto the paper's sands)
  std::string m;
  for (char ch : medium) m += static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  const auto pos = m.rfind("sand");
  if (pos == std::string::npos) return 0;
  std::string digits;
  for (std::size_t i = pos + 4; i < m.size(); ++i) {
    if (std::isdigit(static_cast<unsigned char>(m[i])))
      digits += m[i];
    else if (!digits.empty() || (m[i] != '-' && m[i] != '_' && m[i] != ' '))
      break;
  }
  if (digits.empty() || digits.size() > 2) return 0;
  const int n = std::stoi(digits);
  return (n >= 1 && n <= 3) ? n : 0;
}

std::string medium_title(const std::string& medium) {
  if (medium.empty()) return "unknown medium";
  std::string t = medium;
  std::replace(t.begin(), t.end(), '-', ' ');
  std::replace(t.begin(), t.end(), '_', ' ');
  t[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(t[0])));
  return t;
}

int foot_order(const Item& it) { return it.foot ? static_cast<int>(it.foot->shape) : 99; }

std::string foot_color(const Item& it, std::size_t fallback) {
  return svg::palette_color(it.foot ? static_cast<std::size_t>(it.foot->shape) : 4 + fallback);
}

std::vector<double> depth_grid(double z_max, int n) {
  std::vector<double> z;
  n = std::max(n, 2);
  for (int i = 1; i <= n; ++i) z.push_back(z_max * i / n);
  return z;
}

// Force of a paper-model fit at z: force targets as is, pressure targets times the foot's A(z).
double fit_force(const FitResult& f, const geometry::Foot& foot, double z) {
  const double v = calibration::evaluate(f, z);
  if (f.target == "pressure_Pa") return v * foot.cross_section_m2(z);
  return v;
}

// The paper's own model with its published numbers (Table 4 K, n; Table 5 a, b for curved feet), as Table 6
// writes it: F = a K Z^(n+b) for Z <= 35 mm, F = K A Z^n beyond (A = the foot's full cross-section); flat
// feet F = K A Z^n throughout. NaN if the paper has no row for this foot and sand.
std::optional<std::vector<double>> paper_force(const Item& it, const std::vector<double>& z) {
  if (!it.foot || it.sand == 0) return std::nullopt;
  const auto row = models::han2020::table4(it.foot->shape, it.sand);
  if (!row) return std::nullopt;
  const double K = row->K_Pa(), n = row->n, A = it.foot->full_area_m2();
  std::vector<double> f;
  if (it.foot->variable_area()) {
    const auto area = models::han2020::table5(it.foot->shape);
    if (!area) return std::nullopt;
    const double zt = geometry::kPaperThickness_m;
    for (double zi : z)
      f.push_back(zi <= zt ? area->a * K * std::pow(zi, n + area->b) : K * A * std::pow(zi, n));
  } else {
    for (double zi : z) f.push_back(K * A * std::pow(zi, n));
  }
  return f;
}

// Mean force over [lo, hi] (trapezoid on 200 intervals of the combined curve, interpolated) [N].
double mean_force(const Curve& c, double lo, double hi) {
  const int n = 200;
  double s = 0.0;
  for (int i = 0; i <= n; ++i) {
    const double z = lo + (hi - lo) * i / n;
    const double w = (i == 0 || i == n) ? 0.5 : 1.0;
    s += w * interpolate_linear(c.depth_m, c.force_N, z);
  }
  return s / n;
}

std::vector<double> pressure_of(const Item& it, const std::vector<double>& values_N,
                                double min_area_fraction) {
  std::vector<double> p(it.c.size(), std::nan(""));
  if (!it.foot) return p;
  const double full = it.foot->full_area_m2();
  for (std::size_t i = 0; i < it.c.size(); ++i) {
    const double a = it.foot->cross_section_m2(it.c.depth_m[i]);
    if (a >= min_area_fraction * full && a > 0) p[i] = values_N[i] / a;
  }
  return p;
}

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

// The "usable" cell of a fit: "yes", or "no: <reasons>" marked bad (docs/statistics.md).
html::Cell usable_cell(const FitResult& f) {
  const std::string why = f.why_not_usable();
  return why.empty() ? html::text_cell("yes") : html::text_cell("no: " + why, Mark::kBad);
}

// A fit's name in legends and model-against-test rows, marked when the fit is not usable.
std::string marked(const FitResult& f, const std::string& name) {
  return f.usable() ? name : name + " (NOT USABLE)";
}

json param_json(const FitResult& f, const std::string& name) {
  for (const auto& p : f.parameters)
    if (p.name == name)
      return {{"value", num_json(p.value)},
              {"stderr", num_json(p.stderr_)},
              {"ci95", {num_json(p.ci95_low), num_json(p.ci95_high)}},
              {"unit", p.unit},
              {"vary", p.vary}};
  return nullptr;
}

const calibration::Parameter* find_param(const FitResult& f, const std::string& name) {
  for (const auto& p : f.parameters)
    if (p.name == name) return &p;
  return nullptr;
}

bool in_ci(const calibration::Parameter& p, double v) {
  return std::isfinite(p.ci95_low) && std::isfinite(p.ci95_high) && v >= p.ci95_low && v <= p.ci95_high;
}

struct Verdict {
  std::string id, statement, verdict, evidence;  // verdict: yes / no / partly / not testable
  bool paper = true;                             // the paper's claim (every listed one is "yes" in the paper)
  json numbers = json::object();
};

Mark verdict_mark(const std::string& v) {
  if (v == "yes") return Mark::kGood;
  if (v == "no") return Mark::kBad;
  return Mark::kNeutral;
}

}  // namespace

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

Report build_comparison_report(const ReportInput& input, const ReportOptions& opt) {
  std::string why;
  if (!opt.IsValid(&why)) throw InputError("report options: " + why);
  if (input.curves.empty() && input.fits.empty())
    throw InputError("report: no curves and no fits to report on");

  // ---- Items: one per recording, ordered by medium then foot ---------------------------------------------
  std::vector<Item> items;
  json inputs_json = json::array();
  for (std::size_t i = 0; i < input.curves.size(); ++i) {
    Item it;
    it.index = i;
    it.rec = &input.curves[i];
    it.c = input.curves[i].combined;
    it.c.validate(it.rec->path.empty() ? "curve " + std::to_string(i + 1) : it.rec->path);
    if (!it.c.has_force())
      throw InputError((it.rec->path.empty() ? "curve " + std::to_string(i + 1) : it.rec->path) +
                       ": the report needs a force column (force_N)");
    it.foot_name = it.c.meta.foot;
    it.medium = it.c.meta.medium;
    it.sand = sand_number(it.medium);
    if (!it.foot_name.empty()) {
      try {
        // A foot given by its dimensions (`# foot_json:`) as itself; a shape name as the paper's full-size foot.
        it.foot = it.c.meta.extra.count("foot_json") ? geometry::foot_from_metadata(it.c.meta, it.rec->path)
                                                     : std::optional<geometry::Foot>(geometry::Foot::paper(it.foot_name));
        it.foot_name = it.foot->name();
      } catch (const InputError&) {
        it.foot.reset();
      }
    }
    inputs_json.push_back({{"path", it.rec->path},
                           {"foot", it.foot_name},
                           {"medium", it.medium},
                           {"source", it.c.meta.source},
                           {"n_replicates", it.c.n_replicates},
                           {"points", it.c.size()},
                           {"warnings", it.rec->warnings}});
    items.push_back(std::move(it));
  }
  std::stable_sort(items.begin(), items.end(), [](const Item& a, const Item& b) {
    if (a.medium != b.medium) return a.medium < b.medium;
    return foot_order(a) < foot_order(b);
  });
  std::vector<std::string> media;
  for (const Item& it : items)
    if (std::find(media.begin(), media.end(), it.medium) == media.end()) media.push_back(it.medium);
  for (std::size_t k = 0; k < items.size(); ++k) items[k].color = foot_color(items[k], k);

  // ---- Fits
  // ------------------------------------------------------------------------------------------------
  for (Item& it : items) {
    if (!it.foot) {
      it.ps_error = it.rv_error = "foot '" + it.c.meta.foot + "' is not one of the paper's feet: not fitted";
      continue;
    }
    try {
      it.ps = calibration::fit_pressure_sinkage(it.c, *it.foot, opt.model);
    } catch (const std::exception& e) {
      it.ps_error = e.what();
    }
    try {
      it.rv = calibration::fit_revised(it.c, *it.foot, opt.model);
    } catch (const std::exception& e) {
      it.rv_error = e.what();
    }
  }
  std::map<int, FitResult> area_fits;  // by foot shape
  std::map<int, std::string> area_errors;
  for (const Item& it : items) {
    if (!it.curved()) continue;
    const int key = static_cast<int>(it.foot->shape);
    if (area_fits.count(key) || area_errors.count(key)) continue;
    try {
      area_fits.emplace(key, calibration::fit_area_law(*it.foot, 200, opt.model));
    } catch (const std::exception& e) {
      area_errors[key] = e.what();
    }
  }

  Report report;
  html::Page& page = report.page;
  page.title = opt.title;
  page.subtitle = input.source.empty() ? std::to_string(items.size()) + " curve(s), " +
                                             std::to_string(input.fits.size()) + " fit result(s)"
                                       : input.source;
  json& J = report.json;
  J["schema"] = "terrafit-report/1";
  J["title"] = opt.title;
  J["source"] = input.source;
  J["inputs"] = inputs_json;
  J["conventions"] = {
      {"units", "SI in this file: depth [m], force [N], pressure [Pa], area [m^2], K [Pa m^-n]"},
      {"error", "model - test (positive bias = model over-predicts)"},
      {"residual", "test - model (FitResult convention)"},
      {"nrmse", "RMSE / max |test| over the same points"},
      {"ci", "95 % confidence interval: value +/- t(0.975, dof) * stderr"}};
  J["options"] = {{"depth_band_edges_m", vec_json(opt.depth_band_edges_m)},
                  {"close_follow_nrmse", opt.close_follow_nrmse},
                  {"min_area_fraction_for_pressure", opt.min_area_fraction_for_pressure},
                  {"model_points", opt.model_points}};

  bool reconstructed = false;
  for (const Item& it : items) {
    std::string s = it.c.meta.source;
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char ch) { return std::tolower(ch); });
    if (s.find("reconstructed") != std::string::npos || s.find("synthetic") != std::string::npos)
      reconstructed = true;
  }

  // ---- Conclusions (computed first, shown first)
  // -----------------------------------------------------------
  std::vector<Verdict> verdicts;
  // Common depth range of the curves of one medium.
  auto common_range = [&](const std::vector<const Item*>& group, double* lo, double* hi) {
    *lo = 0.0;
    *hi = std::numeric_limits<double>::infinity();
    for (const Item* it : group) {
      *lo = std::max(*lo, it->c.depth_m.front());
      *hi = std::min(*hi, it->c.depth_m.back());
    }
    return *hi > *lo;
  };
  {
    Verdict v{"hemispherical-lowest-force",
              "The hemispherical foot meets the least force on every sand.",
              "",
              "",
              true,
              json::object()};
    Verdict vp{
        "hemispherical-lowest-pressure",
        "The hemispherical foot meets the least pressure on every sand at the stable stage (Z > 35 mm).",
        "",
        "",
        true,
        json::object()};
    int tested = 0, held = 0, ptested = 0, pheld = 0;
    std::string ev, pev;
    json per = json::array(), pper = json::array();
    for (const std::string& m : media) {
      std::vector<const Item*> g;
      bool has_hemi = false;
      for (const Item& it : items)
        if (it.medium == m && it.foot) {
          g.push_back(&it);
          has_hemi |= it.foot->shape == geometry::FootShape::kHemispherical;
        }
      double lo, hi;
      if (!has_hemi || g.size() < 2 || !common_range(g, &lo, &hi)) continue;
      ++tested;
      const Item* best = nullptr;
      double best_f = 0;
      json feet = json::object();
      for (const Item* it : g) {
        const double f = mean_force(it->c, lo, hi);
        feet[it->label()] = f;
        if (!best || f < best_f) {
          best = it;
          best_f = f;
        }
      }
      const bool ok = best->foot->shape == geometry::FootShape::kHemispherical;
      held += ok;
      ev += (ev.empty() ? "" : "; ") + medium_title(m) + ": lowest mean force over " +
            io::number::readable(lo * 1e3, 3) + "-" + io::number::readable(hi * 1e3, 3) + " mm is the " +
            best->label() + " foot (" + io::number::readable(best_f, 4) + " N)";
      per.push_back({{"medium", m},
                     {"range_m", {lo, hi}},
                     {"mean_force_N", feet},
                     {"lowest", best->label()},
                     {"holds", ok}});
      // Pressure at the stable stage: Z in [35 mm, hi].
      const double plo = geometry::kPaperThickness_m;
      if (hi > plo + 1e-3) {
        ++ptested;
        const Item* pbest = nullptr;
        double pbest_v = 0;
        json pf = json::object();
        for (const Item* it : g) {
          const double p = mean_force(it->c, plo, hi) / it->foot->full_area_m2();
          pf[it->label()] = p;
          if (!pbest || p < pbest_v) {
            pbest = it;
            pbest_v = p;
          }
        }
        const bool pok = pbest->foot->shape == geometry::FootShape::kHemispherical;
        pheld += pok;
        pev += (pev.empty() ? "" : "; ") + medium_title(m) + ": lowest mean pressure over " +
               io::number::readable(plo * 1e3, 3) + "-" + io::number::readable(hi * 1e3, 3) + " mm is the " +
               pbest->label() + " foot (" + io::number::readable(pbest_v / 1e3, 4) + " kPa)";
        pper.push_back({{"medium", m},
                        {"range_m", {plo, hi}},
                        {"mean_pressure_Pa", pf},
                        {"lowest", pbest->label()},
                        {"holds", pok}});
      }
    }
    v.verdict = tested == 0 ? "not testable" : (held == tested ? "yes" : (held == 0 ? "no" : "partly"));
    v.evidence =
        tested == 0 ? "needs the hemispherical and at least one other foot on the same medium" : ev + ".";
    v.numbers = {{"media_tested", tested}, {"media_holding", held}, {"per_medium", per}};
    vp.verdict = ptested == 0 ? "not testable" : (pheld == ptested ? "yes" : (pheld == 0 ? "no" : "partly"));
    vp.evidence = ptested == 0
                      ? "needs the hemispherical and another foot on one medium, with data beyond 36 mm"
                      : pev + ".";
    vp.numbers = {{"media_tested", ptested}, {"media_holding", pheld}, {"per_medium", pper}};
    verdicts.push_back(v);
    verdicts.push_back(vp);
  }
  {
    Verdict v{
        "sand2-highest",
        "Force first rises, then falls with particle size: quartz sand 2 gives the highest force for the "
        "semicylindrical, rectangular and circular feet.",
        "",
        "",
        true,
        json::object()};
    int tested = 0, held = 0;
    std::string ev;
    json per = json::array();
    for (auto shape : {geometry::FootShape::kSemicylindrical, geometry::FootShape::kRectangular,
                       geometry::FootShape::kCircular}) {
      std::vector<const Item*> g;
      std::set<int> sands;
      for (const Item& it : items)
        if (it.foot && it.foot->shape == shape && it.sand > 0 && !sands.count(it.sand)) {
          g.push_back(&it);
          sands.insert(it.sand);
        }
      double lo, hi;
      if (sands.size() < 3 || !common_range(g, &lo, &hi)) continue;
      ++tested;
      std::map<int, double> f;
      for (const Item* it : g) f[it->sand] = mean_force(it->c, lo, hi);
      const int top =
          std::max_element(f.begin(), f.end(), [](auto& a, auto& b) { return a.second < b.second; })->first;
      const bool ok = top == 2;
      held += ok;
      ev += (ev.empty() ? "" : "; ") + std::string(geometry::to_string(shape)) +
            ": mean force sand 1/2/3 = " + io::number::readable(f[1], 4) + " / " +
            io::number::readable(f[2], 4) + " / " + io::number::readable(f[3], 4) +
            " N (sand 3 / sand 1 = " + io::number::readable(f[3] / f[1], 3) + ")";
      per.push_back({{"foot", geometry::to_string(shape)},
                     {"range_m", {lo, hi}},
                     {"mean_force_N", {{"1", f[1]}, {"2", f[2]}, {"3", f[3]}}},
                     {"highest_sand", top},
                     {"holds", ok}});
    }
    v.verdict = tested == 0 ? "not testable" : (held == tested ? "yes" : (held == 0 ? "no" : "partly"));
    v.evidence = tested == 0 ? "needs a flat or semicylindrical foot on all three quartz sands" : ev + ".";
    v.numbers = {{"feet_tested", tested}, {"feet_holding", held}, {"per_foot", per}};
    verdicts.push_back(v);
  }
  {
    Verdict v{"revised-follows-curved-feet",
              "The revised model follows the curved feet's test curves closely up to 35 mm (NRMSE <= " +
                  io::number::readable(100 * opt.close_follow_nrmse, 3) + " % of the peak test force).",
              "",
              "",
              true,
              json::object()};
    int tested = 0, held = 0;
    std::string ev;
    json per = json::array();
    for (const Item& it : items) {
      if (!it.curved() || !it.rv) continue;
      const double zt = it.foot->transition_depth_m();
      std::vector<double> pred;
      for (double z : it.c.depth_m) pred.push_back(calibration::evaluate(*it.rv, z));
      const auto bands = metrics_by_depth_band(it.c.depth_m, it.c.force_N, pred, {0.0, zt});
      const ErrorMetrics& m = bands[0].metrics;
      if (m.n < 3) continue;
      ++tested;
      const bool ok = m.nrmse <= opt.close_follow_nrmse;
      held += ok;
      ev += (ev.empty() ? "" : "; ") + it.long_label() + ": NRMSE " + io::number::readable(100 * m.nrmse, 3) +
            " %, RMSE " + io::number::readable(m.rmse, 3) + " N";
      per.push_back(
          {{"foot", it.label()}, {"medium", it.medium}, {"metrics", detail::metrics_json(m)}, {"holds", ok}});
    }
    v.verdict = tested == 0 ? "not testable" : (held == tested ? "yes" : (held == 0 ? "no" : "partly"));
    v.evidence = tested == 0
                     ? "needs a hemispherical or semicylindrical foot with a successful revised-model fit"
                     : ev + ".";
    v.numbers = {{"curves_tested", tested},
                 {"curves_holding", held},
                 {"threshold_nrmse", opt.close_follow_nrmse},
                 {"per_curve", per}};
    verdicts.push_back(v);
  }
  {
    Verdict v{"hemispherical-worst-power-law",
              "The pressure-sinkage law P = K Z^n fits the hemispherical foot worst (lowest R^2 of Table 4 "
              "on every "
              "sand).",
              "",
              "",
              true,
              json::object()};
    int tested = 0, held = 0;
    std::string ev;
    json per = json::array();
    for (const std::string& m : media) {
      const Item* worst = nullptr;
      bool has_hemi = false;
      int n = 0;
      for (const Item& it : items)
        if (it.medium == m && it.ps) {
          ++n;
          has_hemi |= it.foot->shape == geometry::FootShape::kHemispherical;
          if (!worst || it.ps->statistics.r2 < worst->ps->statistics.r2) worst = &it;
        }
      if (!has_hemi || n < 2) continue;
      ++tested;
      const bool ok = worst->foot->shape == geometry::FootShape::kHemispherical;
      held += ok;
      ev += (ev.empty() ? "" : "; ") + medium_title(m) + ": lowest R^2 " +
            io::number::readable(worst->ps->statistics.r2, 4) + " (" + worst->label() + ")";
      per.push_back({{"medium", m},
                     {"worst", worst->label()},
                     {"r2", num_json(worst->ps->statistics.r2)},
                     {"holds", ok}});
    }
    v.verdict = tested == 0 ? "not testable" : (held == tested ? "yes" : (held == 0 ? "no" : "partly"));
    v.evidence = tested == 0
                     ? "needs pressure-sinkage fits of the hemispherical and another foot on one medium"
                     : ev + ".";
    v.numbers = {{"media_tested", tested}, {"media_holding", held}, {"per_medium", per}};
    verdicts.push_back(v);
  }
  verdicts.push_back(
      {"finer-sand-denser", "Finer sand: higher bulk density, lower angle of stability (Tables 1-2).",
       "not testable",
       "force-depth curves carry no bulk density or angle of stability; the paper's Table 2 values "
       "(1464 / 1395 / 1295 kg/m^3; 31.4 / 32.4 / 33.8 deg) are not data of this report.",
       true, json::object()});
  verdicts.push_back(
      {"shape-and-compaction",
       "Spheres resist less than irregular particles; compacted sand more than loose, by more at depth.",
       "not testable",
       "needs sphere-only DEM runs and compacted-bed tests, which the inputs do not contain "
       "(compare such pairs with `terrafit compare`).",
       true, json::object()});

  {
    html::Section& s =
        page.add_section("summary", "Summary: which of the paper's conclusions the data reproduce");
    if (reconstructed)
      s.raw(
          "<p class=\"note\"><strong>Note on the data:</strong> at least one curve is marked as "
          "reconstructed or "
          "synthetic in its metadata (the bundled han2020 curves are generated from the paper's Table 4). "
          "Agreement "
          "with Table 4 is then expected by construction: it checks the fitting pipeline, not the paper's "
          "experiments.</p>");
    for (const Verdict& v : verdicts) s.verdict(v.verdict, verdict_mark(v.verdict), v.statement, v.evidence);
    s.paragraph(
        "Each verdict is computed from the curves and fits below (the evidence line gives the numbers); "
        "mean force = average of the mean curve over the depth range all compared curves cover.");
  }
  json jv = json::array();
  for (const Verdict& v : verdicts)
    jv.push_back({{"id", v.id},
                  {"statement", v.statement},
                  {"paper_claims", v.paper},
                  {"verdict", v.verdict},
                  {"evidence", v.evidence},
                  {"numbers", v.numbers}});
  J["conclusions"] = jv;

  // ---- Figure 7 and 8 analogues
  // ----------------------------------------------------------------------------
  auto medium_figure = [&](bool pressure) {
    svg::Figure fig;
    fig.columns = std::min<int>(3, std::max<int>(1, static_cast<int>(media.size())));
    for (const std::string& m : media) {
      svg::Plot p;
      p.title = medium_title(m);
      p.x = {"Depth Z", "mm"};
      p.y = pressure ? svg::Axis{"Pressure P = F / A(Z)", "kPa"} : svg::Axis{"Force F", "N"};
      p.x.include_zero = true;
      p.y.include_zero = true;
      int nrep = 0;
      for (const Item& it : items) {
        if (it.medium != m) continue;
        nrep = std::max(nrep, it.c.n_replicates);
        const std::vector<double> z = scaled(it.c.depth_m, 1e3);
        std::vector<double> y = it.c.force_N, sd = it.c.sd_N;
        if (pressure) {
          if (it.c.has_pressure()) {
            y = it.c.pressure_Pa;
            sd = it.c.sd_Pa;
          } else {
            if (!it.foot) continue;
            y = pressure_of(it, it.c.force_N, opt.min_area_fraction_for_pressure);
            if (!sd.empty()) sd = pressure_of(it, it.c.sd_N, opt.min_area_fraction_for_pressure);
          }
          y = scaled(y, 1e-3);
          sd = scaled(sd, 1e-3);
        }
        if (sd.size() == y.size()) {
          std::vector<double> lo(y.size()), hi(y.size());
          for (std::size_t i = 0; i < y.size(); ++i) {
            lo[i] = y[i] - sd[i];
            hi[i] = y[i] + sd[i];
          }
          p.series.push_back(svg::Series::band(it.label(), z, lo, hi, it.color));
        }
        p.series.push_back(svg::Series::line(it.label(), z, y, it.color));
      }
      if (nrep > 1) p.note = "mean of " + std::to_string(nrep) + " replicates, band = +/- 1 SD";
      fig.panels.push_back(p);
    }
    return fig;
  };
  page.add_section("figure-7", "Figure 7 analogue: force against depth")
      .figure(
          svg::render(medium_figure(false)),
          "Intrusion resistive force of each foot, one panel per medium (Han et al. 2020, Figure 7). Line = "
          "mean of the replicates, band = +/- 1 SD. Panels share their axes.");
  page.add_section("figure-8", "Figure 8 analogue: pressure against depth")
      .figure(
          svg::render(medium_figure(true)),
          "Intrusion pressure P = F / A(Z) with A(Z) the foot's exact cross-section at depth Z (Figure 8). "
          "Points where A(Z) < " +
              io::number::readable(100 * opt.min_area_fraction_for_pressure, 3) +
              " % of the full cross-section are not drawn: there the ratio of two near-zero numbers is "
              "noise.");

  // ---- Figure 9 analogue: one panel per foot, one curve per medium (particle size)
  // -------------------------
  {
    std::vector<std::string> feet;
    for (const Item& it : items)
      if (std::find(feet.begin(), feet.end(), it.label()) == feet.end()) feet.push_back(it.label());
    svg::Figure fig;
    fig.columns = std::min<int>(4, std::max<int>(1, static_cast<int>(feet.size())));
    fig.share_y = false;
    bool any_pair = false;
    for (const std::string& foot : feet) {
      svg::Plot p;
      p.title = foot;
      p.x = {"Depth Z", "mm"};
      p.y = {"Force F", "N"};
      p.x.include_zero = true;
      p.y.include_zero = true;
      p.width_px = 315;
      p.height_px = 300;
      int n = 0;
      for (std::size_t k = 0; k < media.size(); ++k) {
        for (const Item& it : items) {
          if (it.label() != foot || it.medium != media[k]) continue;
          const std::vector<double> z = scaled(it.c.depth_m, 1e3);
          // Medium colours are the last palette entries, distinct from the feet's.
          const std::string color = svg::palette_color(svg::palette().size() - 1 - (k % 3));
          if (it.c.has_sd()) {
            std::vector<double> lo, hi;
            for (std::size_t i = 0; i < it.c.size(); ++i) {
              lo.push_back(it.c.force_N[i] - it.c.sd_N[i]);
              hi.push_back(it.c.force_N[i] + it.c.sd_N[i]);
            }
            p.series.push_back(svg::Series::band(medium_title(it.medium), z, lo, hi, color));
          }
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

  // Curve data in the sidecar.
  {
    json cj = json::array();
    for (const Item& it : items) {
      json c = {{"foot", it.label()},
                {"medium", it.medium},
                {"path", it.rec->path},
                {"n_replicates", it.c.n_replicates},
                {"depth_m", vec_json(it.c.depth_m)},
                {"force_mean_N", vec_json(it.c.force_N)},
                {"force_sd_N", vec_json(it.c.sd_N)}};
      if (it.c.has_pressure()) {
        c["pressure_mean_Pa"] = vec_json(it.c.pressure_Pa);
        c["pressure_sd_Pa"] = vec_json(it.c.sd_Pa);
      } else if (it.foot) {
        c["pressure_mean_Pa"] = vec_json(pressure_of(it, it.c.force_N, opt.min_area_fraction_for_pressure));
        if (it.c.has_sd())
          c["pressure_sd_Pa"] = vec_json(pressure_of(it, it.c.sd_N, opt.min_area_fraction_for_pressure));
      }
      cj.push_back(c);
    }
    J["curves"] = cj;
  }

  // Supplied fits matched to curves by foot shape and medium.
  std::vector<std::pair<std::size_t, const Item*>> supplied_matches;
  for (std::size_t k = 0; k < input.fits.size(); ++k) {
    const FitResult& f = input.fits[k];
    if (f.target != "force_N" && f.target != "pressure_Pa") continue;
    if (!f.usable()) continue;  // listed (marked) in the supplied-fits table, never drawn or compared
    std::string shape, medium;
    if (f.context.contains("foot") && f.context["foot"].is_object() && f.context["foot"].contains("shape") &&
        f.context["foot"]["shape"].is_string())
      shape = f.context["foot"]["shape"].get<std::string>();
    if (f.context.contains("medium") && f.context["medium"].is_string())
      medium = f.context["medium"].get<std::string>();
    for (const Item& it : items)
      if (it.foot && it.label() == shape && it.medium == medium) supplied_matches.push_back({k, &it});
  }
  auto fit_name = [&](std::size_t k) {
    const std::string path = k < input.fit_paths.size() ? input.fit_paths[k] : std::string();
    return "supplied " + input.fits[k].model +
           (path.empty() ? "" : " (" + std::filesystem::path(path).filename().string() + ")");
  };

  // ---- Figure 14 analogue: revised model against test, curved feet ----------------------------------------
  {
    svg::Figure fig;
    fig.columns = 3;
    fig.share_y = false;
    json fj = json::array();
    for (const Item& it : items) {
      if (!it.curved()) continue;
      svg::Plot p;
      p.title = it.label() + ", " + medium_title(it.medium);
      p.x = {"Depth Z", "mm"};
      p.y = {"Force F", "N"};
      p.x.include_zero = true;
      p.y.include_zero = true;
      const double zt = it.foot->transition_depth_m();
      const std::vector<double> zmm = scaled(it.c.depth_m, 1e3);
      if (it.c.has_sd()) {
        std::vector<double> lo, hi;
        for (std::size_t i = 0; i < it.c.size(); ++i) {
          lo.push_back(it.c.force_N[i] - it.c.sd_N[i]);
          hi.push_back(it.c.force_N[i] + it.c.sd_N[i]);
        }
        p.series.push_back(svg::Series::band("test mean +/- SD", zmm, lo, hi, "#777777", 0.25));
      }
      p.series.push_back(svg::Series::line("test mean +/- SD", zmm, it.c.force_N, "#444444"));
      p.series.back().line_width_px = 1.5;
      const std::vector<double> z = depth_grid(it.c.depth_m.back(), opt.model_points);
      json entry = {{"foot", it.label()}, {"medium", it.medium}, {"depth_m", vec_json(z)}};
      if (it.rv) {
        try {
          const calibration::Band b = calibration::confidence_band(*it.rv, z);
          const std::string name = marked(*it.rv, "revised model, 95 % CI");
          p.series.push_back(svg::Series::band(name, scaled(z, 1e3), b.low, b.high, it.color, 0.3));
          p.series.push_back(svg::Series::line(name, scaled(z, 1e3), b.y, it.color));
          entry["revised_fit_N"] = vec_json(b.y);
          entry["revised_ci95_low_N"] = vec_json(b.low);
          entry["revised_ci95_high_N"] = vec_json(b.high);
        } catch (const std::exception& e) {
          p.note = std::string("model not drawn: ") + e.what();
        }
      }
      if (auto pf = paper_force(it, z)) {
        p.series.push_back(
            svg::Series::line("paper's model (Tables 4-6)", scaled(z, 1e3), *pf, "#000000", true));
        p.series.back().line_width_px = 1.5;
        entry["paper_model_N"] = vec_json(*pf);
      }
      for (const auto& [k, m] : supplied_matches) {
        if (m != &it) continue;
        std::vector<double> y;
        try {
          for (double zi : z) y.push_back(fit_force(input.fits[k], *it.foot, zi));
        } catch (const std::exception&) {
          continue;
        }
        p.series.push_back(svg::Series::line(fit_name(k), scaled(z, 1e3), y, svg::palette_color(5), true));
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
      entry["model_zt_m"] = model_zt;
      p.legend = svg::LegendPosition::kTopLeft;
      fig.panels.push_back(p);
      fj.push_back(entry);
    }
    J["figure_14"] = fj;
    html::Section& s =
        page.add_section("figure-14", "Figure 14 analogue: revised model against the test, curved feet");
    if (fig.panels.empty())
      s.paragraph("No hemispherical or semicylindrical foot among the inputs: nothing to show.");
    else
      s.figure(
          svg::render(fig),
          "Revised force model F = a K Z^(n+b) for Z <= Z_t, F = a Z_t^b K Z^n beyond (Table 6), fitted to "
          "the "
          "mean curve, with its 95 % confidence band (delta method); dashed black = the paper's model with "
          "its "
          "published K, n (Table 4) and a, b (Table 5); grey = test mean +/- SD. Shaded: the foot is fully "
          "immersed and its cross-section is constant.");
  }

  // ---- Residual plots ------------------------------------------------------------------------------------
  {
    auto residual_figure = [&](bool revised) {
      svg::Figure fig;
      fig.columns = std::min<int>(3, std::max<int>(1, static_cast<int>(media.size())));
      fig.share_y = false;
      for (const std::string& m : media) {
        svg::Plot p;
        p.title = medium_title(m);
        p.x = {"Depth Z", "mm"};
        p.y = revised ? svg::Axis{"Residual, test - model", "N"} : svg::Axis{"Residual, test - model", "kPa"};
        p.x.include_zero = true;
        for (const Item& it : items) {
          if (it.medium != m) continue;
          const auto& f = revised ? it.rv : it.ps;
          if (!f) continue;
          const std::vector<double> zr = scaled(f->x, 1e3), er = scaled(f->residuals, revised ? 1.0 : 1e-3);
          // Raw residuals faint, their running mean bold: a systematic misfit shows as a bold line away from
          // 0.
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
    };
    html::Section& s = page.add_section("residuals", "Residuals");
    s.figure(svg::render(residual_figure(true)),
             "Residuals (test mean - fitted revised model) of the Table 6 fits against depth: faint = every "
             "point, "
             "bold = running mean over 15 points. A bold line away from zero (runs of one sign, a trend) "
             "means the "
             "model form misses something the noise does not explain.");
    s.figure(
        svg::render(residual_figure(false)),
        "Residuals of the pressure-sinkage fits P = K Z^n (Table 4) against depth, in kPa. Near Z = 0 the "
        "pressure of a curved foot divides by a vanishing area, so large scatter there is expected.");
    json rj = json::array();
    for (const Item& it : items) {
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
    J["residuals"] = rj;
  }

  // ---- Table 4 analogue
  // -------------------------------------------------------------------------------------
  {
    html::Table t;
    t.caption = "Table 4 analogue: P = K Z^n fitted to the mean pressure (K in MPa m^-n)";
    t.header = {"Foot",    "Medium",  "K fit [95 % CI]", "K paper", "n fit [95 % CI]",
                "n paper", "R^2 fit", "R^2 paper",       "points",  "usable"};
    json tj = json::array();
    for (const Item& it : items) {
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
      std::vector<html::Cell> r = {html::text_cell(it.label()), html::text_cell(it.medium)};
      const Mark kmark = row && K ? (in_ci(*K, row->K_Pa()) ? Mark::kGood : Mark::kBad) : Mark::kNone;
      const Mark nmark = row && n ? (in_ci(*n, row->n) ? Mark::kGood : Mark::kBad) : Mark::kNone;
      r.push_back(
          {K ? io::number::readable_interval(K->value / kMPa, K->ci95_low / kMPa, K->ci95_high / kMPa, 4)
             : "n/a",
           Mark::kNone,
           true,
           {}});
      r.push_back(row ? num_cell(row->K_MPa, 5, kmark) : html::text_cell("-"));
      r.push_back({n ? io::number::readable_interval(n->value, n->ci95_low, n->ci95_high, 4) : "n/a",
                   Mark::kNone,
                   true,
                   {}});
      r.push_back(row ? num_cell(row->n, 5, nmark) : html::text_cell("-"));
      r.push_back(num_cell(f.statistics.r2, 4));
      r.push_back(row ? num_cell(row->r2, 5) : html::text_cell("-"));
      r.push_back(detail::int_cell(f.statistics.n_points));
      r.push_back(usable_cell(f));
      t.rows.push_back(r);
      e["K"] = param_json(f, "K");
      e["n"] = param_json(f, "n");
      e["r2"] = num_json(f.statistics.r2);
      e["rmse_Pa"] = num_json(f.statistics.rmse);
      if (row && K) e["paper_K_in_ci95"] = in_ci(*K, row->K_Pa());
      if (row && n) e["paper_n_in_ci95"] = in_ci(*n, row->n);
      e["fit"] = f.to_json();
      tj.push_back(e);
    }
    t.note =
        "Green / red paper value: inside / outside the fit's 95 % confidence interval. Pressure = mean force "
        "/ "
        "exact A(Z) (points with A(Z) = 0 skipped), unweighted least squares as in the paper. Paper values: "
        "Han et "
        "al. 2020, Table 4.";
    page.add_section("table-4", "Table 4 analogue: pressure-sinkage fits").table(t);
    J["table_4"] = tj;
  }

  // ---- Table 5 analogue
  // -------------------------------------------------------------------------------------
  {
    html::Table t;
    t.caption = "Table 5 analogue: A = a Z^b fitted to the foot's exact cross-section on (0, 35 mm]";
    t.header = {"Foot",     "a fit [95 % CI] [m^(2-b)]", "a paper", "b fit [95 % CI]", "b paper", "R^2 fit",
                "R^2 paper"};
    json tj = json::array();
    for (const auto& [shape, f] : area_fits) {
      const auto fs = static_cast<geometry::FootShape>(shape);
      const auto row = models::han2020::table5(fs);
      const auto* a = find_param(f, "a");
      const auto* b = find_param(f, "b");
      std::vector<html::Cell> r = {html::text_cell(std::string(geometry::to_string(fs)))};
      r.push_back({a ? io::number::readable_interval(a->value, a->ci95_low, a->ci95_high, 4) : "n/a",
                   Mark::kNone,
                   true,
                   {}});
      r.push_back(row ? num_cell(row->a, 4, a ? (in_ci(*a, row->a) ? Mark::kGood : Mark::kBad) : Mark::kNone)
                      : html::text_cell("-"));
      r.push_back({b ? io::number::readable_interval(b->value, b->ci95_low, b->ci95_high, 4) : "n/a",
                   Mark::kNone,
                   true,
                   {}});
      r.push_back(row ? num_cell(row->b, 4, b ? (in_ci(*b, row->b) ? Mark::kGood : Mark::kBad) : Mark::kNone)
                      : html::text_cell("-"));
      r.push_back(num_cell(f.statistics.r2, 4));
      r.push_back(row ? num_cell(row->r2, 4) : html::text_cell("-"));
      t.rows.push_back(r);
      json e = {{"foot", geometry::to_string(fs)},
                {"a", param_json(f, "a")},
                {"b", param_json(f, "b")},
                {"r2", num_json(f.statistics.r2)},
                {"fit", f.to_json()}};
      if (row) e["paper"] = {{"a", row->a}, {"b", row->b}, {"r2", row->r2}};
      tj.push_back(e);
    }
    for (const auto& [shape, err] : area_errors) {
      t.rows.push_back(
          {html::text_cell(std::string(geometry::to_string(static_cast<geometry::FootShape>(shape)))),
           html::text_cell("fit failed: " + err, Mark::kBad)});
      tj.push_back({{"foot", geometry::to_string(static_cast<geometry::FootShape>(shape))}, {"error", err}});
    }
    t.note =
        "The fit uses 200 points of the exact A(Z) of the foot as docs/geometry.md derives it from the "
        "paper's "
        "two dimensions (35 mm thick, 9815 mm^2 plantar area); the paper fitted its own foot drawings. A "
        "confidence interval here measures how well a power law describes the exact shape, not measurement "
        "error. Paper values: Table 5.";
    html::Section& s = page.add_section("table-5", "Table 5 analogue: cross-section fits");
    if (t.rows.empty())
      s.paragraph("No curved foot among the inputs.");
    else
      s.table(t);
    J["table_5"] = tj;
  }

  // ---- Table 6 analogue
  // -------------------------------------------------------------------------------------
  {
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
    for (const Item& it : items) {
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
      std::vector<html::Cell> r = {html::text_cell(it.label()), html::text_cell(it.medium),
                                   html::text_cell(curved ? "a K Z^(n+b) | K A Z^n" : "K A Z^n")};
      r.push_back(
          {K ? io::number::readable_interval(K->value / kMPa, K->ci95_low / kMPa, K->ci95_high / kMPa, 4)
             : "n/a",
           Mark::kNone,
           true,
           {}});
      r.push_back({n ? io::number::readable_interval(n->value, n->ci95_low, n->ci95_high, 4) : "n/a",
                   Mark::kNone,
                   true,
                   {}});
      r.push_back(curved ? num_cell(Kp, 4) : html::text_cell("-"));
      r.push_back(num_cell(Kpp, 4));
      r.push_back(zt ? num_cell(zt->value * 1e3, 4) : html::text_cell("-"));
      r.push_back(num_cell(f.statistics.r2, 5));
      r.push_back(num_cell(f.statistics.rmse, 4));
      r.push_back(usable_cell(f));
      t.rows.push_back(r);
      e["K"] = param_json(f, "K");
      e["n"] = param_json(f, "n");
      if (curved) {
        e["a"] = param_json(f, "a");
        e["b"] = param_json(f, "b");
        e["K_prime_N_per_m^(n+b)"] = num_json(Kp);
      }
      if (zt) e["Z_t"] = param_json(f, "Z_t");
      e["K_double_prime_N_per_m^n"] = num_json(Kpp);
      e["full_area_m2"] = A;
      e["r2"] = num_json(f.statistics.r2);
      e["rmse_N"] = num_json(f.statistics.rmse);
      e["fit"] = f.to_json();
      tj.push_back(e);
    }
    t.note =
        "Curved feet: a, b fixed from the Table 5 analogue fit, Z_t fixed at the foot thickness (35 mm), K "
        "and n "
        "fitted; K'' uses the foot's full cross-section A as the paper writes (the fitted model uses a "
        "Z_t^b, "
        "which keeps it continuous at Z_t). Flat feet: F = K A Z^n.";
    page.add_section("table-6", "Table 6 analogue: revised force model").table(t);
    J["table_6"] = tj;
  }

  // ---- Model against test
  // ----------------------------------------------------------------------------------
  {
    html::Table t;
    t.caption = "Model against test: error = model - test mean force";
    t.header = {"Foot",      "Medium",   "Model", "RMSE [N]", "max |error| [N]",
                "at Z [mm]", "bias [N]", "NRMSE", "R^2"};
    for (std::size_t b = 0; b + 1 < opt.depth_band_edges_m.size(); ++b)
      t.header.push_back(detail::band_label(opt.depth_band_edges_m[b], opt.depth_band_edges_m[b + 1]) +
                         ": RMSE / bias [N]");
    json tj = json::array();
    auto add_row = [&](const Item& it, const std::string& model, const std::vector<double>& pred) {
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
    };
    for (const Item& it : items) {
      if (it.rv) {
        std::vector<double> pred;
        for (double z : it.c.depth_m) pred.push_back(calibration::evaluate(*it.rv, z));
        add_row(it, marked(*it.rv, "revised fit"), pred);
      }
      if (it.ps) {
        std::vector<double> pred;
        for (double z : it.c.depth_m) pred.push_back(fit_force(*it.ps, *it.foot, z));
        add_row(it, marked(*it.ps, "Table 4 fit x A(Z)"), pred);
      }
      if (auto pf = paper_force(it, it.c.depth_m)) add_row(it, "paper (Tables 4-6)", *pf);
      for (const auto& [k, m] : supplied_matches) {
        if (m != &it) continue;
        try {
          std::vector<double> pred;
          for (double z : it.c.depth_m) pred.push_back(fit_force(input.fits[k], *it.foot, z));
          add_row(it, fit_name(k), pred);
        } catch (const std::exception&) {
        }
      }
    }
    t.note =
        "NRMSE = RMSE / peak test force (green: <= " + io::number::readable(100 * opt.close_follow_nrmse, 3) +
        " %). R^2 = 1 - SS_res / SS_tot of the test mean. 'revised fit' = the Table 6 analogue fit; "
        "'Table 4 fit x "
        "A(Z)' = the pressure-sinkage fit times the exact area, K A(Z) Z^n; 'paper (Tables 4-6)' = "
        "Table 6 with the "
        "published Table 4 and 5 numbers.";
    page.add_section("model-vs-test", "Model against test").table(t);
    J["model_vs_test"] = tj;
  }

  // ---- Supplied fits
  // ------------------------------------------------------------------------------------------
  if (!input.fits.empty()) {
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
      std::string shape, medium;
      if (f.context.contains("foot") && f.context["foot"].is_object() &&
          f.context["foot"].contains("shape") && f.context["foot"]["shape"].is_string())
        shape = f.context["foot"]["shape"].get<std::string>();
      if (f.context.contains("medium") && f.context["medium"].is_string())
        medium = f.context["medium"].get<std::string>();
      bool matched = false;
      for (const auto& m : supplied_matches) matched |= m.first == k;
      const std::string path = k < input.fit_paths.size() ? input.fit_paths[k] : std::string();
      t.rows.push_back({html::text_cell(path), html::text_cell(f.model), html::text_cell(f.target),
                        html::text_cell(shape), html::text_cell(medium), html::text_cell(params),
                        num_cell(f.statistics.r2, 4), num_cell(f.statistics.rmse, 4),
                        usable_cell(f),
                        html::text_cell(matched ? "yes" : "no")});
      tj.push_back({{"path", path}, {"matched_curve", matched}, {"fit", f.to_json()}});
    }
    t.note =
        "A supplied fit is compared with the curve of the same foot shape and medium (context.foot.shape, "
        "context.medium); those comparisons are rows of the model-against-test table and dashed lines in "
        "Figure 14. A fit that is not usable (reason in the 'usable' column) is listed here only: it is "
        "neither drawn nor compared.";
    page.add_section("supplied-fits", "Supplied fit results").table(t);
    J["supplied_fits"] = tj;
  }

  // ---- Warnings
  // ------------------------------------------------------------------------------------------------
  {
    std::vector<std::string> warns;
    for (const Item& it : items) {
      for (const auto& w : it.rec->warnings) warns.push_back(it.long_label() + ": " + w);
      if (!it.foot)
        warns.push_back(it.long_label() + ": foot '" + it.c.meta.foot + "' unknown: plotted, not fitted");
      if (it.ps)
        for (const auto& w : it.ps->warnings)
          warns.push_back(it.long_label() + " (pressure-sinkage fit): " + w);
      if (it.rv)
        for (const auto& w : it.rv->warnings) warns.push_back(it.long_label() + " (revised fit): " + w);
      if (it.ps && !it.ps->usable())
        warns.push_back(it.long_label() + ": the pressure-sinkage fit is NOT USABLE: " + it.ps->why_not_usable());
      if (it.rv && !it.rv->usable())
        warns.push_back(it.long_label() + ": the revised fit is NOT USABLE: " + it.rv->why_not_usable());
      if (!it.ps_error.empty() && it.foot)
        warns.push_back(it.long_label() + ": pressure-sinkage fit failed: " + it.ps_error);
      if (!it.rv_error.empty() && it.foot)
        warns.push_back(it.long_label() + ": revised fit failed: " + it.rv_error);
    }
    for (std::size_t k = 0; k < input.fits.size(); ++k)
      if (!input.fits[k].usable())
        warns.push_back(fit_name(k) + " is NOT USABLE (" + input.fits[k].why_not_usable() +
                        "): listed, not drawn or compared");
    J["warnings"] = warns;
    if (!warns.empty()) page.add_section("warnings", "Warnings").bullets(warns);
  }
  return report;
}

}  // namespace terrafit::report
