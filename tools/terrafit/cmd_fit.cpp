// terrafit fit: calibrate one of the paper's models on a force-depth CSV and print the lmfit-style report.
#include <algorithm>
#include <cmath>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <sstream>

#include "command.h"
#include "read_flags.h"
#include "terrafit/calibration/fit.h"
#include "terrafit/error.h"
#include "terrafit/geometry/foot_json.h"
#include "terrafit/io/csv.h"
#include "terrafit/io/output_set.h"

namespace {

struct FitArgs {
  std::vector<std::string> data;  // one curve CSV; several only for --model bekker (one plate each)
  terrafit::cli::FootFlags foot;
  std::string model = "pressure-sinkage";
  std::string json;
  std::string weights = "none";
  std::string loss = "none";
  double loss_scale = 0.0;
  std::string zt;               // "" = foot thickness, "auto", or a depth in m
  std::string plate_column;
  bool absolute_sigma = false;
  bool joint = false;
  std::string replicate;        // fit this replicate alone instead of the mean
  bool brief = false;
  terrafit::io::ReadOptions read;
};

std::vector<std::string> split_csv_line(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  for (std::string c; std::getline(ss, c, ',');) {
    while (!c.empty() && (c.back() == '\r' || c.back() == ' ')) c.pop_back();
    while (!c.empty() && c.front() == ' ') c.erase(c.begin());
    out.push_back(c);
  }
  return out;
}

// Reads a numeric per-replicate column (e.g. plate_diameter_m) from the raw CSV: replicate id -> value.
// The replicate column is `trial` or `replicate`; the value must be constant within a replicate.
std::map<std::string, double> replicate_column(const std::string& path, const std::string& column) {
  std::istringstream in(terrafit::io::read_file(path));
  std::string line;
  long lineno = 0;
  std::vector<std::string> head;
  while (std::getline(in, line)) {
    ++lineno;
    if (lineno == 1 && line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);
    if (line.empty() || line[0] == '#') continue;
    head = split_csv_line(line);
    break;
  }
  const auto find = [&](const std::string& n) -> long {
    for (std::size_t i = 0; i < head.size(); ++i)
      if (head[i] == n) return static_cast<long>(i);
    return -1;
  };
  long ir = find("trial");
  if (ir < 0) ir = find("replicate");
  const long iv = find(column);
  if (iv < 0) throw terrafit::InputError(path, lineno, column, "plate column not found in the header");
  std::map<std::string, double> out;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.empty() || line == "\r" || line[0] == '#') continue;
    const auto cells = split_csv_line(line);
    if (static_cast<long>(cells.size()) <= std::max(ir, iv))
      throw terrafit::InputError(path, lineno, column, "row has too few cells");
    const std::string id = ir >= 0 ? cells[static_cast<std::size_t>(ir)] : "";
    double v = 0;
    try {
      std::size_t used = 0;
      v = std::stod(cells[static_cast<std::size_t>(iv)], &used);
      if (used != cells[static_cast<std::size_t>(iv)].size() || !std::isfinite(v)) throw std::invalid_argument("x");
    } catch (const std::exception&) {
      throw terrafit::InputError(path, lineno, column, "expected a number, found '" +
                                                          cells[static_cast<std::size_t>(iv)] + "'");
    }
    auto it = out.find(id);
    if (it != out.end() && it->second != v)
      throw terrafit::InputError(path, lineno, column, "value changes within replicate '" + id + "'");
    out[id] = v;
  }
  return out;
}

