// The model registry's table: one line per model definition (the definitions are in
// include/terrafit/models/<model>.h). The gradients are Ceres automatic differentiation (ceres::Jet) of each
// definition's one equation.
#include "terrafit/models/registry.h"

#include <ceres/jet.h>

#include <string>

#include "terrafit/error.h"
#include "terrafit/models/models.h"

namespace terrafit::models {

namespace {

template <typename M>
double value_of(double z, const double* p, const PointInputs& in) {
  return M::template value<double>(z, p, in);
}

template <typename M>
void gradient_of(double z, const double* p, const PointInputs& in, double* g) {
  constexpr int N = static_cast<int>(M::kParameters.size());
  using Jet = ceres::Jet<double, N>;
  std::array<Jet, N> x;
  for (int k = 0; k < N; ++k) x[k] = Jet(p[k], k);
  const Jet v = M::template value<Jet>(z, x.data(), in);
  for (int k = 0; k < N; ++k) g[k] = v.v[k];
}

template <typename M>
constexpr ModelDefinition define() {
  return {M::kName,   M::kKind,   M::kVariant,    M::kEquation, M::kLoadEquation, M::kTarget,
          M::kSource, M::kParameters, M::kParameterNames, &value_of<M>, &gradient_of<M>};
}

// The registry: one line per model. The first form of a name is the one find_model(name) returns, and the
// first form of a kind the one definition(kind) returns.
constexpr std::array kModels{
    define<PressureSinkage>(),
    define<AreaLaw>(),
    define<Revised>(),
    define<RevisedConstantArea>(),
    define<Bekker>(),
    define<FeetJoint>(),
};

}  // namespace

int ModelDefinition::parameter_index(std::string_view parameter) const {
  for (std::size_t i = 0; i < parameters.size(); ++i)
    if (parameters[i].name == parameter) return static_cast<int>(i);
  return -1;
}

std::span<const ModelDefinition> all_models() { return kModels; }

const ModelDefinition& definition(ModelKind kind) {
  for (const ModelDefinition& d : kModels)
    if (d.kind == kind) return d;
  throw InputError("model kind " + std::to_string(static_cast<int>(kind)) + " is not in the registry");
}

const ModelDefinition* find_model(std::string_view name, std::string_view variant) {
  for (const ModelDefinition& d : kModels)
    if (d.name == name && (variant.empty() || d.variant == variant)) return &d;
  return nullptr;
}

const ParameterSpec* paper_unit_of(std::string_view si_unit) {
  for (const ModelDefinition& d : kModels)
    for (const ParameterSpec& p : d.parameters)
      if (p.unit == si_unit && !p.paper_unit.empty()) return &p;
  return nullptr;
}

std::string_view to_string(ModelKind kind) {
  for (const ModelDefinition& d : kModels)
    if (d.kind == kind) return d.name;
  return "unknown";
}

std::string model_kind_names(std::string_view separator) {
  std::string names;
  std::optional<ModelKind> last;
  for (const ModelDefinition& d : kModels) {
    if (!d.kind || d.kind == last) continue;
    names += (names.empty() ? "" : std::string(separator)) + std::string(d.name);
    last = d.kind;
  }
  return names;
}

ModelKind model_kind_from_string(std::string_view name) {
  for (const ModelDefinition& d : kModels)
    if (d.kind && name == d.name) return *d.kind;
  throw InputError("unknown model '" + std::string(name) + "': expected one of " + model_kind_names());
}

}  // namespace terrafit::models
