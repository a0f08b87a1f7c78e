// The comparison report's inputs as its sections see them (Items, the fits, the supplied fits' matches) and
// the helpers the sections share (see sections.h).
#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>

#include "internal.h"
#include "sections.h"
#include "terrafit/error.h"
#include "terrafit/geometry/foot_json.h"
#include "terrafit/models/han2020.h"
#include "terrafit/report/svg.h"

namespace terrafit::report::sections {

using calibration::FitResult;
using nlohmann::json;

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

namespace {

int foot_order(const Item& it) { return it.foot ? static_cast<int>(it.foot->shape) : 99; }

std::string foot_color(const Item& it, std::size_t fallback) {
  return svg::palette_color(it.foot ? static_cast<std::size_t>(it.foot->shape) : 4 + fallback);
}

}  // namespace

std::vector<Item> make_items(const ReportInput& input) {
  std::vector<Item> items;
  for (std::size_t i = 0; i < input.curves.size(); ++i) {
    Item it;
    it.index = i;
    it.rec = &input.curves[i];
    it.c = input.curves[i].combined;
    const std::string where = it.rec->path.empty() ? "curve " + std::to_string(i + 1) : it.rec->path;
    it.c.validate(where);
    if (!it.c.has_force()) throw InputError(where + ": the report needs a force column (force_N)");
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
    items.push_back(std::move(it));
  }
  std::stable_sort(items.begin(), items.end(), [](const Item& a, const Item& b) {
    if (a.medium != b.medium) return a.medium < b.medium;
    return foot_order(a) < foot_order(b);
  });
  for (std::size_t k = 0; k < items.size(); ++k) items[k].color = foot_color(items[k], k);
  return items;
}

json inputs_json(const std::vector<Item>& items) {
  std::vector<const Item*> by_index(items.size());
  for (const Item& it : items) by_index[it.index] = &it;
  json out = json::array();
  for (const Item* it : by_index)
    out.push_back({{"path", it->rec->path},
                   {"foot", it->foot_name},
                   {"medium", it->medium},
                   {"source", it->c.meta.source},
                   {"n_replicates", it->c.n_replicates},
                   {"points", it->c.size()},
                   {"warnings", it->rec->warnings}});
  return out;
}

std::vector<std::string> media_of(const std::vector<Item>& items) {
  std::vector<std::string> media;
  for (const Item& it : items)
    if (std::find(media.begin(), media.end(), it.medium) == media.end()) media.push_back(it.medium);
  return media;
}

void fit_items(std::vector<Item>& items, const calibration::ModelOptions& model) {
  for (Item& it : items) {
    if (!it.foot) {
      it.ps_error = it.rv_error = "foot '" + it.c.meta.foot + "' is not one of the paper's feet: not fitted";
      continue;
    }
    try {
      it.ps = calibration::fit_pressure_sinkage(it.c, *it.foot, model);
    } catch (const std::exception& e) {
      it.ps_error = e.what();
    }
    try {
      it.rv = calibration::fit_revised(it.c, *it.foot, model);
    } catch (const std::exception& e) {
      it.rv_error = e.what();
    }
  }
}

AreaFits fit_area_laws(const std::vector<Item>& items, const calibration::ModelOptions& model) {
  AreaFits out;
  for (const Item& it : items) {
    if (!it.curved()) continue;
    const int key = static_cast<int>(it.foot->shape);
    if (out.fits.count(key) || out.errors.count(key)) continue;
    try {
      out.fits.emplace(key, calibration::fit_area_law(*it.foot, 200, model));
    } catch (const std::exception& e) {
      out.errors[key] = e.what();
    }
  }
  return out;
}

std::vector<SuppliedMatch> match_supplied_fits(const ReportInput& input, const std::vector<Item>& items) {
  std::vector<SuppliedMatch> matches;
  for (std::size_t k = 0; k < input.fits.size(); ++k) {
    const FitResult& f = input.fits[k];
    if (f.target != "force_N" && f.target != "pressure_Pa") continue;
    if (!f.usable()) continue;  // listed (marked) in the supplied-fits table, never drawn or compared
    const auto [shape, medium] = fit_foot_and_medium(f);
    for (const Item& it : items)
      if (it.foot && it.label() == shape && it.medium == medium) matches.push_back({k, &it});
  }
  return matches;
}

std::pair<std::string, std::string> fit_foot_and_medium(const FitResult& f) {
  std::string shape, medium;
  if (f.context.contains("foot") && f.context["foot"].is_object() && f.context["foot"].contains("shape") &&
      f.context["foot"]["shape"].is_string())
    shape = f.context["foot"]["shape"].get<std::string>();
  if (f.context.contains("medium") && f.context["medium"].is_string())
    medium = f.context["medium"].get<std::string>();
  return {shape, medium};
}

std::string medium_title(const std::string& medium) {
  if (medium.empty()) return "unknown medium";
  std::string t = medium;
  std::replace(t.begin(), t.end(), '-', ' ');
  std::replace(t.begin(), t.end(), '_', ' ');
  t[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(t[0])));
  return t;
}

