// The cross-section law A = a Z^b of a curved foot, Z <= Z_t (Han et al. 2020, Table 5): the model's one
// definition. SI units: Z [m], A [m^2]. docs/models.md.
#pragma once

#include <array>
#include <string_view>

#include "terrafit/models/power_law.h"
#include "terrafit/models/registry.h"

namespace terrafit::models {

// A = a * Z^b.  a [m^(2-b)], b [-], Z [m] -> A [m^2]. Z <= 0 gives 0.
template <typename T, typename S>
T area_law(const S& z, const T& a, const T& b) {
  return power_law(z, a, b);
}

struct AreaLaw {
  static constexpr std::string_view kName = "area";
  static constexpr std::optional<ModelKind> kKind = ModelKind::kArea;
  static constexpr std::string_view kVariant = "";
  static constexpr std::string_view kEquation = "A = a Z^b";
  static constexpr std::string_view kLoadEquation = "";  // a cross-section, not a load
  static constexpr std::string_view kTarget = "area_m2";
  static constexpr std::string_view kSource = "Han et al. 2020, Table 5";
  static constexpr std::array<ParameterSpec, 2> kParameters{{
      {"a", "m^(2-b)", 0.0, kUnbounded, true, "exp(intercept) of the least-squares line through (ln Z, ln A)"},
      {"b", "-", -kUnbounded, kUnbounded, true, "slope of that line"},
  }};
  static constexpr auto kParameterNames = names_of(kParameters);
  template <typename T>
  static T value(double z, const T* p, const PointInputs&) {
    return area_law(z, p[0], p[1]);
  }
};

}  // namespace terrafit::models
