// The catalogue of candidate physical effects the diagnosis can name. Each effect is a correction of the
// simulated force-depth curve S(z) [N] with named, bounded parameters; equation, units and references of
// every term are in docs/physics.md. z [m] is depth below the free surface, A(z) [m^2] and V(z) [m^3] the
// foot's exact cross-section and displaced volume (geometry::Foot), B [m] the foot's smaller footprint
// width, [z_lo, z_hi] the depth range of the data.
//
//   none          M = S
//   cohesion      M = S + q_c A(z) (1 + beta_c z / B)           q_c = c N_c  [Pa] >= 0, beta_c [-] in [0, 2],
//                       x (1 - exp(-z / l_c))                   l_c [m] mobilisation settlement <= 0.1 B (Vesic 1973)
//   overburden    M = S + g_v V(z) (1 + 0.276 z / B)            g_v = rho g N [N/m^3] >= 0 (Brinch Hansen d_q, phi = 32 deg)
//   floor         M = S / (1 - exp(-(H - z) / lambda))          H [m] > z_hi, lambda [m] > 0
//   wall          M = S (1 + kappa w ln(1 + exp((z - z_w)/w)))  z_w [m] onset (>= -B/2), kappa [1/m] >= 0, w = 3 % range
//   shape         M = S (1 + (s - 1)(1 - exp(-z / l_s)))        s [-], l_s [m] mobilisation settlement <= 0.1 B
//   compaction    M = alpha S (z / z_ref)^delta                 alpha [-], delta [-] (K x alpha z_ref^-delta, n + delta)
//   inertia       M = S + q_i [A(z) (1 - exp(-z / l_m))         q_i = C_d rho (v^2 - v_sim^2) + rho c_v (v - v_sim) [Pa],
//                       + tau_t A_full exp(-z / l_t)]           l_m [m] mobilisation depth, tau_t [-] >= 0, l_t [m]
//   variable-area M = S (A(z) / A_full)^m                       m [-] (1 = the paper's revision)
//   datum         M(z) = S(z - delta_z)                         delta_z [m]
//   compliance    M(z) = F with F = S(z - C F)                  C = 1 / k_rig [m/N] >= 0
//   gain          M = g S                                       g [-]: load-cell gain error (recorded / true force)
//   offset        M = S + F_0                                   F_0 [N]: force offset / tare, present at z -> 0
// Instrument effects (gain, offset; datum and compliance are the rig's depth-side ones) each have a physical
// look-alike (gain: shape's pure scale-up; offset: a flat foot's cohesion, a datum shift at n ~ 1); the
// check that separates them is in docs/physics.md (instrument effects) and look_alikes() below.
// `unexplained` is a verdict, not an effect: a located mismatch no plausible candidate explains.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "terrafit/geometry/foot.h"

namespace terrafit::diagnosis {

enum class Effect {
  kNone,
  kCohesion,
  kOverburden,
  kFloor,
  kWall,
  kShape,
  kCompaction,
  kInertia,
  kVariableArea,
  kDatum,
  kCompliance,
  kGain,
  kOffset,
  kDrift,        // load-cell zero drift in time (a candidate only when REAL has a time column)
  kUnexplained,  // verdict only (not in the catalogue): a located mismatch no plausible candidate explains
};
// "none", "cohesion", "overburden", "floor", "wall", "shape", "compaction", "inertia", "variable-area",
// "datum", "compliance", "gain", "offset", "drift", "unexplained".
std::string_view to_string(Effect e);
// The effect a label names, whatever its case and separators ("Variable_Area"), or a synonym from the
// physics it stands for ("rolling-resistance" -> shape, "buoyancy" -> overburden, "null" -> none);
// nullopt for a label outside the catalogue.
std::optional<Effect> effect_from_label(std::string_view name);
// As effect_from_label; throws InputError naming the accepted values for a label outside the catalogue.
Effect effect_from_string(std::string_view name);
// Every effect except none, in catalogue order.
const std::vector<Effect>& catalogue();

struct EffectInfo {
  std::string title;      // "cohesion / capillary bonds"
  std::string equation;   // as in the table above
  std::string signature;  // what the mismatch looks like
};
const EffectInfo& info(Effect e);

// Whether an effect can act on this foot (variable-area needs a curved foot).
bool applies_to(Effect e, const geometry::Foot& foot);

// Whether an effect is an error of the instrument (load cell: gain, offset) rather than missing physics.
bool is_instrument(Effect e);
// The physical effects an instrument effect can look like on this foot's curves (gain: shape; offset:
// cohesion on a flat foot, datum); {} for a physical effect. When the curves cannot tell them apart the
// physical one is named first and the instrument one listed, with the measurement that separates them.
std::vector<Effect> look_alikes(Effect instrument, const geometry::Foot& foot);

// Scales the effects need (computed from the data and the foot).
struct EffectContext {
  const geometry::Foot* foot = nullptr;
  double z_lo = 0.0, z_hi = 0.0;  // depth range of the grid [m]
  double dz = 0.0;                // grid step [m]
  double width_m = 0.0;           // B: smaller footprint extent [m]
  double area_full_m2 = 0.0;      // A_full [m^2]
  double volume_hi_m3 = 0.0;      // V(z_hi) [m^3]
  double force_ref_N = 1.0;       // mean |S| on the grid [N] (> 0)
  double force_max_N = 1.0;       // max |S| on the grid [N] (> 0)
  double z_ref = 0.0;             // reference depth of the compaction term (geometric mid-range) [m]
  // REAL's time per depth on its loading rows, 1 / v from its time column (RigEvidence::speed_m_per_s) [s/m];
  // 0 = REAL has no time column (an effect in time, drift, is then not a candidate).
  double time_per_depth_s_per_m = 0.0;
  double area(double z) const;    // A(z), 0 above the surface
  double volume(double z) const;  // V(z), 0 above the surface
};
EffectContext make_context(const geometry::Foot& foot, const std::vector<double>& z_m,
                           const std::vector<double>& sim_N);
// Whether the pair's recordings allow effect e to be fitted (drift needs REAL's time column); true for the rest.
bool available(Effect e, const EffectContext& ctx);

// A parameter in the fit's internal, dimensionless units: physical = offset + scale * internal.
struct ParameterSpec {
  std::string name;              // physical name, e.g. "H"
  std::string unit;              // physical unit, e.g. "m"
  std::string meaning;           // "floor depth below the free surface"
  double offset = 0.0, scale = 1.0;
  double lo = 0.0, hi = 1.0;     // internal bounds
  std::vector<double> starts;    // internal start values tried (multi-start)
  // Fixed at `lo` this parameter gives the effect's simpler sub-form (e.g. a stress mobilised from first
  // contact on): the diagnosis fits both forms and keeps the one with the better information criterion.
  bool sub_form = false;
  // Where the bounds come from: "Vesic 1973: mobilised within 5-25 % of B", "fit range only" [short citation].
  std::string bound_source;
};
std::vector<ParameterSpec> parameters(Effect e, const EffectContext& ctx);

// A further form of an effect fitted alone (besides the full form and the sub_form one): the named parameters
// held at the given internal values. E.g. compaction's dense-bed form, delta held at 0.
struct HeldForm {
  std::vector<std::pair<std::string, double>> held;  // parameter name, internal value
};
std::vector<HeldForm> further_forms(Effect e);

using BaseFn = std::function<double(double z_m)>;
// The corrected curve M(z) for internal parameters p (parameters(e, ctx) order) applied to `base`.
double apply(Effect e, const EffectContext& ctx, const double* p, double z_m, const BaseFn& base);

}  // namespace terrafit::diagnosis
