// Several feet on one sand sharing the soil's K and n, each with its own exact cross-section A_i(Z):
// F_i = K A_i(Z) Z^n (calibration::fit_feet_joint; a library model, no `--model`). The model's one
// definition. SI units: Z [m], A [m^2], F [N]. docs/models.md.
#pragma once

#include <array>
#include <string_view>

#include "terrafit/models/pressure_sinkage.h"
#include "terrafit/models/registry.h"

namespace terrafit::models {

struct FeetJoint {
  static constexpr std::string_view kName = "feet-joint";
  static constexpr std::optional<ModelKind> kKind = std::nullopt;
  static constexpr std::string_view kVariant = "";
  static constexpr std::string_view kEquation = "F_i = K A_i(Z) Z^n";
  static constexpr std::string_view kLoadEquation = "F = K A(Z) Z^n";
  static constexpr std::string_view kTarget = "force_N";
  static constexpr std::string_view kSource = "Han et al. 2020, Table 4's law on each foot's exact A(Z)";
  static constexpr std::array<ParameterSpec, 2> kParameters{{
      {"K", "Pa m^-n", 0.0, kUnbounded, true,
       "exp(intercept) of the least-squares line through (ln Z, ln F_i/A_i(Z)) over all feet", "MPa m^-n",
       1e-6},
      {"n", "-", -kUnbounded, kUnbounded, true, "slope of that line"},
  }};
  static constexpr auto kParameterNames = names_of(kParameters);
  // in.area_m2 = A_i(Z) of the point's foot.
  template <typename T>
  static T value(double z, const T* p, const PointInputs& in) {
    return T(in.area_m2) * bernstein_pressure(z, p[0], p[1]);
  }
};

}  // namespace terrafit::models
