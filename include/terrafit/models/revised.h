// The revised piecewise force model of Han et al. 2020 (Table 6), for curved feet (variable cross-section,
// then constant) and flat feet (constant cross-section): the model's one definition, both forms. SI units:
// Z [m], F [N]. docs/models.md, "Revised model (Table 6) and Z_t".
#pragma once

#include <array>
#include <cmath>
#include <string_view>

#include "terrafit/models/pressure_sinkage.h"
#include "terrafit/models/registry.h"

namespace terrafit::models {

// Revised piecewise force model of Han et al. (Table 6), continuous at the transition depth Z_t:
//   F = a K Z^(n+b)            for Z <= Z_t   (variable cross-section, A = a Z^b)
//   F = a Z_t^b * K Z^n        for Z >  Z_t   (constant cross-section A_t = a Z_t^b)
// The paper writes K'' = K A with A the foot's full cross-section; using A_t = a Z_t^b makes the model
// continuous at Z_t, and the two differ only by the area fit's residual at Z_t (docs/models.md).
// K [Pa m^-n], n [-], a [m^(2-b)], b [-], Z_t [m] -> F [N].
template <typename T, typename S>
T revised_force(const S& z, const T& K, const T& n, const T& a, const T& b, const T& zt) {
  using std::exp;
  using std::log;
  if (!(z > S(0))) return T(0);
  const T lz = T(log(z));
  if (T(z) <= zt) return a * K * exp((n + b) * lz);
  return a * exp(b * log(zt)) * K * exp(n * lz);
}

// Constant cross-section form of Table 6: F = K A Z^n.  A [m^2] -> F [N].
template <typename T, typename S>
T constant_area_force(const S& z, const T& K, const T& n, double area_m2) {
  return T(area_m2) * bernstein_pressure(z, K, n);
}

struct Revised {
  static constexpr std::string_view kName = "revised";
  static constexpr std::optional<ModelKind> kKind = ModelKind::kRevised;
  static constexpr std::string_view kVariant = "variable cross-section";
  static constexpr std::string_view kEquation = "F = a K Z^(n+b) (Z <= Z_t), a Z_t^b K Z^n (Z > Z_t)";
  static constexpr std::string_view kLoadEquation = "F = a K Z^(n+b) (Z <= Zt), a Zt^b K Z^n (Z > Zt)";
  static constexpr std::string_view kTarget = "force_N";
  static constexpr std::string_view kSource = "Han et al. 2020, Table 6 (curved feet)";
  static constexpr std::array<ParameterSpec, 5> kParameters{{
      {"K", "Pa m^-n", 0.0, kUnbounded, true,
       "exp(intercept) of the least-squares line through (ln Z, ln F/A(Z)), A(Z) the foot's exact area",
       "MPa m^-n", 1e-6},
      {"n", "-", -kUnbounded, kUnbounded, true, "slope of that line"},
      {"a", "m^(2-b)", -kUnbounded, kUnbounded, false,
       "held: the area law fitted to the foot's exact A(Z) on (0, thickness], or ModelOptions::area_a"},
      {"b", "-", -kUnbounded, kUnbounded, false, "held, as a (ModelOptions::area_b)"},
      {"Z_t", "m", -kUnbounded, kUnbounded, false,
       "the foot's thickness or ModelOptions::zt_m (held); with ZtMode::kAuto the minimum of a chi^2 profile, "
       "then free within the profile's range"},
  }};
  static constexpr auto kParameterNames = names_of(kParameters);
  template <typename T>
  static T value(double z, const T* p, const PointInputs&) {
    return revised_force(z, p[0], p[1], p[2], p[3], p[4]);
  }
};

// Flat feet: F = K A Z^n with A the foot's full cross-section (PointInputs::area_m2).
struct RevisedConstantArea {
  static constexpr std::string_view kName = "revised";
  static constexpr std::optional<ModelKind> kKind = ModelKind::kRevised;
  static constexpr std::string_view kVariant = "constant cross-section";
  static constexpr std::string_view kEquation = "F = K A Z^n";
  static constexpr std::string_view kLoadEquation = "F = K A Z^n";
  static constexpr std::string_view kTarget = "force_N";
  static constexpr std::string_view kSource = "Han et al. 2020, Table 6 (flat feet)";
  static constexpr std::array<ParameterSpec, 2> kParameters{{
      {"K", "Pa m^-n", 0.0, kUnbounded, true,
       "exp(intercept) of the least-squares line through (ln Z, ln F/A)", "MPa m^-n", 1e-6},
      {"n", "-", -kUnbounded, kUnbounded, true, "slope of that line"},
  }};
  static constexpr auto kParameterNames = names_of(kParameters);
  template <typename T>
  static T value(double z, const T* p, const PointInputs& in) {
    return constant_area_force(z, p[0], p[1], in.area_m2);
  }
};

}  // namespace terrafit::models