int run_fit(const FitArgs& a) {
  namespace tc = terrafit::calibration;
  const auto kind = terrafit::models::model_kind_from_string(a.model);
  tc::ModelOptions mo;
  mo.fit.weights = tc::weight_kind_from_string(a.weights);
  mo.fit.loss = tc::loss_kind_from_string(a.loss);
  mo.fit.loss_scale = a.loss_scale;
  mo.fit.absolute_sigma = a.absolute_sigma;
  std::string why;
  if (!mo.fit.IsValid(&why)) throw terrafit::InputError("options: " + why);
  if (a.zt == "auto") {
    mo.zt_mode = tc::ZtMode::kAuto;
  } else if (!a.zt.empty()) {
    std::size_t used = 0;
    double v = std::nan("");
    try {
      v = std::stod(a.zt, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != a.zt.size() || !(v > 0) || !std::isfinite(v))
      throw terrafit::InputError("--zt: expected 'auto' or a positive depth in m, found '" + a.zt + "'");
    mo.zt_m = v;
  }
  // --joint fits every replicate together; --replicate fits one alone: together, the report would name a
  // replicate the fit did not use alone.
  if (a.joint && !a.replicate.empty())
    throw terrafit::InputError("--joint fits all replicates together and --replicate fits one alone: give one of them");
  if (a.joint && kind != terrafit::models::ModelKind::kPressureSinkage)
    throw terrafit::InputError("--joint: expected --model pressure-sinkage (the only model with a joint fit), found '" +
                               a.model + "'");
  terrafit::io::OutputSet outputs;  // checked before the fit (docs/robustness.md)
  outputs.add_file(a.json, "--json");
  a.foot.check();  // a conflicting foot is refused before any file is read
  if (a.data.size() > 1 && kind != terrafit::models::ModelKind::kBekker)
    throw terrafit::InputError("several curve files are fitted together only by --model bekker (one plate each); "
                               "--model " + a.model + " fits one file");
  std::vector<terrafit::Recording> recs;
  for (const std::string& path : a.data) {
    recs.push_back(terrafit::io::read_curve_csv(path, a.read));
    for (const auto& w : recs.back().warnings) std::cerr << "terrafit: note: " << w << "\n";
  }
  const terrafit::Recording& rec = recs.front();
  std::vector<std::string> warnings;
  for (const auto& r : recs) warnings.insert(warnings.end(), r.warnings.begin(), r.warnings.end());

  tc::FitResult fit;
  if (kind == terrafit::models::ModelKind::kBekker) {
    std::vector<terrafit::Curve> curves;
    std::vector<double> widths;
    if (!a.plate_column.empty()) {
      // The plate size of each replicate from a column of the file(s).
      if (a.foot.named() || a.foot.dimensioned() || a.foot.scale() > 0)
        throw terrafit::InputError("--plate-column gives the plates' sizes: it does not combine with the foot options");
      // A diameter column is halved: Bekker's b of a circular plate is its radius (docs/models.md).
      const bool diameter = a.plate_column.find("diameter") != std::string::npos;
      for (std::size_t i = 0; i < recs.size(); ++i) {
        const auto plates = replicate_column(a.data[i], a.plate_column);
        for (const auto& c : recs[i].replicates) {
          auto it = plates.find(c.replicate);
          if (it == plates.end())
            throw terrafit::InputError(a.data[i], 0, a.plate_column, "no plate size for replicate '" + c.replicate + "'");
          curves.push_back(c);
          widths.push_back(diameter ? it->second / 2 : it->second);
        }
      }
      fit.context["plate_column"] = a.plate_column;
    } else {
      // The plate of each replicate: the foot options (the same plate for every file), else its own metadata:
      // a per-replicate plate_diameter_m column, the file's `# foot_json:`, or `# foot:` at `# foot_scale:`.
      nlohmann::json feet = nlohmann::json::array();
      for (std::size_t i = 0; i < recs.size(); ++i) {
        const std::optional<terrafit::geometry::Foot> given =
            a.foot.named() ? std::optional(a.foot.for_curve(recs[i].combined.meta, a.data[i])) : std::nullopt;
        for (terrafit::Curve c : recs[i].replicates) {
          const terrafit::geometry::Foot plate = given ? *given : a.foot.for_curve(c.meta, a.data[i]);
          const double b = terrafit::geometry::bekker_plate_width_m(plate);
          feet.push_back({{"file", a.data[i]}, {"replicate", c.replicate},
                          {"foot", terrafit::geometry::foot_to_json(plate)}, {"b_m", b}});
          if (!c.has_pressure()) {
            // Pressure from the force on the plate's sole (flat plates: constant area).
            c.pressure_Pa.clear();
            for (double f : c.force_N) c.pressure_Pa.push_back(f / plate.full_area_m2());
            if (!c.sd_N.empty()) {
              c.sd_Pa.clear();
              for (double sd : c.sd_N) c.sd_Pa.push_back(sd / plate.full_area_m2());
            }
          }
          if (recs.size() > 1) c.replicate = a.data[i] + ":" + (c.replicate.empty() ? "mean" : c.replicate);
          curves.push_back(std::move(c));
          widths.push_back(b);
        }
      }
      if (std::all_of(widths.begin(), widths.end(), [&](double b) { return b == widths.front(); }))
        throw terrafit::InputError(
            "--model bekker separates k_c from k_phi only with plates of at least two sizes, and every curve here "
            "has the plate of b = " + std::to_string(widths.front()) + " m: give --plate-column COLUMN (a size per "
            "replicate) or several files, each with its own plate ('# foot:' / '# foot_json:' metadata)");
      fit.context["plates"] = feet;
    }
    const nlohmann::json ctx = fit.context;
    fit = tc::fit_bekker(curves, widths, mo);
    for (auto it = ctx.begin(); it != ctx.end(); ++it) fit.context[it.key()] = it.value();
  } else {
    // The foot: the options (dimensions, JSON or the paper's foot at --foot-scale), else the curve's own
    // metadata (`# foot:`, `# foot_json:`, `# foot_scale:`), as DEM curves written by `terrafit simulate` carry it.
    if (!a.foot.named() && !terrafit::geometry::foot_from_metadata(rec.combined.meta, a.data.front()))
      throw terrafit::InputError(a.data.front(), 0, "", "--foot NAME is required for --model " + a.model +
                                                            " (the file has no '# foot:' line)");
    const terrafit::geometry::Foot foot = a.foot.for_curve(rec.combined.meta, a.data.front());
    const terrafit::Curve* curve = &rec.combined;
    if (!a.replicate.empty()) {
      curve = nullptr;
      std::string ids;
      for (const auto& c : rec.replicates) {
        if (c.replicate == a.replicate) curve = &c;
        ids += (ids.empty() ? "" : ", ") + c.replicate;
      }
      if (!curve)
        throw terrafit::InputError(a.data.front(), 0, "replicate", "no replicate '" + a.replicate + "' (found: " + ids + ")");
    }
    if (a.joint)
      fit = tc::fit_replicates_joint(rec.replicates, foot, mo);
    else
      fit = tc::fit_model(kind, *curve, foot, mo);
    if (!a.replicate.empty()) fit.context["replicate"] = a.replicate;
    // The paper foot's scale when the foot is one (a foot given by its dimensions has none).
    if (!a.foot.dimensioned() && a.foot.foot_json.empty() && !rec.combined.meta.extra.count("foot_json"))
      fit.context["foot_scale"] = a.foot.scale() > 0 ? a.foot.scale()
                                                     : terrafit::geometry::foot_scale_from_metadata(
                                                           rec.combined.meta, 1.0, a.data.front());
  }
  if (a.data.size() == 1)
    fit.context["data_file"] = a.data.front();
  else
    fit.context["data_files"] = a.data;
  fit.context["read_warnings"] = warnings;
  std::cout << (a.brief ? fit.brief_report() : fit.full_report());
  if (!a.json.empty()) {
    outputs.stage(a.json, terrafit::cli::json_text(fit.to_json()));
    outputs.commit();
  }
  if (!fit.usable()) {
    std::cerr << "terrafit: the fit is not usable: " << fit.why_not_usable() << "\n";
    return terrafit::cli::kExitSolver;
  }
  return terrafit::cli::kExitOk;
}

const bool registered = terrafit::cli::register_command(
    "fit", "Fit a model (" + terrafit::models::model_kind_names() + ") to a force-depth CSV", [](CLI::App& sub) {
      auto a = std::make_shared<FitArgs>();
      sub.add_option("data", a->data,
                     "curve CSV (units in the header, e.g. depth_mm, force_N); several with --model bekker, one "
                     "plate each")
          ->required();
      terrafit::cli::add_foot_flags(sub, a->foot,
                                    {.foot_default = "default: the file's '# foot:' line",
                                     .scale_default = "default: the file's '# foot_scale:', else 1",
                                     .scale_alias = true,
                                     .shape_only = false});
      sub.add_option("--model", a->model, terrafit::models::model_kind_names(" | "))
          ->capture_default_str();
      sub.add_option("--json", a->json, "also write the result as JSON (atomically; input of later commands)");
      sub.add_option("--weights", a->weights, "none | sd (1/sigma^2 from the SD column)")->capture_default_str();
      sub.add_flag("--absolute-sigma", a->absolute_sigma, "with --weights sd: SDs are absolute (no rescaling)");
      sub.add_option("--loss", a->loss, "none | huber | cauchy")->capture_default_str();
      sub.add_option("--loss-scale", a->loss_scale, "robust loss scale in residual units (0 = from the MAD)")
          ->check(terrafit::cli::kNonNegative);
      sub.add_option("--zt", a->zt, "revised model breakpoint: auto (profile + refine) or a depth in m "
                                    "(default: the foot's thickness)");
      sub.add_option("--plate-column", a->plate_column,
                     "bekker: per-replicate plate size column [m] (a '*diameter*' column is halved to the radius); "
                     "without it each file's plate is its foot (the foot options or the file's '# foot:')");
      sub.add_flag("--joint", a->joint, "pressure-sinkage: fit all replicates jointly instead of their mean");
      sub.add_option("--replicate", a->replicate, "fit this replicate (trial) alone instead of the replicates' mean");
      sub.add_flag("--brief", a->brief, "one-line report");
      terrafit::cli::add_read_flags(sub, a->read);
      sub.footer(
          "Exit codes: 0 usable fit, 1 fit not usable (no convergence, singular covariance, parameter at a bound,\n"
          "R^2 < 0, exponent n <= 0 or a load not rising with depth: docs/statistics.md;\n"
          "the report and JSON are still written), 2 bad input.\n"
          "Examples:\n"
          "  terrafit fit test_data/han2020/circular_quartz-sand-2.csv --foot circular --model pressure-sinkage\n"
          "  terrafit fit test_data/han2020/hemispherical_quartz-sand-1.csv --foot hemispherical --model revised \\\n"
          "      --zt auto --json fit.json\n"
          "  terrafit fit test_data/han2020/semicylindrical_quartz-sand-3.csv --foot semicylindrical --model area\n"
          "  terrafit fit plates.csv --model bekker --plate-column plate_diameter_m --loss huber\n"
          "  terrafit fit plate60.csv plate80.csv plate100.csv --model bekker   # each file's '# foot:' plate\n"
          "  terrafit fit plate.csv --foot circular --diameter 0.08 --model pressure-sinkage\n"
          "  terrafit fit dem_circular.csv --foot circular --foot-scale 0.25\n"
          "  terrafit fit plates.csv --foot circular --replicate force-displacement_4 --brief");
      return terrafit::cli::Runner([a] { return run_fit(*a); });
    });

}  // namespace
