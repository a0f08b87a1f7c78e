// `terrafit_design_check [CASES] [SEED] [pressure|speeds]`: is the joint diagnosis's proposed next test right? (issue
// 17, "Must show"). Each case: one circular plate (radius 30-50 mm) pressed into a Bekker sand (k_c / b size effect)
// by SIM, and REAL with one effect drawn at random (overburden, cohesion, rig compliance, a grain-shape scale-up,
// load-cell gain) at a random magnitude, 3 replicates a side with 2 % correlated noise. SIM's law is given to the
// design (JointEntry::sim_at) unless `pressure` asks for the design's own pressure assumption. `speeds`: every
// case states REAL pressed at 0.3 m/s and SIM at 0.1 m/s, whatever its truth, and a rate-dependent stress (a stress
// on the cross-section only where REAL is faster) joins the truths; a proposal to press REAL at SIM's speed is then
// pressed at that speed. When the one-plate
// verdict is ambiguous and a plate is proposed, that plate is "pressed" (its curves made from the same truth,
// new noise) and the two plates diagnosed jointly. Prints each case and two shares with 95 % Wilson intervals:
// as proposed (the truth named first, and no look-alike the proposal said it separates left in one group with
// the first verdict's candidate) and fully resolved (the truth first with none of the first verdict's
// look-alikes left). The truths are closed forms close to the candidates' own: a check of the design logic, not
// of accuracy on foreign data. About 2 s a case; numbers go to docs/diagnosis.md, 8.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "suites/bench.h"
#include "terrafit/diagnosis/joint.h"

using namespace terrafit;
using namespace terrafit::diagnosis;

namespace {

constexpr double kPi = 3.14159265358979323846;
using Law = std::function<double(double)>;
// REAL's mean force [N] at depth z for a plate of radius r, SIM's law S, and whether REAL is pressed faster.
using Truth = std::function<double(double r, const Law& S, double z, bool faster)>;
constexpr double kSimSpeed = 0.1, kRealSpeed = 0.3;  // [m/s], `speeds` mode

double bekker(double r, double z) { return z <= 0 ? 0.0 : (2.0e4 / r + 5.0e5) * z * kPi * r * r; }

// n DEM-like replicates of mean(z): (1 + 0.02 u), u 80 % AR(1) (3 samples) + 20 % white.
std::vector<Curve> replicates(const Law& mean, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0, 1);
  const double rho = std::exp(-1.0 / 3.0);
  std::vector<Curve> out;
  for (int k = 0; k < 3; ++k) {
    Curve c;
    double u = g(rng);
    for (int i = 1; i <= 120; ++i) {
      u = rho * u + std::sqrt(1 - rho * rho) * g(rng);
      const double z = 0.03 * i / 120.0, e = std::sqrt(0.8) * u + std::sqrt(0.2) * g(rng);
      c.depth_m.push_back(z);
      c.force_N.push_back(mean(z) * (1.0 + 0.02 * e));
    }
    out.push_back(c);
  }
  return out;
}

// Whether SIM's law is given to the design (JointEntry::sim_at); off: the design's own pressure assumption.
bool g_sim_law = true;
// Whether the speeds are stated (`speeds` mode).
bool g_speeds = false;

JointEntry entry(const std::string& label, double r, const Truth& truth, std::uint64_t seed, bool faster = true) {
  const Law S = [r](double z) { return bekker(r, z); };
  JointEntry e;
  e.label = label;
  const bool fast = g_speeds && faster;
  auto sim = replicates(S, seed);
  const auto real = replicates([&](double z) { return truth(r, S, z, fast); }, seed + 1);
  if (g_speeds) {
    for (Curve& c : sim) c.meta.speed_m_per_s = kSimSpeed;
    e.speed_m_per_s = fast ? kRealSpeed : kSimSpeed;
  }
  e.sim = combine_replicates(sim);
  e.real = combine_replicates(real);
  e.replicates = ReplicateCurves{sim, real, {}, {}};
  e.foot.shape = geometry::FootShape::kCircular;
  e.foot.radius_m = r;
  e.foot.thickness_m = 0.01;
  if (g_sim_law)
    e.sim_at = [](const geometry::Foot& f) {
      Curve c;
      for (int i = 0; i <= 120; ++i) {
        c.depth_m.push_back(0.03 * i / 120.0);
        c.force_N.push_back(bekker(f.radius_m, c.depth_m.back()));
      }
      return c;
    };
  return e;
}

