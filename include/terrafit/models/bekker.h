// Bekker's pressure-sinkage law p = (k_c / b + k_phi) Z^n (Bekker 1956/1969): the model's one definition.
// SI units: Z [m], b [m], p [Pa]. docs/models.md, "Bekker plate width".
#pragma once

#include <array>
#include <string_view>

#include "terrafit/models/pressure_sinkage.h"
#include "terrafit/models/registry.h"

namespace terrafit::models {

// Bekker: p = (k_c / b + k_phi) Z^n.  k_c [N m^-(n+1)], k_phi [N m^-(n+2)], plate width b [m] (the smaller
// dimension; a circular plate's radius, following Bekker's convention, see docs/models.md) -> p [Pa].
template <typename T, typename S>
T bekker_pressure(const S& z, const T& k_c, const T& k_phi, const T& n, double b_m) {
  return (k_c / T(b_m) + k_phi) * bernstein_pressure(z, T(1), n);
}

struct Bekker {
  static constexpr std::string_view kName = "bekker";
  static constexpr std::optional<ModelKind> kKind = ModelKind::kBekker;
  static constexpr std::string_view kVariant = "";
  static constexpr std::string_view kEquation = "p = (k_c / b + k_phi) Z^n";
  static constexpr std::string_view kLoadEquation = "F = (k_c / w + k_phi) Z^n A(Z)";
  static constexpr std::string_view kTarget = "pressure_Pa";
  static constexpr std::string_view kSource = "Bekker 1956/1969";
  static constexpr std::array<ParameterSpec, 3> kParameters{{
      {"k_c", "N m^-(n+1)", -kUnbounded, kUnbounded, true,
       "linear least squares of p on (Z^n / b, Z^n) at the start n", "kN m^-(n+1)", 1e-3},
      {"k_phi", "N m^-(n+2)", -kUnbounded, kUnbounded, true, "the same linear least squares", "kN m^-(n+2)",
       1e-3},
      {"n", "-", -kUnbounded, kUnbounded, true, "slope of the pooled line through (ln Z, ln p)"},
  }};
  static constexpr auto kParameterNames = names_of(kParameters);
  template <typename T>
  static T value(double z, const T* p, const PointInputs& in) {
    return bekker_pressure(z, p[0], p[1], p[2], in.width_m);
  }
};

}  // namespace terrafit::models
