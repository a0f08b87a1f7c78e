// `terrafit predict`: sinkage under a load, load at a depth, tables over a range, and the static stance helper,
// from the bundled terrain library (--terrain/--foot) or a fit result (--fit). Equations: docs/predict.md.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "command.h"
#include "read_flags.h"
#include "terrafit/calibration/fit.h"
#include "terrafit/error.h"
#include "terrafit/geometry/foot_json.h"
#include "terrafit/io/csv.h"
#include "terrafit/io/json_input.h"
#include "terrafit/io/number_format.h"
#include "terrafit/io/output_set.h"
#include "terrafit/predict.h"
#include "terrafit/predict/terrain.h"

namespace terrafit::cli {
namespace {

using nlohmann::json;

struct PredictCliOptions {
  std::string terrain, library, fit;
  FootFlags foot;
  std::vector<double> loads, depths;
  std::string load_range, depth_range;
  double robot_mass_kg = predict::kNaN, robot_weight_N = predict::kNaN;
  int feet = 4;
  double load_factor = 1.0;
  double sinkage_limit_m = predict::kNaN;
  double confidence = 0.95;
  std::string interval = "confidence";
  std::string json_out;
};

std::vector<double> parse_range(const std::string& text, const char* what) {
  double v[3];
  char tail = 0;
  if (std::sscanf(text.c_str(), "%lf:%lf:%lf%c", &v[0], &v[1], &v[2], &tail) != 3)
    throw InputError(std::string(what) + ": expected lo:hi:step (three numbers), found '" + text + "'");
  if (!(v[0] >= 0) || !(v[1] >= v[0]) || !(v[2] > 0) || !std::isfinite(v[1]))
    throw InputError(std::string(what) + ": need 0 <= lo <= hi and step > 0, found '" + text + "'");
  const double count = std::floor((v[1] - v[0]) / v[2] * (1 + 1e-12)) + 1;
  if (count > 100000) throw InputError(std::string(what) + ": more than 100000 rows, found '" + text + "'");
  std::vector<double> out;
  for (int i = 0; i < static_cast<int>(count); ++i) out.push_back(v[0] + i * v[2]);
  return out;
}

void check_value(double v, const char* what) {
  if (!(v >= 0.0) || !std::isfinite(v))
    throw InputError(std::string(what) + ": expected a finite number >= 0, found " + std::to_string(v));
}

json interval(const predict::Prediction& p) {
  return p.has_interval() ? json::array({p.low, p.high}) : json::array({nullptr, nullptr});
}

json num_or_null(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

std::string mm(double z) { return io::number::fixed(z * 1e3, 3) + " mm"; }
std::string newton(double f) { return io::number::significant(f, 4) + " N"; }
// Interval text, e.g. "(95 % CI 1.000 .. 2.000 mm)"; kind is "CI" (confidence) or "PI" (prediction).
std::string ci_mm(const predict::Prediction& p, double level, const std::string& kind) {
  if (!p.has_interval()) return "(no interval: the fit has no usable covariance or residual scatter)";
  return "(" + io::number::significant(level * 100, 6) + " % " + kind + " " +
         io::number::fixed(p.low * 1e3, 3) + " .. " + mm(p.high) + ")";
}
std::string ci_n(const predict::Prediction& p, double level, const std::string& kind) {
  if (!p.has_interval()) return "(no interval: the fit has no usable covariance or residual scatter)";
  return "(" + io::number::significant(level * 100, 6) + " % " + kind + " " +
         io::number::significant(p.low, 4) + " .. " + newton(p.high) + ")";
}

int run_predict(const PredictCliOptions& o) {
  predict::PredictorOptions po;
  po.confidence = o.confidence;
  po.interval = predict::interval_kind_from_string(o.interval);
  const std::string kind = po.interval == predict::IntervalKind::kPrediction ? "PI" : "CI";
  std::string error;
  if (!po.IsValid(&error)) throw InputError("--confidence: " + error);
  io::OutputSet outputs;  // checked before any work (docs/robustness.md)
  outputs.add_file(o.json_out, "--json");
  // ---- Which model ----
  if (!o.fit.empty() && !o.terrain.empty()) throw InputError("give either --fit FIT.json or --terrain NAME, not both");
  // The foot: --foot NAME (the paper's foot, at --foot-scale), with dimensions, or --foot-json.
  const std::optional<geometry::Foot> foot = o.foot.from_options();
  if (!foot && o.foot.scale() > 0) throw InputError("--foot-scale scales the paper's foot: give --foot NAME with it");
  // A foot other than the paper's full-size one (the terrain library's feet).
  const bool other_foot = foot && (o.foot.dimensioned() || !o.foot.foot_json.empty() || o.foot.scale() > 0);
  std::optional<predict::Predictor> pred;
  std::string source, medium;
  std::vector<std::string> fit_warnings;
  if (!o.fit.empty()) {
    const std::string text = io::read_file(o.fit);
    // Parsed here first, so a document that is not JSON (or holds 1e999) is reported with its file, line, column.
    const json doc = io::parse_json(text, o.fit);
    if (!foot) {
      pred = predict::Predictor::from_json_text(text, o.fit, po);
    } else {
      calibration::FitResult fit;
      try {
        fit = calibration::FitResult::from_json(doc);
      } catch (const InputError& e) {
        throw InputError(o.fit + ": " + e.what());
      }
      pred = predict::Predictor::from_fit(fit, *foot, po);
    }
    // The fit's own warnings (already validated as a document above).
    if (doc.contains("warnings") && doc.at("warnings").is_array())
      for (const json& w : doc.at("warnings"))
        if (w.is_string()) fit_warnings.push_back(w.get<std::string>());
    source = o.fit;
  } else {
    if (o.terrain.empty())
      throw InputError("no model: give --terrain NAME --foot SHAPE (bundled library; `terrafit terrain list`) or "
                       "--fit FIT.json");
    if (!foot)
      throw InputError("--terrain needs --foot (hemispherical, semicylindrical, rectangular or circular)");
    const predict::TerrainLibrary lib = o.library.empty() ? predict::TerrainLibrary::load_bundled(po)
                                                          : predict::TerrainLibrary::load(o.library, po);
    const predict::TerrainEntry& e = lib.find(o.terrain, foot->name());
    // The library's model of that shape; for another foot of the shape, the same fit carried to it
    // (Predictor::from_fit with the foot, docs/predict.md).
    if (other_foot)
      pred = predict::Predictor::from_fit(calibration::FitResult::from_json(e.fit), *foot, po);
    else
      pred = e.predictor;
    medium = e.medium;
    fit_warnings = e.warnings;
    source = lib.path();
  }
  const predict::Predictor& p = *pred;
  const auto& mp = p.parameters();

  // ---- Queries ----
  std::vector<double> loads = o.loads, depths = o.depths;
  for (double f : loads) check_value(f, "--load [N]");
  for (double z : depths) check_value(z, "--depth [m]");
  if (!o.load_range.empty()) {
    const auto r = parse_range(o.load_range, "--load-range [N]");
    loads.insert(loads.end(), r.begin(), r.end());
  }
  if (!o.depth_range.empty()) {
    const auto r = parse_range(o.depth_range, "--depth-range [m]");
    depths.insert(depths.end(), r.begin(), r.end());
  }
  const bool has_mass = !std::isnan(o.robot_mass_kg), has_weight = !std::isnan(o.robot_weight_N);
  if (has_mass && has_weight) throw InputError("give --robot-mass or --robot-weight, not both");
  if (has_mass) check_value(o.robot_mass_kg, "--robot-mass [kg]");
  if (has_weight) check_value(o.robot_weight_N, "--robot-weight [N]");
  const bool has_limit = !std::isnan(o.sinkage_limit_m);
  if (has_limit) check_value(o.sinkage_limit_m, "--sinkage-limit [m]");
  if (o.feet < 1) throw InputError("--feet: expected at least 1 foot in stance, found " + std::to_string(o.feet));
  predict::StanceOptions so;
  so.load_factor = o.load_factor;
  if (!so.IsValid(&error)) throw InputError("--load-factor: " + error);
  if (loads.empty() && depths.empty() && !has_mass && !has_weight && !has_limit)
    throw InputError("nothing to predict: give --load N, --depth M, --load-range, --depth-range, --robot-mass/"
                     "--robot-weight (with --feet) or --sinkage-limit");

  const double level = p.confidence();
  std::cout << p.describe() << "\n";
  std::cout << "source " << source << (medium.empty() ? "" : ", medium " + medium) << "; fitted depths "
            << mm(mp.depth_min_m) << " .. " << mm(mp.depth_max_m) << "\n";
  json out = {{"source", source}, {"model", std::string(models::to_string(mp.model))}, {"foot", mp.foot.name()},
              {"foot_geometry", geometry::foot_to_json(mp.foot)},
              {"description", p.describe()}, {"confidence", level}, {"interval_kind", o.interval},
              {"fitted_depth_range_m", {mp.depth_min_m, num_or_null(mp.depth_max_m)}},
              {"model_range", {{"max_depth_m", num_or_null(mp.valid_depth_max_m)},
                               {"bound", std::string(predict::to_string(mp.valid_depth_bound))},
                               {"text", p.describe_range()}}}};
  if (!medium.empty()) out["medium"] = medium;
  out["fit_warnings"] = fit_warnings;
  for (const std::string& w : fit_warnings) std::cerr << "terrafit: note: the fit warns: " << w << "\n";
  json preds = json::array();
  bool any_extrapolated = false, any_failed = false;
  bool any_beyond = false;
  auto note = [&](const predict::Prediction& r) -> std::string {
    const bool beyond = r.status == predict::Status::kBeyondRange;
    any_beyond |= beyond;
    any_extrapolated |= r.extrapolated && !beyond;
    any_failed |= !r.ok() && !beyond;
    if (beyond) return " (it holds " + p.describe_range() + ")";
    return r.extrapolated ? "  EXTRAPOLATED " + mm(r.beyond_fitted_m) + " outside the fitted depths" : "";
  };
  // The answer with its interval, or "beyond the model's range" (no number).
  auto depth_text = [&](const predict::Prediction& r) {
    return r.status == predict::Status::kBeyondRange ? std::string("beyond the model's range")
                                                     : mm(r.value) + " " + ci_mm(r, level, kind);
  };
  auto load_text = [&](const predict::Prediction& r) {
    return r.status == predict::Status::kBeyondRange ? std::string("beyond the model's range")
                                                     : newton(r.value) + " " + ci_n(r, level, kind);
  };
  auto flag = [](const predict::Prediction& r) {
    return r.status == predict::Status::kBeyondRange ? "beyond-range" : r.extrapolated ? "extrapolated" : "";
  };

  const bool table_loads = loads.size() > 1, table_depths = depths.size() > 1;
  if (table_loads) std::printf("%12s %12s %12s %12s %14s  %s\n", "load_N", "depth_mm", "low_mm", "high_mm",
                               "stiffness_N/mm", "flag");
  for (double f : loads) {
    const predict::Prediction z = p.depth_for_load(f);
    const predict::Prediction s = p.stiffness(z.value);
    if (table_loads)
      std::printf("%12.5g %12.4f %12.4f %12.4f %14.5g  %s\n", f, z.value * 1e3, z.low * 1e3, z.high * 1e3,
                  s.value * 1e-3, flag(z));
    else
      std::cout << "load " << newton(f) << " -> sinkage " << depth_text(z) << note(z) << "\n";
    note(z);
    preds.push_back({{"load_N", f}, {"depth_m", num_or_null(z.value)}, {"depth_interval_m", interval(z)},
                     {"stiffness_N_per_m", num_or_null(s.value)}, {"extrapolated", z.extrapolated},
                     {"beyond_fitted_m", num_or_null(z.beyond_fitted_m)},
                     {"status", std::string(predict::to_string(z.status))}});
  }
  if (table_depths) std::printf("%12s %12s %12s %12s %14s  %s\n", "depth_mm", "load_N", "low_N", "high_N",
                                "stiffness_N/mm", "flag");
  for (double zq : depths) {
    const predict::Prediction f = p.load_at_depth(zq);
    const predict::Prediction s = p.stiffness(zq);
    if (table_depths)
      std::printf("%12.4f %12.5g %12.5g %12.5g %14.5g  %s\n", zq * 1e3, f.value, f.low, f.high, s.value * 1e-3,
                  flag(f));
    else
      std::cout << "depth " << mm(zq) << " -> load " << load_text(f) << ", stiffness " << s.value * 1e-3 << " N/mm"
                << note(f) << "\n";
    note(f);
    preds.push_back({{"depth_m", zq}, {"load_N", num_or_null(f.value)}, {"load_interval_N", interval(f)},
                     {"stiffness_N_per_m", num_or_null(s.value)}, {"stiffness_interval_N_per_m", interval(s)},
                     {"extrapolated", f.extrapolated}, {"beyond_fitted_m", num_or_null(f.beyond_fitted_m)},
                     {"status", std::string(predict::to_string(f.status))}});
  }
  out["predictions"] = preds;
  if (preds.size() == 1)
    for (auto it = preds[0].begin(); it != preds[0].end(); ++it) out[it.key()] = it.value();

  if (has_mass || has_weight) {
    const double weight = has_mass ? o.robot_mass_kg * so.gravity_m_s2 : o.robot_weight_N;
    const predict::StanceResult r = predict::stance_sinkage(p, weight, o.feet, so);
    std::cout << "stance: robot weight " << newton(weight) << " on " << o.feet << " feet (load factor "
              << o.load_factor << ") -> " << newton(r.load_per_foot_N) << " per foot, sinkage "
              << depth_text(r.sinkage) << note(r.sinkage) << "\n";
    json st = {{"robot_weight_N", weight}, {"robot_mass_kg", weight / so.gravity_m_s2}, {"feet_in_stance", o.feet},
               {"load_factor", o.load_factor}, {"gravity_m_s2", so.gravity_m_s2},
               {"load_per_foot_N", r.load_per_foot_N}, {"depth_m", num_or_null(r.sinkage.value)},
               {"depth_interval_m", interval(r.sinkage)}, {"extrapolated", r.sinkage.extrapolated},
               {"status", std::string(predict::to_string(r.sinkage.status))}};
    out["stance"] = st;
    if (preds.empty()) {
      out["load_N"] = r.load_per_foot_N;
      out["depth_m"] = st["depth_m"];
      out["depth_interval_m"] = st["depth_interval_m"];
      out["extrapolated"] = r.sinkage.extrapolated;
    }
  }
  if (has_limit) {
    const predict::StanceCapacity c = predict::stance_capacity(p, o.sinkage_limit_m, o.feet, so);
    const auto& w = c.max_robot_weight_N;
    std::cout << "capacity: sinkage <= " << mm(o.sinkage_limit_m) << " on " << o.feet << " feet -> ";
    if (w.status == predict::Status::kBeyondRange)
      std::cout << "beyond the model's range" << note(w) << "\n";
    else
      std::cout << "at most " << newton(c.max_load_per_foot_N) << " per foot, robot weight " << load_text(w) << " = "
                << c.max_robot_mass_kg << " kg" << note(w) << "\n";
    out["capacity"] = {{"sinkage_limit_m", o.sinkage_limit_m}, {"feet_in_stance", o.feet},
                       {"load_factor", o.load_factor}, {"max_load_per_foot_N", num_or_null(c.max_load_per_foot_N)},
                       {"max_robot_weight_N", num_or_null(w.value)}, {"max_robot_weight_interval_N", interval(w)},
                       {"max_robot_mass_kg", num_or_null(c.max_robot_mass_kg)}, {"extrapolated", w.extrapolated},
                       {"status", std::string(predict::to_string(w.status))}};
  }
  if (any_extrapolated)
    std::cerr << "terrafit: warning: some answers lie outside the fitted depth range " << mm(mp.depth_min_m) << " .. "
              << mm(mp.depth_max_m) << ": they are extrapolations of the model\n";
  if (!o.json_out.empty()) {
    outputs.stage(o.json_out, json_text(out));
    outputs.commit();
    std::cout << "wrote " << o.json_out << "\n";
  }
  if (any_beyond) {
    std::cerr << "terrafit: an answer lies beyond the model's range (it holds " << p.describe_range()
              << "): no number given for it\n";
    return kExitSolver;
  }
  if (any_failed) {
    std::cerr << "terrafit: a prediction did not converge (see status in the output)\n";
    return kExitSolver;
  }
  return kExitOk;
}

const bool registered = register_command(
    "predict", "Sinkage under a load, load at a depth, stance sinkage and capacity from a calibrated model",
    [](CLI::App& sub) {
      auto o = std::make_shared<PredictCliOptions>();
      sub.add_option("--terrain", o->terrain, "medium in the terrain library, e.g. quartz-sand-2");
      add_foot_flags(sub, o->foot, {.foot_default = "with --fit: default the fit's own foot",
                                    .scale_default = "",
                                    .scale_alias = false,
                                    .shape_only = false});
      sub.add_option("--library", o->library, "terrain library JSON (default: the bundled one)");
      sub.add_option("--fit", o->fit, "fit result JSON written by `terrafit fit` (instead of --terrain)");
      sub.add_option("--load", o->loads, "vertical load per foot [N] -> sinkage (repeatable)");
      sub.add_option("--depth", o->depths, "sinkage depth [m] -> load and stiffness (repeatable)");
      sub.add_option("--load-range", o->load_range, "table over loads lo:hi:step [N]");
      sub.add_option("--depth-range", o->depth_range, "table over depths lo:hi:step [m]");
      sub.add_option("--robot-mass", o->robot_mass_kg, "stance: robot mass [kg]");
      sub.add_option("--robot-weight", o->robot_weight_N, "stance: robot weight [N]");
      sub.add_option("--feet", o->feet, "stance: feet on the ground")->capture_default_str();
      sub.add_option("--load-factor", o->load_factor, "stance: factor >= 1 on the per-foot load")
          ->capture_default_str();
      sub.add_option("--sinkage-limit", o->sinkage_limit_m, "capacity: largest allowed sinkage [m]");
      sub.add_option("--confidence", o->confidence, "level of the intervals")->capture_default_str();
      sub.add_option("--interval", o->interval,
                     "confidence (parameter uncertainty of the mean curve) or prediction (plus the fit's residual "
                     "scatter)")
          ->capture_default_str();
      sub.add_option("--json", o->json_out, "write every number to this JSON file");
      sub.footer(
          "Units: loads in N, depths in m (printed in mm). Intervals: delta method from the fit's covariance.\n"
          "Exit codes: 0 answered (extrapolations beyond the fitted depths are flagged and warned about),\n"
          "1 the fit is not usable, an inversion did not converge or an answer lies beyond the model's range\n"
          "(the foot's height, the deepest fitted depth or the bed: docs/predict.md), 2 bad input.\n"
          "Examples:\n"
          "  terrafit predict --terrain quartz-sand-2 --foot hemispherical --load 20\n"
          "  terrafit predict --terrain quartz-sand-1 --foot circular --load-range 5:60:5 --json table.json\n"
          "  terrafit predict --terrain quartz-sand-2 --foot circular --robot-mass 12 --feet 4 --sinkage-limit 0.015\n"
          "  terrafit predict --fit fit.json --depth 0.02 --interval prediction\n"
          "  terrafit predict --fit fit.json --foot circular --diameter 0.08 --load 30\n"
          "  terrafit terrain list");
      return Runner([o] { return run_predict(*o); });
    });

}  // namespace
}  // namespace terrafit::cli
