// One candidate effect of the diagnosis as a sub-model (in the spirit of LAMMPS's granular sub-models): every
// fact about the effect in one place -- its parameters with their bounds and the source of each bound, the
// correction it applies to a curve, how its parameters carry over between test conditions (foot size and
// shape, speed, bed depth, container width), its plausibility range and source, its verdict phrase, and the
// look-alike effects it is confused with with the measurement that separates them.
//
// Each effect is one file in src/diagnosis/effects/ and one line of src/diagnosis/effects/registry.cpp (plus its
// enumerator in effects.h). The free functions of effects.h (parameters, apply, look_alikes, ...) and the
// diagnosis read the registry; nothing else switches on the effect. docs/physics.md: the physics and references;
// docs/diagnosis.md: how the diagnosis uses each field.
#pragma once

#include <string>
#include <vector>

#include "terrafit/diagnosis/effects.h"
#include "terrafit/geometry/foot.h"

namespace terrafit::diagnosis {

namespace detail {
class
    EffectCheck;  // a candidate's plausibility check in progress (private: src/diagnosis/effects/sub_model.h)
class EffectPhrase;  // a fitted candidate as the verdict phrase reads it (private, same header)
}  // namespace detail

// What one parameter's value is shared over when one material is tested under several conditions (the later
// multi-condition joint fit): the force it makes then follows from the form and the condition.
enum class SharedOver {
  kMaterial,  // one value for the sand (a stress or a factor); the force follows A(z), V(z), B of each foot
  kRig,       // one value for the rig (load cell, frame, datum detection), whatever the foot or the bed
  kPreparation,  // one value per prepared bed
  kCondition,    // set by a test condition (speed, bed depth, container width): `law` says by which and how
  kFoot,         // a property of the foot's geometry (fixed by the foot, not by the sand)
};

// The stated test condition an effect is a difference in (its "knob"): REAL and SIM pressed at different
// speeds (inertia), into beds of different depths (floor), in containers of different widths (wall), or into
// beds prepared to different densities (compaction). Known on both sides and the same, the condition leaves the
// effect nothing to act on: the joint diagnosis holds it off that entry, and the experiment design proposes
// matching it (docs/diagnosis.md 8).
enum class TestCondition {
  kNone,  // not a difference in a stated condition (material, rig, shape, ...)
  kSpeed,
  kBedDepth,
  kContainerWidth,
  kBulkDensity,
};
const char* to_string(TestCondition c);  // "speed", "bed depth", "container width", "bulk density"

struct ParameterScaling {
  const char* parameter = "";  // its name in parameters()
  SharedOver shared = SharedOver::kMaterial;
  const char* law = "";  // "force q_c A(z): proportional to the cross-section, independent of speed"
};

// The measurement that tells this effect from `other` (separating_measurement() in diagnosis.h). With
// `metadata` set the test can also be replaced by stating a condition: "<test> (or <metadata> as metadata)"
// unless the conditions are already documented.
struct Separation {
  Effect other = Effect::kNone;
  const char* test = "";
  const char* metadata = nullptr;
};

// This effect (a single-effect candidate) contains `other`'s candidate as a limiting case when `other` holds
// `held` at its bound: e.g. compaction contains shape's pure scale-up (l_s held), at delta = 0.
struct Limit {
  Effect other = Effect::kNone;
  const char* held = "";
};

struct EffectModel {
  Effect effect = Effect::kNone;
  const char* name = "";  // to_string(effect)
  // Labels that also name it (effect_from_label), as name_key() spells them: "capillarybonds".
  std::vector<const char*> synonyms;
  EffectInfo info;  // title, equation, signature

  // The fit's parameters in internal O(1) units, each with its physical name, unit, bounds and the source of
  // the bounds (ParameterSpec::bound_source), for this curve pair's scales.
  std::vector<ParameterSpec> (*parameters)(const EffectContext& ctx) = nullptr;
  // The corrected curve M(z) for internal parameters p applied to `base`.
  double (*apply)(const EffectContext& ctx, const double* p, double z_m, const BaseFn& base) = nullptr;
  // Further forms fitted alone (effects.h, HeldForm).
  std::vector<HeldForm> further_forms;
  // Whether it can act on this foot (nullptr: every foot).
  bool (*applies_to)(const geometry::Foot& foot) = nullptr;
  // Whether the pair's recordings allow it to be fitted (nullptr: always), e.g. a time column for drift.
  bool (*available)(const EffectContext& ctx) = nullptr;

  // How each parameter carries over between conditions, and the effect's scaling law in one sentence.
  std::vector<ParameterScaling> scaling;
  const char* scaling_law = "";
  // The stated condition it is a difference in (kNone: none).
  TestCondition condition = TestCondition::kNone;

  // Parameters of which at least one must be non-zero for the effect to be present ({}: none checked).
  std::vector<std::string> magnitudes;
  // Its plausibility range and where the range comes from.
  const char* plausibility = "";
  const char* plausibility_source = "";
  // The effect's own plausibility and metadata checks of a fitted candidate (nullptr: none beyond the
  // diagnosis's generic ones: converged, correction and magnitudes not zero).
  void (*check)(detail::EffectCheck& check) = nullptr;
  // The verdict's phrase for a fitted candidate: "rigid floor at 31 ± 2 mm below the surface (...)".
  std::string (*phrase)(const detail::EffectPhrase& fit) = nullptr;

  // An error of the instrument (load cell) rather than missing physics.
  bool instrument = false;
  // Acts on the recorded depth (datum, compliance): applied last in a pair.
  bool depth_side = false;
  // The physical effects an instrument effect looks like on this foot's curves (nullptr: none).
  std::vector<Effect> (*look_alikes)(const geometry::Foot& foot) = nullptr;
  // Measurements that tell it from specific other effects; `default_separation` against any other effect when
  // neither has a specific one, the effect of higher `separation_priority` speaking for the pair.
  std::vector<Separation> separations;
  const char* default_separation = nullptr;
  int separation_priority = 0;
  // Candidates it contains as limiting cases (nests(): the uninformative-parameter rule among near-ties).
  std::vector<Limit> limits;
  // A uniform scale-up factor parameter ("" if none), and the mobilisation parameter that must be held at its
  // bound for the form to be that uniform scale-up ("" if always): what the unexplained verdict reports.
  const char* scale_factor = "";
  const char* scale_factor_held = "";
};

// Every effect of the catalogue (catalogue order), and one of them; InputError for none and unexplained.
const std::vector<const EffectModel*>& effect_models();
const EffectModel& effect_model(Effect e);

// "shared over the material" etc., for reports.
const char* to_string(SharedOver s);

}  // namespace terrafit::diagnosis
