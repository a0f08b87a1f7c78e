// Private helpers of the predict module (not installed).
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "terrafit/calibration/fit.h"
#include "terrafit/predict.h"

namespace terrafit::predict::detail {

// Foot from a fit's context.foot ({shape, thickness_m, radius_m, length_m, width_m} or a paper foot name).
geometry::Foot foot_from_context(const nlohmann::json& context, const std::string& where);
// depth_lo/hi: fitted depth range [m] (NaN = take it from fit.x). `where` prefixes error messages.
Predictor predictor_from_fit(const calibration::FitResult& fit, const geometry::Foot* foot_override,
                             double depth_lo, double depth_hi, const PredictorOptions& options,
                             const std::string& where);
Predictor predictor_from_json(const nlohmann::json& j, const geometry::Foot* foot_override,
                              const PredictorOptions& options, const std::string& where);
nlohmann::json parse_json_text(std::string_view text, const std::string& name);

}  // namespace terrafit::predict::detail
