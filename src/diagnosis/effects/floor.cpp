// floor: rigid container floor, M = S / (1 - exp(-(H - z) / lambda)).
// Physics and references: docs/physics.md, floor.
#include "diagnosis/effects/sub_model.h"

namespace terrafit::diagnosis::detail {
namespace {

std::vector<ParameterSpec> parameters(const EffectContext& c) {
  const double B = width_of(c);
  return {{"H",
           "m",
           "floor depth below the free surface",
           c.z_hi,
           B,
           0.002,
           5.0,
           {0.03, 0.15, 0.5},
           false,
           "(z_hi, z_hi + 5 B]: the singularity lies below the data (bound); 5 B: deeper floors are not felt "
           "(the pressure bulb reaches ~2-3 B, Poulos & Davis 1974)"},
          {"lambda",
           "m",
           "decay length of the floor's influence",
           0.0,
           B,
           0.005,
           3.0,
           {0.03, 0.1, 0.4},
           false,
           "[0.005 B, 3 B]: the pressure bulb's depth scale; fit range"}};
}

double apply(const EffectContext& c, const double* p, double z, const BaseFn& base) {
  const double B = width_of(c);
  const double H = c.z_hi + p[0] * B, lambda = p[1] * B;
  const double x = std::max((H - z) / lambda, 1e-6);
  return base(z) / (-std::expm1(-x));
}

void check(EffectCheck& k) {
  using text::fmt;
  const calibration::Parameter* H = k.param("H");
  const calibration::Parameter* lam = k.param("lambda");
  if (H && H->value <= k.ctx.z_hi) k.bad("floor above the deepest point");
  if (H && lam && lam->at_bound) k.note("floor decay length at its bound");
  const Conditions::Pair& bed = k.cond.bed_depth;
  // The floor explains a mismatch only if REAL's bed is the shallower one.
  if (bed.both() && bed.real >= (1.0 - kSameCondition) * bed.sim)
    k.bad_c("REAL's bed (" + fmt(bed.real * 1e3) + " mm) is not shallower than SIM's (" + fmt(bed.sim * 1e3) +
            " mm): no floor difference");
  else if (bed.both())
    k.document("REAL's bed (" + fmt(bed.real * 1e3) + " mm) is shallower than SIM's (" + fmt(bed.sim * 1e3) +
               " mm)");
  if (H && !std::isnan(bed.real) && k.c.plausible) {
    // The exponential form is a stand-in for the stiffening ahead of a rigid base: its singularity H
    // locates the floor only to within about one decay length lambda (plus the fit's own 3 sigma). It is
    // one-sided beyond that: the force diverges when the rigid core the foot pushes ahead of itself
    // (Prandtl's rigid wedge or cone, height (B/2) tan(45 deg + phi/2) ~ B at phi ~ 35 deg) jams against the
    // floor, so H may sit up to one foot width above the floor, never below it.
    const double tol = std::max(
        0.25 * bed.real, 3.0 * (std::isfinite(H->stderr_) ? H->stderr_ : 0.0) + (lam ? lam->value : 0.0));
    if (bed.real > k.ctx.z_hi + 3.0 * k.ctx.width_m)
      k.bad_c("the given bed depth (" + fmt(bed.real * 1e3) + " mm) puts the floor too deep to be felt");
    else if (H->value > bed.real + tol || H->value < bed.real - tol - k.ctx.width_m)
      k.bad_c("fitted floor depth " + fmt(H->value * 1e3) + " mm disagrees with the given bed depth " +
              fmt(bed.real * 1e3) + " mm");
    else {
      k.note_c("floor depth agrees with the given bed depth");
      k.c.corroborated = true;
    }
  }
}

std::string phrase(const EffectPhrase& f) {
  using text::pm;
  return "rigid floor at " + pm(f.P("H"), 1e3, "mm") + " below the surface (decay length " +
         pm(f.P("lambda"), 1e3, "mm") + ")";
}

}  // namespace

const EffectModel& floor_model() {
  static const EffectModel m = [] {
    EffectModel e;
    e.effect = Effect::kFloor;
    e.name = "floor";
    e.synonyms = {"rigidfloor", "containerfloor"};
    e.info = {"rigid container floor", "M = S / (1 - exp(-(H - z) / lambda))",
              "stiffening that grows roughly exponentially as the foot nears the floor"};
    e.parameters = parameters;
    e.apply = apply;
    e.scaling = {
        {"H", SharedOver::kCondition,
         "the bed depth: H = the given bed depth (to about lambda, and up to "
         "one foot width B above it)"},
        {"lambda", SharedOver::kFoot, "the pressure bulb's depth scale: proportional to the foot width B"}};
    e.condition = TestCondition::kBedDepth;
    e.scaling_law =
        "floor: a factor on S set by the bed depth H - z in units of the foot width (lambda ∝ B); "
        "independent of speed and container width";
    e.plausibility =
        "H below the deepest point; with a given bed depth H within max(25 %, 3 SE + lambda) of it "
        "(up to B more above), a bed deeper than z_hi + 3 B rules it out, and REAL's bed must be > 5 % "
        "shallower than SIM's when both are known";
    e.plausibility_source =
        "Prandtl's rigid core (height ~B at phi ~ 35 deg, Terzaghi 1943 ch. 8); docs/physics.md, "
        "floor; docs/diagnosis.md section 3 rule 4";
    e.check = check;
    e.phrase = phrase;
    e.separations = {
        {Effect::kWall, "a test in a deeper bed or a wider container", "the bed depth and container width"},
        {Effect::kCompaction, "a test in a deeper bed", "the bed depth"},
        {Effect::kOverburden, "a test in a deeper bed", "the bed depth"},
        {Effect::kShape, "a test in a deeper bed", "the bed depth"}};
    // H, lambda -> infinity at fixed (H - z) / lambda is a uniform factor: shape's pure scale-up.
    e.limits = {{Effect::kShape, "l_s"}};
    return e;
  }();
  return m;
}

}  // namespace terrafit::diagnosis::detail