// " [a, b]": the look-alikes a verdict still lists (empty when none).
std::string look_alikes(const std::vector<Effect>& v) {
  std::string s;
  for (Effect e : v) s += (s.empty() ? " [" : ", ") + std::string(to_string(e));
  return s.empty() ? s : s + "]";
}

}  // namespace

int main(int argc, char** argv) {
  const int cases = argc > 1 ? std::atoi(argv[1]) : 40;
  const std::uint64_t seed = argc > 2 ? std::strtoull(argv[2], nullptr, 10) : 20261224;
  const std::string mode = argc > 3 ? argv[3] : "";
  g_sim_law = mode != "pressure";
  g_speeds = mode == "speeds";
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<Effect> effects{Effect::kOverburden, Effect::kCohesion, Effect::kCompliance, Effect::kShape, Effect::kGain};
  if (g_speeds) effects.push_back(Effect::kInertia);
  int ambiguous = 0, proposed = 0, resolved = 0, as_proposed = 0, by_speed = 0;
  for (int n = 0; n < cases; ++n) {
    const Effect truth_effect = effects[static_cast<std::size_t>(n) % effects.size()];
    const double r = 0.03 + 0.02 * u(rng), m = u(rng);  // plate radius [m]; magnitude in [0, 1)
    Truth truth;
    switch (truth_effect) {
      case Effect::kOverburden: {
        const double g_v = 2e4 + 8e4 * m;  // [N/m^3]
        truth = [g_v](double rr, const Law& S, double z, bool) {
          return S(z) + (z > 0 ? g_v * kPi * rr * rr * z : 0.0);
        };
        break;
      }
      case Effect::kCohesion:
      case Effect::kInertia: {
        // A stress q [Pa] on the cross-section mobilised over 1 mm. A rate-dependent stress acts only where REAL is
        // pressed faster, with the first-contact transient of an impact (0.3 q A decaying over 1 mm; the inertia
        // sub-model's form, docs/physics.md).
        const double q = 300 + 1500 * m;
        const bool rate = truth_effect == Effect::kInertia;
        truth = [q, rate](double rr, const Law& S, double z, bool faster) {
          if (z <= 0 || (rate && !faster)) return S(z);
          const double qa = q * kPi * rr * rr;
          return S(z) + qa * (1 - std::exp(-z / 0.001)) + (rate ? 0.3 * qa * std::exp(-z / 0.001) : 0.0);
        };
        break;
      }
      case Effect::kCompliance: {
        const double C = 3e-6 + 1.2e-5 * m;  // [m/N]
        truth = [C](double, const Law& S, double z, bool) {
          double lo = 0, hi = S(z);
          for (int it = 0; it < 100; ++it) {
            const double f = 0.5 * (lo + hi);
            (f - S(z - C * f) > 0 ? hi : lo) = f;
          }
          return 0.5 * (lo + hi);
        };
        break;
      }
      default: {  // shape and gain: the same uniform factor; which is true only names the case
        const double s = 1.04 + 0.12 * m;
        truth = [s](double, const Law& S, double z, bool) { return s * S(z); };
      }
    }
    std::vector<JointEntry> es{entry("plate 1", r, truth, seed + 100 * n)};
    const JointDiagnosis d1 = diagnose_joint(es);
    std::string line = std::to_string(n) + " " + std::string(to_string(truth_effect)) + " r " +
                       std::to_string(r * 1e3).substr(0, 4) + " mm: " + std::string(to_string(d1.verdict.effect)) + look_alikes(d1.verdict.ambiguous_with);
    if (!d1.verdict.ambiguous_with.empty()) {
      ++ambiguous;
      const ExperimentProposal& p = d1.verdict.proposal;
      if (!p.condition.empty()) {
        ++proposed;
        const bool speed = p.kind == "speed";
        by_speed += speed;
        es.push_back(entry("proposed", p.foot.radius_m, truth, seed + 100 * n + 50, !speed));
        const JointDiagnosis d2 = diagnose_joint(es);
        bool left = false;
        for (Effect a : d1.verdict.ambiguous_with)
          for (Effect b : d2.verdict.ambiguous_with) left = left || a == b;
        // shape and gain scale alike under every foot: either named with the other listed counts as resolved
        // only when no other look-alike remains.
        const bool alike = truth_effect == Effect::kShape || truth_effect == Effect::kGain;
        const bool named = d2.verdict.effect == truth_effect ||
                           (alike && (d2.verdict.effect == Effect::kShape || d2.verdict.effect == Effect::kGain));
        std::size_t extra = 0;
        for (Effect b : d2.verdict.ambiguous_with)
          if (!(alike && (b == Effect::kShape || b == Effect::kGain))) ++extra;
        const bool ok = named && (alike ? extra == 0 : !left);
        resolved += ok;
        // What the proposal promised: each look-alike it said the plate separates from the first verdict's
        // candidate is no longer in one group with it (either may be the one left).
        std::vector<Effect> group{d2.verdict.effect};
        group.insert(group.end(), d2.verdict.ambiguous_with.begin(), d2.verdict.ambiguous_with.end());
        auto in_group = [&group](Effect e) { return std::find(group.begin(), group.end(), e) != group.end(); };
        bool kept = false;
        for (const std::string& id : p.separates) kept = kept || (in_group(d1.verdict.effect) && in_group(effect_from_string(id)));
        // A uniform scale-up is also compaction's sub-form (alpha S, delta = 0): for these truths the three
        // are one curve family that no foot size separates, and naming any of them is naming the truth.
        const bool uniform = alike && (named || d2.verdict.effect == Effect::kCompaction);
        const bool ok_p = (named || uniform) && !kept;
        as_proposed += ok_p;
        line += " (ambiguous; proposed " +
                (speed ? std::string("SIM's speed") : "r " + std::to_string(p.foot.radius_m * 1e3).substr(0, 4) + " mm") +
                ") -> " +
                std::string(to_string(d2.verdict.effect)) + look_alikes(d2.verdict.ambiguous_with) +
                (ok ? " resolved" : ok_p ? " resolved as proposed" : " not resolved") + "; separates" +
                std::string(p.separates.empty() ? " none" : "");
        for (const std::string& id : p.separates) line += " " + id;
        if (!p.inseparable.empty()) line += "; alike";
        for (const std::string& id : p.inseparable) line += " " + id;
      } else {
        line += " (ambiguous; no proposed condition separates the look-alikes)";
      }
    }
    std::printf("%s\n", line.c_str());
  }
  std::printf("SIM under the proposed plate: %s; speeds %s\n", g_sim_law ? "SIM's law (sim_at)" : "the reference's pressure",
              g_speeds ? "stated (REAL 0.3 m/s, SIM 0.1 m/s, every case)" : "not stated");
  std::printf("ambiguous after one plate: %d of %d; a test proposed: %d (REAL at SIM's speed: %d)\n", ambiguous, cases,
              proposed, by_speed);
  std::printf("resolved by pressing it (truth first, no first look-alike left): %s of proposed, %s of ambiguous\n",
              suites::wilson(resolved, proposed).text().c_str(), suites::wilson(resolved, ambiguous).text().c_str());
  std::printf("as proposed (truth first, none of the look-alikes it was to separate left): %s of proposed, %s of "
              "ambiguous\n",
              suites::wilson(as_proposed, proposed).text().c_str(), suites::wilson(as_proposed, ambiguous).text().c_str());
  return 0;
}
