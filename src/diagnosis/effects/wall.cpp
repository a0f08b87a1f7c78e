// wall: side-wall confinement, M = S (1 + kappa w ln(1 + exp((z - z_w) / w)) (1 - exp(-z / l_w))).
// Physics and references: docs/physics.md, wall.
#include "diagnosis/effects/sub_model.h"

namespace terrafit::diagnosis::detail {
namespace {

double softplus(double x) { return x > 30 ? x : std::log1p(std::exp(x)); }

// Lower bound of kappa (internal): SIM's walls confining where REAL's do not remove at most 90 % of SIM's force.
// The factor's wall term kappa w softplus((z - z_w)/w) is largest at z_hi for the earliest onset z_w = z_lo - B/2:
// at most range + B/2 + w ln 2 (w = 0.03 range), so 1 + kappa (...) >= 0.1 needs kappa range >= -0.9 / (1 + B /
// (2 range) + 0.03 ln 2).
double kappa_lower(const EffectContext& c) {
  return -0.9 / (1.0 + 0.5 * width_of(c) / range_of(c) + 0.03 * std::log(2.0));
}

std::vector<ParameterSpec> parameters(const EffectContext& c) {
  const double range = range_of(c);
  const double B = width_of(c);
  const Bounds mob = mobilisation_bounds(c, range, B);
  // z_w may lie above the data, down to -B/2 (walls at the foot's rim, zero gap): the failure zone's reach
  // 4.8 (B/2 + z) meets walls closer than 2.4 B before first contact, and the walls confine from the surface on.
  return {{"z_w",
           "m",
           "depth at which the failure zone reaches the walls (< 0: already at first contact)",
           c.z_lo,
           range,
           std::min(0.0, (-0.5 * B - c.z_lo) / range),
           0.95,
           {0.1, 0.4, 0.7},
           false,
           "[-B/2, z_lo + 0.95 range]: -B/2 = walls at the foot's rim (reach 4.8 (B/2 + z), Prandtl zone at "
           "phi ~ "
           "32 deg); the onset must lie within the data"},
          {"kappa",
           "1/m",
           "relative stiffening per metre of depth beyond z_w (< 0: SIM's walls confine more than REAL's)",
           0.0,
           1.0 / range,
           kappa_lower(c),
           50.0,
           {0.3, 1.0},
           false,
           "> 0: REAL's walls confine more (narrower box); < 0: SIM's do (REAL's box wider), down to a factor "
           "0.1 at the deepest point for the earliest onset; upper bound 50 / range: fit range only"},
          {"l_w",
           "m",
           "settlement over which the wall's confinement is mobilised",
           0.0,
           range,
           mob.lo,
           mob.hi,
           {0.5 * mob.hi},
           true,
           kMobilisationSource}};
}

double apply(const EffectContext& c, const double* p, double z, const BaseFn& base) {
  const double range = range_of(c);
  // Walls within the failure zone's reach confine the plastic resistance, which is mobilised over l_w as
  // shape's factor is (l_w at its lower bound: confinement from first contact on). docs/physics.md, wall.
  const double zw = c.z_lo + p[0] * range, kappa = p[1] / range, w = 0.03 * range;
  const double mobilised = z > 0 ? -std::expm1(-z / (p[2] * range)) : 0.0;
  return base(z) * (1.0 + kappa * w * softplus((z - zw) / w) * mobilised);
}

void check(EffectCheck& k) {
  using text::fmt;
  const Conditions::Pair& width = k.cond.width;
  const calibration::Parameter* kappa = k.param("kappa");
  // The side that confines more: REAL (kappa > 0, REAL's container the narrower) or SIM (kappa < 0, REAL's
  // container the wider: the usual case of a small simulated box against a lab's).
  const bool sim_side = kappa && kappa->value < 0.0;
  const std::string real_w = width.both() ? fmt(width.real * 1e3) : "", sim_w = width.both() ? fmt(width.sim * 1e3) : "";
  if (!sim_side && width.both() && width.real >= (1.0 - kSameCondition) * width.sim)
    k.bad_c("REAL's container (" + real_w + " mm) is not narrower than SIM's (" + sim_w + " mm): no wall difference");
  else if (sim_side && width.both() && width.real <= (1.0 + kSameCondition) * width.sim)
    k.bad_c("REAL resists less, but its container (" + real_w + " mm) is not wider than SIM's (" + sim_w +
            " mm): no wall difference");
  else if (width.both())
    k.document(sim_side ? "REAL's container (" + real_w + " mm) is wider than SIM's (" + sim_w +
                              " mm): SIM's walls confine more"
                        : "REAL's container (" + real_w + " mm) is narrower than SIM's (" + sim_w + " mm)");
  // The walls that confine are the narrower container's: REAL's for kappa > 0, SIM's for kappa < 0.
  const double w_conf = sim_side ? width.sim : width.real;
  if (!std::isnan(w_conf) && k.c.plausible) {
    const double big = std::max(k.ctx.foot->extent_x_m(), k.ctx.foot->extent_y_m());
    const double gap = 0.5 * (w_conf - big);
    // Lateral reach of the Prandtl-type passive zone for phi ~ 32 deg: ~4.8 (B/2 + z) (docs/physics.md).
    const double onset = std::max(0.0, gap / 4.8 - 0.5 * k.ctx.width_m);
    if (gap <= 0)
      k.note("container narrower than the foot: wall check skipped");
    else if (onset > k.ctx.z_hi)
      k.bad_c("container too wide: the failure zone reaches the walls only at ~" + fmt(onset * 1e3) +
              " mm, below the deepest point");
    else {
      k.note_c("walls expected from ~" + fmt(onset * 1e3) + " mm for the given width");
      k.c.corroborated = true;
    }
  }
}

std::string phrase(const EffectPhrase& f) {
  using text::pm;
  const bool sim_side = f.P("kappa").value < 0.0;
  return std::string(sim_side ? "side-wall confinement in SIM's narrower container, absent from REAL's, "
                              : "side-wall confinement ") +
         "from " + pm(f.P("z_w"), 1e3, "mm") + " down (stiffening " +
         pm(f.P("kappa"), 0.1, "%/mm") +
         (f.held("l_w") ? std::string(")") : ", mobilised over " + pm(f.P("l_w"), 1e3, "mm") + ")");
}

}  // namespace

const EffectModel& wall_model() {
  static const EffectModel m = [] {
    EffectModel e;
    e.effect = Effect::kWall;
    e.name = "wall";
    e.synonyms = {"sidewall", "sidewalls", "walls", "confinement"};
    e.info = {
        "side-wall confinement", "M = S (1 + kappa w ln(1 + exp((z - z_w) / w)) (1 - exp(-z / l_w)))",
        "extra resistance growing once the failure zone reaches the walls at depth z_w, mobilised over a "
        "small settlement"};
    e.parameters = parameters;
    e.apply = apply;
    e.scaling = {
        {"z_w", SharedOver::kCondition,
         "the container width W: z_w = (W - B_max) / 2 / 4.8 - B/2 (the failure zone's reach 4.8 (B/2 + z))"},
        {"kappa", SharedOver::kMaterial, "relative stiffening per depth beyond the onset"},
        {"l_w", SharedOver::kFoot, "mobilisation settlement, a share of the foot's width B (<= 0.1 B)"}};
    e.condition = TestCondition::kContainerWidth;
    e.scaling_law =
        "wall: a factor on S from the depth where the failure zone 4.8 (B/2 + z) meets the walls, set "
        "by the container width and the foot's size; independent of speed and bed depth";
    e.magnitudes = {"kappa"};
    e.plausibility =
        "with a given container width the predicted onset lies within the data (the narrower container's); "
        "when both widths are known, REAL's container > 5 % narrower than SIM's for kappa > 0 and > 5 % wider "
        "for kappa < 0";
    e.plausibility_source =
        "Prandtl passive-zone reach (B/2 + z) tan(45 deg + phi/2) e^{(pi/2) tan phi} = 4.8 (B/2 "
        "+ z) at phi = 32 deg; docs/physics.md, wall";
    e.check = check;
    e.phrase = phrase;
    e.separations = {{Effect::kCompaction, "a test in a wider container", "the container width"},
                     {Effect::kOverburden, "a test in a wider container", "the container width"},
                     {Effect::kShape, "a test in a wider container", "the container width"}};
    return e;
  }();
  return m;
}

}  // namespace terrafit::diagnosis::detail
