// compaction: denser packing, M = alpha S (z / z_ref)^delta + q_p A(z) (z / l_p) exp(1 - z / l_p).
// Physics and references: docs/physics.md, compaction.
#include "diagnosis/effects/sub_model.h"

namespace terrafit::diagnosis::detail {
namespace {

std::vector<ParameterSpec> parameters(const EffectContext& c) {
  const double range = range_of(c);
  const double B = width_of(c);
  // Peak of a dense bed (general shear): mobilised at a settlement l_p of 2-25 % of B (Vesic 1973), at
  // least one grid step so that the peak is resolved.
  const double lp_lo = std::max(c.dz, 0.02 * B) / range, lp_hi = std::max(lp_lo * 1.5, 0.25 * B / range);
  return {{"alpha",
           "-",
           "resistance factor at z_ref",
           0.0,
           1.0,
           0.1,
           10.0,
           {1.0},
           false,
           "0.1-10: fit range only (plausibility 0.4-2.5)"},
          {"delta",
           "-",
           "change of the exponent n",
           0.0,
           1.0,
           -1.5,
           1.5,
           {-0.2, 0.0, 0.2},
           false,
           "+-1.5: fit range (B-G exponents n of sands 0.5-2, Bekker 1969)"},
          {"q_p",
           "Pa",
           "peak excess stress of the dense bed on the cross-section (softening beyond l_p)",
           0.0,
           c.force_ref_N / c.area_full_m2,
           0.0,
           100.0,
           {0.05, 0.3},
           true,
           ">= 0 (a peak, not a dip); upper bound 100 F_ref / A_full: fit range only"},
          {"l_p",
           "m",
           "settlement at which the dense bed's peak is mobilised",
           0.0,
           range,
           lp_lo,
           lp_hi,
           {lp_lo, 0.5 * (lp_lo + lp_hi)},
           true,
           "max(one grid step, 0.02 B) to 0.25 B: general-shear peak within a settlement of 2-25 % of B "
           "(Vesic 1973)"}};
}

double apply(const EffectContext& c, const double* p, double z, const BaseFn& base) {
  const double range = range_of(c);
  const double zz = std::max(z, std::max(c.z_lo, 0.02 * c.z_hi));
  // Packing factor and exponent change, plus the dense bed's peak q_p A(z) (z/l_p) e^{1 - z/l_p}
  // (maximal at l_p, softening to the critical state beyond; docs/physics.md, compaction).
  const double lp = p[3] * range;
  const double peak = z > 0 && p[2] > 0 ? p[2] * (c.force_ref_N / c.area_full_m2) * c.area(z) * (z / lp) *
                                              std::exp(1.0 - z / lp)
                                        : 0.0;
  return p[0] * base(z) * std::pow(zz / c.z_ref, p[1]) + peak;
}

void check(EffectCheck& k) {
  using text::fmt;
  const calibration::Parameter* a = k.param("alpha");
  if (a && (a->value < 0.4 || a->value > 2.5)) k.bad("packing factor " + fmt(a->value) + " outside 0.4-2.5");
  // Compaction explains extra resistance only if REAL's bed is the denser one.
  const Conditions::Pair& rho = k.cond.density;
  if (rho.both() && rho.real <= (1.0 + kSameDensity) * rho.sim)
    k.bad_c("REAL's bed (" + fmt(rho.real, 4) + " kg/m^3) is not denser than SIM's (" + fmt(rho.sim, 4) +
            " kg/m^3): no compaction difference");
  else if (rho.both())
    k.document("REAL's bed (" + fmt(rho.real, 4) + " kg/m^3) is denser than SIM's (" + fmt(rho.sim, 4) +
               " kg/m^3)");
  // A dense bed's peak (general shear) softens towards the critical state beyond l_p: the bed is denser
  // (alpha >= 1) and its relative excess does not grow with depth as well (delta <= 0). docs/physics.md.
  const calibration::Parameter* q = k.param("q_p");
  const calibration::Parameter* d = k.param("delta");
  if (q && q->value > 0 && a && d && (a->value < 1.0 || d->value > 0.0))
    k.bad(std::string("a dense bed's peak with ") +
          (a->value < 1.0 ? "a looser bed (alpha < 1)" : "an excess growing with depth (delta > 0)") +
          " beyond it");
}

std::string phrase(const EffectPhrase& f) {
  using text::fmt, text::pm, text::mm;
  std::string t = std::string(f.P("alpha").value >= 1 ? "a denser (compacted) bed" : "a looser bed") +
                  ": resistance × " + pm(f.P("alpha"), 1.0, "") +
                  (f.held("delta") ? std::string(" at all depths") : " at " + mm(f.z_ref) + " mm");
  if (!f.held("delta"))
    t += ", exponent n " + std::string(f.P("delta").value >= 0 ? "+ " : "− ") +
         fmt(std::fabs(f.P("delta").value), 3) +
         (std::isfinite(f.P("delta").stderr_) ? " ± " + fmt(f.P("delta").stderr_, 2) : std::string());
  if (!f.held("q_p") && f.P("q_p").value > 0)
    t += ", with a dense-bed peak of " + pm(f.P("q_p"), 1e-3, "kPa") + " on the cross-section at " +
         pm(f.P("l_p"), 1e3, "mm") + " settlement, softening beyond (general shear)";
  return t;
}

}  // namespace

const EffectModel& compaction_model() {
  static const EffectModel m = [] {
    EffectModel e;
    e.effect = Effect::kCompaction;
    e.name = "compaction";
    e.synonyms = {"densepacking", "denserpacking"};
    e.info = {
        "denser packing (compaction)", "M = alpha S (z / z_ref)^delta + q_p A(z) (z / l_p) exp(1 - z / l_p)",
        "higher K and a changed exponent n: the gap grows (or shrinks) with depth; a dense bed adds a peak "
        "mobilised within a small settlement l_p and softening beyond it"};
    e.parameters = parameters;
    e.apply = apply;
    // Compaction's dense-bed form: the peak on a depth-uniform excess (delta held at 0; docs/physics.md).
    e.further_forms = {HeldForm{{{"delta", 0.0}}}};
    e.scaling = {
        {"alpha", SharedOver::kPreparation, "K x alpha z_ref^-delta: a factor of the prepared bed's packing"},
        {"delta", SharedOver::kPreparation, "n + delta: the prepared bed's exponent change"},
        {"q_p", SharedOver::kPreparation, "a stress of the dense bed: force q_p A(z), on the cross-section"},
        {"l_p", SharedOver::kFoot, "peak settlement, a share of the foot's width B (2-25 % of B)"}};
    e.condition = TestCondition::kBulkDensity;
    e.scaling_law =
        "compaction: a factor and exponent change on S set by the bed's packing (its bulk density), "
        "plus a peak ∝ A(z) at l_p ∝ B; independent of speed, bed depth and container width";
    e.plausibility =
        "0.4 <= alpha <= 2.5; a peak only with alpha >= 1 and delta <= 0; REAL's bed > 1 % denser than "
        "SIM's when both densities are known";
    e.plausibility_source =
        "Han et al. 2020 Sec. 3.4 (an empirical range); Vesic 1973 / Bolton 1986 (general-shear "
        "peak of a dense bed); docs/physics.md, compaction";
    e.check = check;
    e.phrase = phrase;
    e.separations = {
        {Effect::kShape, "the bed's bulk density or a cone-penetrometer profile (compaction changes both)"},
        {Effect::kOverburden,
         "the bed's bulk density or a cone-penetrometer profile (compaction changes both)"}};
    // delta = 0 (and no peak) is shape's pure scale-up.
    e.limits = {{Effect::kShape, "l_s"}};
    return e;
  }();
  return m;
}

}  // namespace terrafit::diagnosis::detail
