// What an effect's sub-model file (src/diagnosis/effects/<effect>.cpp) needs beyond the public EffectModel:
// the test conditions, the plausibility check in progress, the phrase's view of a fitted candidate, the shared
// bounds of a mobilisation settlement. Private to src/diagnosis.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "diagnosis/text_format.h"
#include "terrafit/diagnosis/diagnosis.h"
#include "terrafit/diagnosis/effect_model.h"

namespace terrafit::diagnosis {

// What is known of the two tests' conditions (NaN = unknown): REAL's from the options or its metadata, SIM's
// from its metadata. A difference documented here corroborates the effect it causes; conditions known to be
// the same rule that effect out.
struct Conditions {
  struct Pair {
    double real = std::numeric_limits<double>::quiet_NaN();
    double sim = std::numeric_limits<double>::quiet_NaN();
    bool both() const { return !std::isnan(real) && !std::isnan(sim); }
  };
  Pair speed;      // intrusion speed [m/s]
  Pair bed_depth;  // free surface to floor [m]
  Pair width;      // container's smallest inner width [m]
  Pair density;    // the prepared bed's dry bulk density [kg/m^3]
  // The pair of stated condition `which` (nullptr for kNone).
  Pair* of(TestCondition which) {
    switch (which) {
      case TestCondition::kSpeed:
        return &speed;
      case TestCondition::kBedDepth:
        return &bed_depth;
      case TestCondition::kContainerWidth:
        return &width;
      case TestCondition::kBulkDensity:
        return &density;
      case TestCondition::kNone:
        break;
    }
    return nullptr;
  }
  const Pair* of(TestCondition which) const { return const_cast<Conditions*>(this)->of(which); }
  // The recordings' own rows beyond the loading curve (measured, not stated; never null inside the pipeline).
  const RigEvidence* real_rig = nullptr;
  const RigEvidence* sim_rig = nullptr;
};

// Relative tolerance below which two documented conditions count as the same (a lab's bed depth or width
// is known to a few per cent).
constexpr double kSameCondition = 0.05;
// The same for bulk densities: mass over levelled volume is known to about 1 %, and a compaction that matters
// changes it by a few per cent (plate at 2 kPa on the DEM's spheres: +1.3 %, docs/concealed-dem.md).
constexpr double kSameDensity = 0.01;
// Whether the stated condition `which` is known on both sides and the same (kSameCondition; bulk densities
// kSameDensity): an effect that is a difference in it then has nothing to act on. False for kNone and when
// either side is unknown. (registry.cpp)
bool same_condition(TestCondition which, const Conditions& c);

// Prefix of the note that says which documented difference makes a candidate `documented`.
constexpr const char* kDocumentedNote = "documented: ";

inline const calibration::Parameter* find_param(const CandidateFit& c, const std::string& name) {
  for (const auto& p : c.parameters)
    if (p.name == name) return &p;
  return nullptr;
}

// Whether the (sub-form) parameter `name` was held at its bound rather than fitted (false when absent).
inline bool held_at_bound(const CandidateFit& c, const std::string& name) {
  for (std::size_t j = 0; j < c.parameters.size() && j < c.fixed.size(); ++j)
    if (c.parameters[j].name == name) return c.fixed[j];
  return false;
}

namespace detail {

// The sub-model of an effect (registry.cpp; nullptr for none and unexplained).
const EffectModel* find_model(Effect e);

// A fitted candidate being checked: the effect's check() marks it implausible, documented or corroborated and
// adds notes; notes that rest on stated test conditions also go to condition_notes.
class EffectCheck {
 public:
  EffectCheck(CandidateFit& c, const EffectContext& ctx, const Conditions& cond)
      : c(c), ctx(ctx), cond(cond) {}
  CandidateFit& c;
  const EffectContext& ctx;
  const Conditions& cond;
  const calibration::Parameter* param(const char* name) const { return find_param(c, name); }
  // Implausible for what the curves need (a parameter out of its physical range).
  void bad(const std::string& why) {
    c.plausible = false;
    c.notes.push_back("implausible: " + why);
  }
  // Implausible for a stated test condition (metadata or options), not for the curves.
  void bad_c(const std::string& why) {
    bad(why);
    c.condition_notes.push_back(c.notes.back());
  }
  // Both tests' conditions differ the way this effect needs.
  void document(const std::string& what) {
    c.documented = true;
    c.notes.push_back(std::string(kDocumentedNote) + what);
    c.condition_notes.push_back(c.notes.back());
  }
  // Measured on the recording's own rows (rig_evidence.h), independently of the loading curve fitted: a
  // stated hypothesis like a documented difference, but evidence from the data, not from metadata.
  void document_measured(const std::string& what) {
    c.documented = true;
    c.notes.push_back(std::string(kDocumentedNote) + what);
  }
  void note(const std::string& what) { c.notes.push_back(what); }
  void note_c(const std::string& what) {
    c.notes.push_back(what);
    c.condition_notes.push_back(what);
  }
};

// A fitted candidate as the verdict phrase reads it.
class EffectPhrase {
 public:
  EffectPhrase(const CandidateFit& c, double z_ref) : c(c), z_ref(z_ref) {}
  const CandidateFit& c;
  double z_ref;  // compaction's reference depth [m]
  // The parameter `name` (an empty one when the candidate has none of that name).
  const calibration::Parameter& P(const char* name) const {
    static const calibration::Parameter empty;
    const calibration::Parameter* p = find_param(c, name);
    return p ? *p : empty;
  }
  // Whether a (sub-form) parameter was held at its bound rather than fitted.
  bool held(const char* name) const { return held_at_bound(c, name); }
};

// Internal bounds of a mobilisation settlement (cohesion's l_c, shape's l_s, wall's l_w): from 0.2 grid steps
// (1 - e^{-z/l} > 0.99 from the first point on: the sub-form, no build-up) to 0.1 B (bearing capacity is
// mobilised within a settlement of 5-25 % of B, Vesic 1973, i.e. 3 l <= 0.3 B).
struct Bounds {
  double lo, hi;
};
inline Bounds mobilisation_bounds(const EffectContext& c, double range, double B) {
  return {std::min(0.01, 0.2 * c.dz / range), std::max(0.02, std::min(0.5, 0.1 * B / range))};
}
constexpr const char* kMobilisationSource =
    "0.2 grid steps (mobilised from the first point: the sub-form) to 0.1 B (bearing capacity mobilised "
    "within a "
    "settlement of 5-25 % of B, Vesic 1973)";

// The depth range and the foot's smaller width of the grid, never zero.
inline double range_of(const EffectContext& c) { return std::max(c.z_hi - c.z_lo, 1e-9); }
inline double width_of(const EffectContext& c) { return std::max(c.width_m, 1e-9); }

constexpr double kPi = 3.14159265358979323846;

}  // namespace detail
}  // namespace terrafit::diagnosis