std::string supplied_fit_path(const ReportInput& input, std::size_t k) {
  return k < input.fit_paths.size() ? input.fit_paths[k] : std::string();
}

std::string supplied_fit_name(const ReportInput& input, std::size_t k) {
  const std::string path = supplied_fit_path(input, k);
  return "supplied " + input.fits[k].model +
         (path.empty() ? "" : " (" + std::filesystem::path(path).filename().string() + ")");
}

std::string marked(const FitResult& f, const std::string& name) {
  return f.usable() ? name : name + " (NOT USABLE)";
}

std::vector<double> predict(const FitResult& f, const std::vector<double>& z) {
  std::vector<double> y;
  for (double zi : z) y.push_back(calibration::evaluate(f, zi));
  return y;
}

std::vector<double> predict_force(const FitResult& f, const geometry::Foot& foot,
                                  const std::vector<double>& z) {
  std::vector<double> y;
  for (double zi : z) {
    const double v = calibration::evaluate(f, zi);
    y.push_back(f.target == "pressure_Pa" ? v * foot.cross_section_m2(zi) : v);
  }
  return y;
}

// The paper's model as Table 6 writes it: F = a K Z^(n+b) for Z <= 35 mm, F = K A Z^n beyond (A = the foot's
// full cross-section), K, n from Table 4 and a, b from Table 5; flat feet F = K A Z^n throughout.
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

const calibration::Parameter* find_param(const FitResult& f, const std::string& name) {
  for (const auto& p : f.parameters)
    if (p.name == name) return &p;
  return nullptr;
}

json param_json(const FitResult& f, const std::string& name) {
  const calibration::Parameter* p = find_param(f, name);
  if (!p) return nullptr;
  return {{"value", detail::num_json(p->value)},
          {"stderr", detail::num_json(p->stderr_)},
          {"ci95", {detail::num_json(p->ci95_low), detail::num_json(p->ci95_high)}},
          {"unit", p->unit},
          {"vary", p->vary}};
}

svg::Plot depth_plot(const std::string& title, svg::Axis y, bool y_from_zero) {
  svg::Plot p;
  p.title = title;
  p.x = {"Depth Z", "mm"};
  p.y = std::move(y);
  p.x.include_zero = true;
  p.y.include_zero = y_from_zero;
  return p;
}

svg::Series sd_band(const std::string& name, const std::vector<double>& x, const std::vector<double>& y,
                    const std::vector<double>& sd, const std::string& color, double opacity) {
  std::vector<double> lo(y.size()), hi(y.size());
  for (std::size_t i = 0; i < y.size(); ++i) {
    lo[i] = y[i] - sd[i];
    hi[i] = y[i] + sd[i];
  }
  return svg::Series::band(name, x, lo, hi, color, opacity);
}

}  // namespace terrafit::report::sections
