// The model registry: one definition per model -- its name, its equation (written once, templated on the
// scalar in the model's own header), its parameters with units, bounds and start rule, the quantity it is
// fitted to -- and the table of every definition, which the calibration (fit, evaluate), the predictor, the
// report's units and the CLI read instead of spelling a model out again. Layout and how to add a model:
// docs/models.md, "The model registry".
#pragma once

#include <array>
#include <cstddef>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <string_view>

namespace terrafit::models {

inline constexpr double kUnbounded = std::numeric_limits<double>::infinity();

// The models `terrafit fit --model` names (enum class with to_string / from_string, as Ceres's types.h).
enum class ModelKind {
  kPressureSinkage,  // Bernstein-Goriatchkin  P = K * Z^n                     (Han 2020, Eq. 1, Table 4)
  kArea,             // cross-section law      A = a * Z^b,  Z <= Z_t          (Han 2020, Table 5)
  kRevised,          // revised force model    F = a K Z^(n+b) | a Z_t^b K Z^n (Han 2020, Table 6)
  kBekker,           // Bekker                 p = (k_c / b + k_phi) * Z^n     (Bekker 1956/1969)
};
std::string_view to_string(ModelKind kind);               // "pressure-sinkage", "area", "revised", "bekker"
ModelKind model_kind_from_string(std::string_view name);  // throws InputError listing the accepted names
// The names of the kinds, in order, joined by `separator` ("pressure-sinkage, area, revised, bekker").
std::string model_kind_names(std::string_view separator = ", ");

// One fit parameter as the model defines it (lmfit's parameter hints): the start value is computed by the
// fit from the rule written here; bounds are Ceres's SetParameterLowerBound/UpperBound.
struct ParameterSpec {
  std::string_view name;   // as in FitResult::parameters and the JSON
  std::string_view unit;   // SI, e.g. "Pa m^-n"
  double min = -kUnbounded;
  double max = kUnbounded;
  bool vary = true;        // false: held at its start value (the revised model's a, b)
  std::string_view start;  // how the start value is found
  // The seed paper's (or the customary) unit when it differs from SI, and the factor from SI to it:
  // K in MPa m^-n (Table 4), Bekker's moduli in kN. Empty = none.
  std::string_view paper_unit = {};
  double per_si = 1.0;
};

// What one point needs besides its depth: the constant cross-section of a flat foot, the plate width of a
// Bekker plate, the exact A(Z) of the foot of a joint feet fit (NaN where the model needs none).
struct PointInputs {
  double area_m2 = std::numeric_limits<double>::quiet_NaN();
  double width_m = std::numeric_limits<double>::quiet_NaN();
};

struct ModelDefinition {
  std::string_view name;              // FitResult::model, `--model`
  std::optional<ModelKind> kind;      // none for library-only models (feet-joint)
  std::string_view variant;           // the form, when a name has several (the revised model's two feet)
  std::string_view equation;          // the fitted equation, in the fitted quantity
  std::string_view load_equation;     // the load on a foot it predicts (predict::Predictor::describe)
  std::string_view target;            // fitted quantity: "pressure_Pa", "force_N", "area_m2"
  std::string_view source;            // reference
  std::span<const ParameterSpec> parameters;       // in the order of FitResult::parameters
  std::span<const std::string_view> parameter_names;  // the same names, as a span (predict's covariance order)
  // The equation at depth z [m] for parameters p (in `parameters` order) and the point's inputs, in the
  // target's unit, and its gradient d value / d p by Ceres automatic differentiation (ceres::Jet) of that
  // same equation.
  double (*value)(double z, const double* p, const PointInputs& in);
  void (*gradient)(double z, const double* p, const PointInputs& in, double* dvalue_dp);

  std::size_t n_parameters() const { return parameters.size(); }
  // Index of a parameter in `parameters`, or -1.
  int parameter_index(std::string_view parameter) const;
};

// Every definition, in the order of the table in src/models/registry.cpp.
std::span<const ModelDefinition> all_models();
// The definition of a kind (the revised model's curved-foot form; its flat-foot form is variant
// "constant cross-section").
const ModelDefinition& definition(ModelKind kind);
// By name (and variant, if the name has several forms; empty = the first form). nullptr if absent.
const ModelDefinition* find_model(std::string_view name, std::string_view variant = {});
// The paper unit of a parameter with this SI unit (ParameterSpec::paper_unit), if any model's has one.
const ParameterSpec* paper_unit_of(std::string_view si_unit);

// A model header declares its definition as a struct with these static members (see pressure_sinkage.h):
// kName, kKind, kVariant, kEquation, kLoadEquation, kTarget, kSource, kParameters (std::array of
// ParameterSpec) and `template <typename T> static T value(double z, const T* p, const PointInputs& in)`.
// The parameter names as a constexpr array, derived from kParameters (so each name is written once).
template <std::size_t N>
constexpr std::array<std::string_view, N> names_of(const std::array<ParameterSpec, N>& ps) {
  std::array<std::string_view, N> out{};
  for (std::size_t i = 0; i < N; ++i) out[i] = ps[i].name;
  return out;
}

}  // namespace terrafit::models
