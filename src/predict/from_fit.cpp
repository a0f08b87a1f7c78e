// Building a Predictor from a calibration result (FitResult or its JSON).
#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>

#include "predict_internal.h"
#include "terrafit/calibration/fit.h"
#include "terrafit/error.h"
#include "terrafit/geometry/foot_json.h"
#include "terrafit/io/csv.h"
#include "terrafit/predict.h"

namespace terrafit::predict {

using nlohmann::json;

namespace detail {

geometry::Foot foot_from_context(const json& context, const std::string& where) {
  if (!context.is_object() || !context.contains("foot"))
    throw InputError(where + ": context.foot is missing: expected {shape, thickness_m, radius_m, length_m, "
                             "width_m} (or give the foot explicitly)");
  return geometry::foot_from_json(context.at("foot"), where + ": context.foot");
}

Predictor predictor_from_fit(const calibration::FitResult& fit, const geometry::Foot* foot_override,
                             double depth_lo, double depth_hi, const PredictorOptions& options,
                             const std::string& where) {
  // A result problem, not bad input: the document is well formed but its fit must not be used (exit 1).
  if (!fit.usable())
    throw SolverError(where + ": the fit is not usable (" + fit.why_not_usable() +
                      "); refusing to predict from it (build a Predictor from ModelParameters for typed-in values)");
  ModelParameters p;
  // A joint fit over several feet sharing the sand's K and n (calibration::fit_feet_joint) is the
  // pressure-sinkage law F = K A(Z) Z^n; it predicts for whichever foot is given.
  const bool feet_joint = fit.model == models::FeetJoint::kName;
  if (feet_joint && !foot_override)
    throw InputError(where + ": a feet-joint fit describes the sand, not one foot: give the foot to predict for");
  try {
    p.model = feet_joint ? models::ModelKind::kPressureSinkage : models::model_kind_from_string(fit.model);
  } catch (const InputError& e) {
    throw InputError(where + ": " + e.what() + " (or feet-joint)");
  }
  if (p.model == models::ModelKind::kArea)
    throw InputError(where + ": the area law A = a Z^b predicts a cross-section, not a load: use a fit of a "
                             "force model (pressure-sinkage, revised or bekker)");
  const geometry::Foot context_foot =
      foot_override && (!fit.context.is_object() || !fit.context.contains("foot"))
          ? *foot_override
          : foot_from_context(fit.context, where);
  p.foot = foot_override ? *foot_override : context_foot;
  if (foot_override && p.model == models::ModelKind::kRevised &&
      (foot_override->shape != context_foot.shape ||
       std::abs(foot_override->full_area_m2() - context_foot.full_area_m2()) >
           1e-9 * context_foot.full_area_m2()))
    throw InputError(where + ": the revised model's a, b, Zt belong to the " + context_foot.name() +
                     " foot it was fitted on; it cannot predict for the " + foot_override->name() +
                     " foot (use a pressure-sinkage or bekker fit, whose K and n describe the sand)");

  const auto names = parameter_names(p.model);
  const int k = static_cast<int>(names.size());
  std::vector<int> slot_of_varying;
  for (const calibration::Parameter& q : fit.parameters) {
    const std::string qname = q.name == "Zt" ? std::string("Z_t") : q.name;
    const auto it = std::find(names.begin(), names.end(), qname);
    if (it == names.end()) {
      std::string list;
      for (auto nm : names) list += (list.empty() ? "" : ", ") + std::string(nm);
      throw InputError(where + ": parameter '" + q.name + "' is not a parameter of the " + fit.model +
                       " model (expected " + list + ")");
    }
    const int slot = static_cast<int>(it - names.begin());
    double* dst = nullptr;
    const std::string_view nm = *it;
    if (nm == "K") dst = &p.K;
    else if (nm == "n") dst = &p.n;
    else if (nm == "a") dst = &p.a;
    else if (nm == "b") dst = &p.b;
    else if (nm == "Z_t") dst = &p.zt_m;
    else if (nm == "k_c") dst = &p.k_c;
    else if (nm == "k_phi") dst = &p.k_phi;
    *dst = q.value;
    if (q.vary) slot_of_varying.push_back(slot);
  }
  if (p.model == models::ModelKind::kRevised && std::isnan(p.a) && fit.context.is_object() &&
      fit.context.contains("area_m2")) {
    const json& a = fit.context.at("area_m2");
    if (!a.is_number()) throw InputError(where + ": context.area_m2 must be a number in m^2, found " + a.dump());
    p.area_m2 = a.get<double>();
  }
  const int m = static_cast<int>(slot_of_varying.size());
  const Eigen::MatrixXd& c = fit.covariance;
  if (c.size() != 0 && (c.rows() != m || c.cols() != m))
    throw InputError(where + ": covariance is " + std::to_string(c.rows()) + " x " + std::to_string(c.cols()) +
                     ", expected " + std::to_string(m) + " x " + std::to_string(m) +
                     " (one row per varying parameter)");
  const bool usable_cov = fit.statistics.covariance_ok && c.size() != 0 && m > 0 && c.allFinite();
  if (usable_cov) {
    p.covariance.assign(static_cast<std::size_t>(k * k), 0.0);
    for (int i = 0; i < m; ++i)
      for (int j = 0; j < m; ++j)
        p.covariance[static_cast<std::size_t>(slot_of_varying[i] * k + slot_of_varying[j])] = c(i, j);
    p.dof = fit.statistics.dof;
  }
  // Residual scatter for prediction intervals: only an unweighted fit's residuals share one variance.
  const auto& st = fit.statistics;
  if (fit.sigma.empty() && st.dof > 0 && std::isfinite(st.chi2) && st.chi2 >= 0.0) {
    p.residual_sd = std::sqrt(st.chi2 / st.dof);
    p.residual_in_pressure = fit.target == "pressure_Pa";
  }
  if (std::isfinite(depth_lo) && std::isfinite(depth_hi) && depth_hi > depth_lo) {
    p.depth_min_m = std::max(0.0, depth_lo);
    p.depth_max_m = depth_hi;
  } else if (!fit.x.empty()) {
    const auto [lo, hi] = std::minmax_element(fit.x.begin(), fit.x.end());
    p.depth_min_m = std::max(0.0, *lo);
    p.depth_max_m = *hi > p.depth_min_m ? *hi : kInf;
  }
  double bed = kNaN;
  if (fit.context.is_object() && fit.context.contains("bed_depth_m")) {
    const json& b = fit.context.at("bed_depth_m");
    if (!b.is_number() || !(b.get<double>() > 0.0))
      throw InputError(where + ": context.bed_depth_m must be a depth > 0 in m, found " + b.dump());
    bed = b.get<double>();
  }
  const DepthLimit limit = model_depth_limit(p.foot, p.depth_max_m, bed);
  p.valid_depth_max_m = limit.depth_m;
  p.valid_depth_bound = limit.bound;
  std::string error;
  if (!p.IsValid(&error)) throw InputError(where + ": " + error);
  return Predictor(p, options);
}

Predictor predictor_from_json(const json& j, const geometry::Foot* foot_override, const PredictorOptions& options,
                              const std::string& where) {
  if (!j.is_object()) throw InputError(where + ": expected a fit result JSON object, found " +
                                       std::string(j.type_name()));
  calibration::FitResult fit;
  try {
    fit = calibration::FitResult::from_json(j);
  } catch (const InputError& e) {
    throw InputError(where + ": " + e.what());
  }
  double lo = kNaN, hi = kNaN;
  if (j.contains("depth_range_m")) {
    const json& r = j.at("depth_range_m");
    if (!r.is_array() || r.size() != 2)
      throw InputError(where + ": depth_range_m must be [low, high] in m, found " + r.dump());
    if (r[0].is_number() && r[1].is_number()) {
      lo = r[0].get<double>();
      hi = r[1].get<double>();
      if (!(lo >= 0.0) || !(hi > lo))
        throw InputError(where + ": depth_range_m must be [low, high] with 0 <= low < high, found " + r.dump());
    }
  }
  return predictor_from_fit(fit, foot_override, lo, hi, options, where);
}

json parse_json_text(std::string_view text, const std::string& name) {
  try {
    return json::parse(text.begin(), text.end());
  } catch (const json::exception& e) {  // parse_error, and out_of_range for a number like 1e999
    throw InputError(name + ": not valid JSON: " + e.what());
  }
}

}  // namespace detail

Predictor Predictor::from_fit(const calibration::FitResult& fit, const PredictorOptions& options) {
  return detail::predictor_from_fit(fit, nullptr, kNaN, kNaN, options, "fit result (" + fit.model + ")");
}

Predictor Predictor::from_fit(const calibration::FitResult& fit, const geometry::Foot& foot,
                              const PredictorOptions& options) {
  return detail::predictor_from_fit(fit, &foot, kNaN, kNaN, options, "fit result (" + fit.model + ")");
}

Predictor Predictor::from_json_text(std::string_view json_text, const std::string& name,
                                    const PredictorOptions& options) {
  return detail::predictor_from_json(detail::parse_json_text(json_text, name), nullptr, options, name);
}

Predictor Predictor::from_json_file(const std::string& path, const PredictorOptions& options) {
  const std::string text = io::read_file(path);
  return from_json_text(text, path, options);
}

}  // namespace terrafit::predict
