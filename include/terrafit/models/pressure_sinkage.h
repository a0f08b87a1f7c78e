// Bernstein-Goriatchkin pressure-sinkage law P = K Z^n (Han et al. 2020, Eq. 1 and Table 4): the model's
// one definition. SI units: Z [m], P [Pa]. docs/models.md.
#pragma once

#include <array>
#include <string_view>

#include "terrafit/models/power_law.h"
#include "terrafit/models/registry.h"

namespace terrafit::models {

// P = K * Z^n.  K [Pa m^-n], n [-], Z [m] -> P [Pa]. Z <= 0 gives 0. Templated on the scalar so Ceres can
// differentiate it automatically; every other power law here (area, Bekker, constant area, feet) is built on it.
template <typename T, typename S>
T bernstein_pressure(const S& z, const T& K, const T& n) {
  return power_law(z, K, n);
}

struct PressureSinkage {
  static constexpr std::string_view kName = "pressure-sinkage";
  static constexpr std::optional<ModelKind> kKind = ModelKind::kPressureSinkage;
  static constexpr std::string_view kVariant = "";
  static constexpr std::string_view kEquation = "P = K Z^n";
  static constexpr std::string_view kLoadEquation = "F = K A(Z) Z^n";
  static constexpr std::string_view kTarget = "pressure_Pa";
  static constexpr std::string_view kSource = "Bernstein-Goriatchkin; Han et al. 2020, Eq. 1, Table 4";
  static constexpr std::array<ParameterSpec, 2> kParameters{{
      {"K", "Pa m^-n", 0.0, kUnbounded, true, "exp(intercept) of the least-squares line through (ln Z, ln P)",
       "MPa m^-n", 1e-6},
      {"n", "-", -kUnbounded, kUnbounded, true, "slope of that line"},
  }};
  static constexpr auto kParameterNames = names_of(kParameters);
  template <typename T>
  static T value(double z, const T* p, const PointInputs&) {
    return bernstein_pressure(z, p[0], p[1]);
  }
};

}  // namespace terrafit::models
