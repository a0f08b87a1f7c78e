// drift: the load cell's zero drifting in time, M(z) = S(z) + r t(z), t(z) = z / v the time since contact.
// Physics and references: docs/physics.md, instrument effects.
#include "diagnosis/effects/sub_model.h"

namespace terrafit::diagnosis::detail {
namespace {

constexpr const char* kDriftSeparation =
    "the load cell's zero after lift-off (a drift leaves it moved by r t; the sand's force is gone once the foot "
    "is out), or the same test at a second speed (a drift adds r z / v, the sand's force does not follow v)";

// The loading's duration over the grid, z_hi / v [s]; 1 s when REAL has no time column (the effect is then not a
// candidate, available() below, and the scale only keeps the specification finite).
double duration_s(const EffectContext& c) {
  const double t = c.z_hi * c.time_per_depth_s_per_m;
  return t > 0.0 ? t : 1.0;
}

std::vector<ParameterSpec> parameters(const EffectContext& c) {
  return {{"r",
           "N/s",
           "drift rate of the load cell's zero since contact",
           0.0,
           c.force_ref_N / duration_s(c),
           -10.0,
           10.0,
           {0.0, 0.2},
           false,
           "+-10 F_ref over the loading: fit range only (plausibility |r| t_test <= max S)"}};
}

// The zero moves by r per second from the tare taken at contact: at depth z the foot has been in the sand for
// z / v seconds (REAL's clock from its time column; the tare before contact is the offset effect's).
double apply(const EffectContext& c, const double* p, double z, const BaseFn& base) {
  const double rate = p[0] * c.force_ref_N / duration_s(c);
  return base(z) + rate * std::max(0.0, z) * c.time_per_depth_s_per_m;
}

bool available(const EffectContext& c) { return c.time_per_depth_s_per_m > 0.0; }

void check(EffectCheck& k) {
  using text::fmt;
  const calibration::Parameter* r = k.param("r");
  if (!r) return;
  const double t_test = duration_s(k.ctx);
  // A zero that wandered by more than the largest simulated force within one loading would have been seen on the
  // readout between tests (the same rule as the tare's).
  if (std::fabs(r->value) * t_test > k.ctx.force_max_N)
    k.bad("a drift of " + fmt(r->value * t_test) + " N over the " + fmt(t_test) +
          " s loading, larger than the largest simulated force " + fmt(k.ctx.force_max_N) + " N");
  // The zero after lift-off against the tare before contact (rig_evidence.h) measures the drift rate
  // independently of the loading curve: the fitted rate must match it within 3 combined SDs. A measured drift
  // beyond its noise names this effect like a documented difference; a mismatch rules it out.
  const RigEvidence* real = k.cond.real_rig;
  if (!real || !std::isfinite(real->drift_rate_N_per_s) || !std::isfinite(real->drift_rate_noise_N_per_s)) {
    k.note("REAL has no rows after lift-off with a tare before contact: its drift is not measured on the recording");
    return;
  }
  const double want = real->drift_rate_N_per_s, sd_want = real->drift_rate_noise_N_per_s;
  const double sd = std::hypot(std::isfinite(r->stderr_) ? r->stderr_ : 0.0, sd_want);
  const std::string measured = "REAL's zero moved " + fmt(real->zero_drift_N) + " +/- " +
                               fmt(real->zero_drift_noise_N, 2) + " N between before contact and after lift-off (" +
                               fmt(want) + " N/s)";
  if (std::fabs(r->value - want) > 3.0 * sd)
    k.bad(measured + ", not the " + fmt(r->value) + " N/s this drift needs");
  else if (std::fabs(want) > 3.0 * sd_want)
    k.document_measured(measured + ", the drift this fit needs");
  else
    k.note(measured + ", consistent with this drift");
}

std::string phrase(const EffectPhrase& f) {
  return "a load-cell drift of " + text::pm(f.P("r"), 1.0, "N/s") + " since contact, growing with time, not with depth";
}

// At constant speed r z / v is a force linear in depth: on a flat foot the overburden term gamma A z is one too.
std::vector<Effect> look_alikes(const geometry::Foot& foot) {
  if (foot.variable_area()) return {};
  return {Effect::kOverburden};
}

}  // namespace

const EffectModel& drift_model() {
  static const EffectModel m = [] {
    EffectModel e;
    e.effect = Effect::kDrift;
    e.name = "drift";
    e.synonyms = {"zerodrift", "loadcelldrift", "thermaldrift", "creepdrift"};
    e.info = {"load-cell zero drift in time", "M = S + r z / v (t = z / v from REAL's time column)",
              "a force growing with the time since contact, not with depth"};
    e.parameters = parameters;
    e.apply = apply;
    e.available = available;
    e.scaling = {{"r", SharedOver::kRig,
                  "one rate for the rig and session; at speed v it adds r z / v (half as much at twice the speed)"}};
    e.scaling_law = "drift: one rate r for the rig (per session), a force r t that follows time, not depth or foot";
    e.magnitudes = {"r"};
    e.plausibility = "|r| t_test <= max S";
    e.plausibility_source =
        "a zero that moved by more than the largest force within one loading would have been seen on the "
        "readout between tests (as for the tare); docs/physics.md, instrument effects";
    e.check = check;
    e.phrase = phrase;
    e.instrument = true;
    e.look_alikes = look_alikes;
    // A specific entry for gain (the same priority, 4): the pair's text does not depend on the order asked.
    e.separations = {{Effect::kOverburden, kDriftSeparation}, {Effect::kGain, kDriftSeparation}};
    e.default_separation = kDriftSeparation;
    e.separation_priority = 4;
    return e;
  }();
  return m;
}

}  // namespace terrafit::diagnosis::detail
