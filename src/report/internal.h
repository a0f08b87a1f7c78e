// Helpers shared by the report builders (private to the report module).
#pragma once

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "terrafit/io/number_format.h"
#include "terrafit/report/html.h"
#include "terrafit/report/metrics.h"

namespace terrafit::report::detail {

inline nlohmann::json num_json(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

inline nlohmann::json vec_json(const std::vector<double>& v) {
  nlohmann::json a = nlohmann::json::array();
  for (double x : v) a.push_back(num_json(x));
  return a;
}

inline nlohmann::json metrics_json(const ErrorMetrics& m) {
  return {{"n", m.n},
          {"rmse", num_json(m.rmse)},
          {"mae", num_json(m.mae)},
          {"max_abs_error", num_json(m.max_abs_error)},
          {"x_at_max_error", num_json(m.x_at_max_error)},
          {"bias", num_json(m.bias)},
          {"nrmse", num_json(m.nrmse)},
          {"r2", num_json(m.r2)}};
}

inline nlohmann::json bands_json(const std::vector<DepthBandMetrics>& bands) {
  nlohmann::json a = nlohmann::json::array();
  for (const auto& b : bands)
    a.push_back(
        {{"low_m", num_json(b.low_m)}, {"high_m", num_json(b.high_m)}, {"metrics", metrics_json(b.metrics)}});
  return a;
}

// A number with up to 3 significant digits and no trailing zeros ("10", "2.5", "0.125").
inline std::string short_number(double v) { return io::number::readable_trimmed(v, 3); }

// "0-10 mm", "> 35 mm"
inline std::string band_label(double lo_m, double hi_m) {
  if (!std::isfinite(hi_m)) return "> " + short_number(lo_m * 1e3) + " mm";
  return short_number(lo_m * 1e3) + "-" + short_number(hi_m * 1e3) + " mm";
}

inline std::vector<double> scaled(const std::vector<double>& v, double k) {
  std::vector<double> o(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) o[i] = v[i] * k;
  return o;
}

inline html::Cell int_cell(long v) { return html::Cell{std::to_string(v)}; }

inline html::Cell num_cell(double v, int digits = 4, html::Mark m = html::Mark::kNone) {
  return html::Cell{io::number::readable(v, digits), m, true,
                    std::isfinite(v) ? io::number::readable(v, 10) : ""};
}

}  // namespace terrafit::report::detail
