// The catalogue's public functions (effects.h), read from the effects' sub-models (src/diagnosis/effects/, one
// file each, listed in registry.cpp). Equations in effects.h, physics and references in docs/physics.md.
#include "terrafit/diagnosis/effects.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "diagnosis/effects/sub_model.h"
#include "terrafit/error.h"
#include "terrafit/name_key.h"

namespace terrafit::diagnosis {

using detail::find_model;

std::string_view to_string(Effect e) {
  if (e == Effect::kNone) return "none";
  if (e == Effect::kUnexplained) return "unexplained";
  const EffectModel* m = find_model(e);
  return m ? m->name : "none";
}

const std::vector<Effect>& catalogue() {
  static const std::vector<Effect> all = [] {
    std::vector<Effect> v;
    for (const EffectModel* m : effect_models()) v.push_back(m->effect);
    return v;
  }();
  return all;
}

std::optional<Effect> effect_from_label(std::string_view name) {
  const std::string key = name_key(name);
  if (key == name_key(to_string(Effect::kNone))) return Effect::kNone;
  if (key == name_key(to_string(Effect::kUnexplained))) return Effect::kUnexplained;
  for (Effect e : catalogue())
    if (key == name_key(to_string(e))) return e;
  // The physics each id stands for, in the words of the table and of docs/physics.md (each effect's
  // synonyms are in its sub-model).
  for (const char* alias : {"null", "noeffect", "baseline"})
    if (key == alias) return Effect::kNone;
  for (const EffectModel* m : effect_models())
    for (const char* alias : m->synonyms)
      if (key == alias) return m->effect;
  return std::nullopt;
}

Effect effect_from_string(std::string_view name) {
  if (const auto e = effect_from_label(name)) return *e;
  std::string names = "none";
  for (Effect e : catalogue()) names += ", " + std::string(to_string(e));
  throw InputError("unknown effect '" + std::string(name) + "': expected one of " + names);
}

const EffectInfo& info(Effect e) {
  static const EffectInfo none{"none", "M = S", "no systematic difference beyond the noise"};
  static const EffectInfo unexplained{"unexplained", "-",
                                      "a located mismatch no plausible effect of the catalogue explains"};
  if (const EffectModel* m = find_model(e)) return m->info;
  return e == Effect::kUnexplained ? unexplained : none;
}

bool applies_to(Effect e, const geometry::Foot& foot) {
  const EffectModel* m = find_model(e);
  return m && (!m->applies_to || m->applies_to(foot));
}

bool available(Effect e, const EffectContext& ctx) {
  const EffectModel* m = find_model(e);
  return m && (!m->available || m->available(ctx));
}

bool is_instrument(Effect e) {
  const EffectModel* m = find_model(e);
  return m && m->instrument;
}

std::vector<Effect> look_alikes(Effect e, const geometry::Foot& foot) {
  const EffectModel* m = find_model(e);
  return m && m->look_alikes ? m->look_alikes(foot) : std::vector<Effect>{};
}

double EffectContext::area(double z) const { return z <= 0 ? 0.0 : foot->cross_section_m2(z); }
double EffectContext::volume(double z) const { return z <= 0 ? 0.0 : foot->displaced_volume_m3(z); }

EffectContext make_context(const geometry::Foot& foot, const std::vector<double>& z,
                           const std::vector<double>& s) {
  if (z.size() < 2 || s.size() != z.size())
    throw InputError("effect context: expected a grid of at least 2 points");
  EffectContext c;
  c.foot = &foot;
  c.z_lo = z.front();
  c.z_hi = z.back();
  c.dz = z[1] - z[0];
  c.width_m = std::min(foot.extent_x_m(), foot.extent_y_m());
  c.area_full_m2 = foot.full_area_m2();
  c.volume_hi_m3 = std::max(1e-30, foot.displaced_volume_m3(c.z_hi));
  double sum = 0, mx = 0;
  for (double v : s) {
    sum += std::fabs(v);
    mx = std::max(mx, std::fabs(v));
  }
  c.force_ref_N = std::max(1e-12, sum / static_cast<double>(s.size()));
  c.force_max_N = std::max(1e-12, mx);
  const double lo = std::max(c.z_lo, 0.05 * c.z_hi);
  c.z_ref = std::sqrt(std::max(lo, 1e-9) * c.z_hi);
  return c;
}

std::vector<ParameterSpec> parameters(Effect e, const EffectContext& c) {
  const EffectModel* m = find_model(e);
  return m ? m->parameters(c) : std::vector<ParameterSpec>{};
}

std::vector<HeldForm> further_forms(Effect e) {
  const EffectModel* m = find_model(e);
  return m ? m->further_forms : std::vector<HeldForm>{};
}

double apply(Effect e, const EffectContext& c, const double* p, double z, const BaseFn& base) {
  const EffectModel* m = find_model(e);
  return m ? m->apply(c, p, z, base) : base(z);
}

}  // namespace terrafit::diagnosis
