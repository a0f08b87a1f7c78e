// inertia: rate dependence at speed, M = S + q_i [A(z) (1 - exp(-z / l_m)) + tau_t A_full exp(-z / l_t)], the
// first-contact transient F_t = tau_t q_i A_full (tau_t >= 0) of the sign of q_i.
// Physics and references: docs/physics.md, inertia.
#include "diagnosis/effects/sub_model.h"

namespace terrafit::diagnosis::detail {
namespace {

// Bulk density of dry sand assumed by the inertia check when REAL's is not documented [kg/m^3] (dry quartz
// sands 1300-1700).
constexpr double kAssumedBulkDensity = 1500.0;
// Bounds of a rate-dependent stress q_i <= rho (C_d,max dv^2 + c_max dv) (docs/physics.md, inertia).
constexpr double kMaxDragCoefficient = 20.0;  // [-]
constexpr double kMaxViscousSpeed = 100.0;    // [m/s]

std::vector<ParameterSpec> parameters(const EffectContext& c) {
  const double range = range_of(c);
  const double lmin = std::min(0.2, std::max(2.0 * c.dz, 0.005 * range) / range);
  return {{"q_i",
           "Pa",
           "rate-dependent stress on the cross-section, C_d rho (v^2 - v_sim^2) + rho c_v (v - v_sim)",
           0.0,
           c.force_ref_N / c.area_full_m2,
           -100.0,
           100.0,
           {0.05, 0.3},
           false,
           "> 0: REAL faster, < 0: REAL slower (the sign of v - v_sim); +-100 F_ref / A_full: fit range only "
           "(plausibility: |q_i| <= rho (20 |dv^2| + 100 m/s |dv|))"},
          {"tau_t",
           "-",
           "first-contact transient over the rate force on the full cross-section, F_t = tau_t q_i A_full",
           0.0,
           1.0,
           0.0,
           100.0,
           {0.5, 3.0},
           false,
           ">= 0: the transient has the sign of q_i (both grow with v - v_sim; docs/physics.md, inertia); 100: fit "
           "range only"},
          {"l_t",
           "m",
           "decay depth of the transient",
           0.0,
           range,
           lmin,
           0.3,
           {0.03, 0.1},
           false,
           "max(2 grid steps, 0.5 % range) (resolved) to 30 % of the range (a transient, not a trend)"},
          // lower bound 0.2 grid steps: 1 - e^{-z/l_m} > 0.99 from the first point on (no build-up)
          {"l_m",
           "m",
           "mobilisation depth over which the rate-dependent stress builds up",
           0.0,
           range,
           std::min(0.01, 0.2 * c.dz / range),
           0.5,
           {std::min(0.01, 0.2 * c.dz / range), 0.1},
           true,
           "0.2 grid steps (present from the first point: the sub-form) to 50 % of the range (DEM flat foot: "
           "2-4 mm)"}};
}

double apply(const EffectContext& c, const double* p, double z, const BaseFn& base) {
  const double range = range_of(c);
  // Rate-dependent stress q_i on the cross-section, building up over the mobilisation depth l_m
  // (1 - e^{-z/l_m}; l_m at its lower bound = present from first contact), plus the first-contact
  // transient F_t e^{-z/l_t}, F_t = tau_t q_i A_full with tau_t >= 0: the transient has the sign of the rate
  // stress by construction (docs/physics.md, inertia).
  const double q = p[0] * (c.force_ref_N / c.area_full_m2), tau = p[1], lt = p[2] * range;
  const double lm = p[3] * range;
  return base(z) +
         (z > 0 ? q * (c.area(z) * -std::expm1(-z / lm) + tau * c.area_full_m2 * std::exp(-z / lt)) : 0.0);
}

void check(EffectCheck& k) {
  using text::fmt;
  const Conditions::Pair& speed = k.cond.speed;
  const calibration::Parameter* q = k.param("q_i");
  // Inertia can only explain the part of the dynamic pressure that REAL has and SIM lacks:
  // q_i = C_d rho (v_real^2 - v_sim^2), with v_sim = 0 when SIM's speed is unknown.
  const double vs = std::isnan(speed.sim) ? 0.0 : speed.sim;
  // The rate-dependent stress and the impact transient both follow the sign of v_real - v_sim (a REAL slower than
  // its simulation resists less); the form ties the transient's sign to q_i's (tau_t >= 0), so only q_i's sign
  // is checked against the speeds.
  const bool slower = q && q->value < 0.0;
  if (std::isnan(speed.real)) {
    k.note("speed unknown: drag coefficient not checked");
  } else if (!slower && !(speed.real > vs)) {
    k.bad_c("REAL was not intruded faster than SIM (" + fmt(speed.real) + " vs " + fmt(vs) +
            " m/s): no inertial difference");
  } else if (slower && (std::isnan(speed.sim) || !(speed.real < (1.0 - kSameCondition) * speed.sim))) {
    k.bad_c(std::isnan(speed.sim) ? "REAL resists less at speed, but SIM's speed is not known"
                                  : "REAL resists less at speed, but was not intruded slower than SIM (" +
                                        fmt(speed.real) + " vs " + fmt(speed.sim) + " m/s)");
  } else if (q) {
    // A rate-dependent stress has an inertial part C_d rho (v^2 - v_sim^2) (C_d <= 20) and a viscous part
    // rho c_v (v - v_sim) (contact damping, force ~ v), bounded by the acoustic-impedance stress rho c v of a
    // velocity step (Joukowsky): c_v <= c_max = 100 m/s, the low end of the P-wave speed of loose dry sand
    // near the surface (Bachrach, Dvorkin & Nur 2000, Geophysics 65, 559). docs/physics.md, inertia.
    const double rho = std::isnan(k.cond.density.real) ? kAssumedBulkDensity : k.cond.density.real;
    const double rv2 = rho * std::fabs(speed.real * speed.real - vs * vs);
    const double rv1 = rho * std::fabs(speed.real - vs);
    const double cd = std::fabs(q->value) / rv2, cv = std::fabs(q->value) / rv1;
    k.note("all inertial: C_d = q_i / (rho (v_real^2 - v_sim^2)) = " + fmt(cd) +
           "; all viscous: c_v = q_i / (rho (v_real - v_sim)) = " + fmt(cv) + " m/s; at v = " +
           fmt(speed.real) + " m/s" + (vs > 0 ? " (SIM " + fmt(vs) + " m/s)" : std::string()));
    // The speeds differ the way the sign says, both known: a documented difference in the test conditions.
    k.c.corroborated = !std::isnan(speed.sim) && (slower ? speed.real < vs : speed.real > vs);
    if (k.c.corroborated)
      k.document(std::string("REAL was intruded ") + (slower ? "slower" : "faster") + " than SIM (" +
                 fmt(speed.real) + " vs " + fmt(speed.sim) + " m/s)");
    if (std::fabs(q->value) > kMaxDragCoefficient * rv2 + kMaxViscousSpeed * rv1)
      k.bad_c("needs a rate-dependent stress of " + fmt(q->value * 1e-3) + " kPa, more than " +
              fmt(kMaxDragCoefficient) + " rho dv^2 + " + fmt(kMaxViscousSpeed) +
              " m/s rho dv = " + fmt((kMaxDragCoefficient * rv2 + kMaxViscousSpeed * rv1) * 1e-3) +
              " kPa at the recorded speeds");
  }
}

std::string phrase(const EffectPhrase& f) {
  using text::pm;
  return "a rate-dependent (inertial / viscous) stress q_i = " + pm(f.P("q_i"), 1e-3, "kPa") +
         " on the cross-section" +
         (f.held("l_m") ? std::string() : ", built up over " + pm(f.P("l_m"), 1e3, "mm")) +
         ", with a first-contact transient of " + pm(f.P("tau_t"), 1.0, "") +
         " x q_i A_full decaying over " + pm(f.P("l_t"), 1e3, "mm");
}

}  // namespace

const EffectModel& inertia_model() {
  static const EffectModel m = [] {
    EffectModel e;
    e.effect = Effect::kInertia;
    e.name = "inertia";
    e.synonyms = {"inertialdrag", "drag", "speed"};
    e.info = {"inertia / rate dependence at speed",
              "M = S + q_i [A(z) (1 - exp(-z / l_m)) + tau_t A_full exp(-z / l_t)], q_i = C_d rho (v^2 - "
              "v_sim^2) + rho c_v (v - v_sim), tau_t >= 0",
              "extra force on the cross-section growing with speed (drag ~ v^2, contact damping ~ v), built "
              "up over a "
              "mobilisation depth, with a transient at first contact"};
    e.parameters = parameters;
    e.apply = apply;
    e.scaling = {
        {"q_i", SharedOver::kCondition,
         "the speeds: C_d rho (v^2 - v_sim^2) + rho c_v (v - v_sim), C_d and c_v material constants; force "
         "q_i A(z)"},
        {"tau_t", SharedOver::kCondition,
         "first-contact transient over the rate force q_i A_full: its dependence on the speed is not modelled"},
        {"l_t", SharedOver::kFoot, "decay depth of the transient"},
        {"l_m", SharedOver::kFoot, "mobilisation depth of the flow zone under the foot"}};
    e.condition = TestCondition::kSpeed;
    e.scaling_law =
        "inertia ∝ A(z) (C_d rho Δ(v²) + rho c_v Δv): scales with the cross-section and the speed "
        "difference; independent of bed depth and container width";
    e.magnitudes = {"q_i"};
    e.plausibility =
        "the sign of q_i (and of the transient tau_t q_i A_full, tau_t >= 0) that of v_real - v_sim (REAL slower "
        "needs both speeds known); |q_i| <= rho (20 "
        "|Δ(v²)| + 100 m/s |Δv|), rho = REAL's density or 1500 kg/m^3";
    e.plausibility_source =
        "C_d <= 20 (Katsuragi & Durian 2007 force law); c_v <= 100 m/s, the low end of loose dry "
        "sand's P-wave speed (Bachrach, Dvorkin & Nur 2000; Joukowsky stress); docs/physics.md, "
        "inertia";
    e.check = check;
    e.phrase = phrase;
    e.default_separation = "a test at a second intrusion speed";
    e.separation_priority = 3;
    return e;
  }();
  return m;
}

}  // namespace terrafit::diagnosis::detail
