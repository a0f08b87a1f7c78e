// The catalogue of candidate effects: one sub-model per file in this folder, listed here in catalogue order.
// Adding an effect: its file, its line below, its enumerator in include/terrafit/diagnosis/effects.h.
#include <array>

#include "diagnosis/effects/sub_model.h"
#include "terrafit/error.h"

// X(file stem): the effect's sub-model is `<stem>_model()` in src/diagnosis/effects/<stem>.cpp.
#define TERRAFIT_DIAGNOSIS_EFFECTS(X) \
  X(cohesion)                         \
  X(overburden)                       \
  X(floor)                            \
  X(wall)                             \
  X(shape)                            \
  X(compaction)                       \
  X(inertia)                          \
  X(variable_area)                    \
  X(datum)                            \
  X(compliance)                       \
  X(gain)                             \
  X(offset)                           \
  X(drift)

namespace terrafit::diagnosis {
namespace detail {
#define TERRAFIT_DECLARE_EFFECT(stem) const EffectModel& stem##_model();
TERRAFIT_DIAGNOSIS_EFFECTS(TERRAFIT_DECLARE_EFFECT)
#undef TERRAFIT_DECLARE_EFFECT
}  // namespace detail

const std::vector<const EffectModel*>& effect_models() {
#define TERRAFIT_LIST_EFFECT(stem) &detail::stem##_model(),
  static const std::vector<const EffectModel*> all{TERRAFIT_DIAGNOSIS_EFFECTS(TERRAFIT_LIST_EFFECT)};
#undef TERRAFIT_LIST_EFFECT
  return all;
}

namespace detail {
// The sub-model of an effect by its enumerator (nullptr for none and unexplained).
const EffectModel* find_model(Effect e) {
  static const auto table = [] {
    std::array<const EffectModel*, static_cast<std::size_t>(Effect::kUnexplained) + 1> t{};
    for (const EffectModel* m : effect_models()) t[static_cast<std::size_t>(m->effect)] = m;
    return t;
  }();
  const auto i = static_cast<std::size_t>(e);
  return i < table.size() ? table[i] : nullptr;
}
}  // namespace detail

const EffectModel& effect_model(Effect e) {
  if (const EffectModel* m = detail::find_model(e)) return *m;
  throw InputError("effect_model: '" + std::string(to_string(e)) + "' is not an effect of the catalogue");
}

const char* to_string(SharedOver s) {
  switch (s) {
    case SharedOver::kMaterial:
      return "material";
    case SharedOver::kRig:
      return "rig";
    case SharedOver::kPreparation:
      return "preparation";
    case SharedOver::kCondition:
      return "condition";
    case SharedOver::kFoot:
      return "foot";
  }
  return "material";
}

const char* to_string(TestCondition c) {
  switch (c) {
    case TestCondition::kNone:
      return "none";
    case TestCondition::kSpeed:
      return "speed";
    case TestCondition::kBedDepth:
      return "bed depth";
    case TestCondition::kContainerWidth:
      return "container width";
    case TestCondition::kBulkDensity:
      return "bulk density";
  }
  return "none";
}

bool same_condition(TestCondition which, const Conditions& c) {
  const Conditions::Pair* p = c.of(which);
  if (!p || !p->both()) return false;
  const double tol = which == TestCondition::kBulkDensity ? kSameDensity : kSameCondition;
  return std::fabs(p->real - p->sim) <= tol * std::max(std::fabs(p->real), std::fabs(p->sim));
}

}  // namespace terrafit::diagnosis
