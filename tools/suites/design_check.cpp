// `terrafit_design_check [CASES] [SEED]`: is the joint diagnosis's proposed next test right? (issue 17, "Must
// show"). Each case: one circular plate (radius 30-50 mm) pressed into a Bekker sand (k_c / b size effect) by
// SIM, and REAL with one effect drawn at random (overburden, cohesion, rig compliance, a grain-shape scale-up,
// load-cell gain) at a random magnitude, 3 replicates a side with 2 % correlated noise. When the one-plate
// verdict is ambiguous and a plate is proposed, that plate is "pressed" (its curves made from the same truth)
// and the two plates diagnosed jointly. Prints each case and the share of ambiguous cases the proposal
// resolved (the truth named first with none of the first verdict's look-alikes left), with its 95 % Wilson
// interval. The truths are closed forms close to the candidates' own: a check of the design logic, not of
// accuracy on foreign data. Slow (about 1 s a case); numbers go to docs/diagnosis.md, 8.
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

JointEntry entry(const std::string& label, double r, const std::function<double(double, const Law&, double)>& truth,
                 std::uint64_t seed) {
  const Law S = [r](double z) { return bekker(r, z); };
  JointEntry e;
  e.label = label;
  const auto sim = replicates(S, seed), real = replicates([&](double z) { return truth(r, S, z); }, seed + 1);
  e.sim = combine_replicates(sim);
  e.real = combine_replicates(real);
  e.replicates = ReplicateCurves{sim, real, {}, {}};
  e.foot.shape = geometry::FootShape::kCircular;
  e.foot.radius_m = r;
  e.foot.thickness_m = 0.01;
  return e;
}

}  // namespace

int main(int argc, char** argv) {
  const int cases = argc > 1 ? std::atoi(argv[1]) : 40;
  const std::uint64_t seed = argc > 2 ? std::strtoull(argv[2], nullptr, 10) : 20261224;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  const Effect effects[] = {Effect::kOverburden, Effect::kCohesion, Effect::kCompliance, Effect::kShape, Effect::kGain};
  int ambiguous = 0, proposed = 0, resolved = 0;
  for (int n = 0; n < cases; ++n) {
    const Effect truth_effect = effects[n % 5];
    const double r = 0.03 + 0.02 * u(rng), m = u(rng);  // plate radius [m]; magnitude in [0, 1)
    std::function<double(double, const Law&, double)> truth;
    switch (truth_effect) {
      case Effect::kOverburden: {
        const double g_v = 2e4 + 8e4 * m;  // [N/m^3]
        truth = [g_v](double rr, const Law& S, double z) { return S(z) + (z > 0 ? g_v * kPi * rr * rr * z : 0.0); };
        break;
      }
      case Effect::kCohesion: {
        const double q = 300 + 1500 * m;  // [Pa], mobilised over 1 mm
        truth = [q](double rr, const Law& S, double z) {
          return S(z) + (z > 0 ? q * kPi * rr * rr * (1 - std::exp(-z / 0.001)) : 0.0);
        };
        break;
      }
      case Effect::kCompliance: {
        const double C = 3e-6 + 1.2e-5 * m;  // [m/N]
        truth = [C](double, const Law& S, double z) {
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
        truth = [s](double, const Law& S, double z) { return s * S(z); };
      }
    }
    std::vector<JointEntry> es{entry("plate 1", r, truth, seed + 100 * n)};
    const JointDiagnosis d1 = diagnose_joint(es);
    std::string line = std::to_string(n) + " " + std::string(to_string(truth_effect)) + " r " +
                       std::to_string(r * 1e3).substr(0, 4) + " mm: " + std::string(to_string(d1.verdict.effect));
    if (!d1.verdict.ambiguous_with.empty()) {
      ++ambiguous;
      const ExperimentProposal& p = d1.verdict.proposal;
      if (!p.condition.empty()) {
        ++proposed;
        es.push_back(entry("proposed", p.foot.radius_m, truth, seed + 100 * n + 50));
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
        line += " (ambiguous; proposed r " + std::to_string(p.foot.radius_m * 1e3).substr(0, 4) + " mm) -> " +
                std::string(to_string(d2.verdict.effect)) + (ok ? " resolved" : " not resolved");
      } else {
        line += " (ambiguous; no foot size separates the look-alikes)";
      }
    }
    std::printf("%s\n", line.c_str());
  }
  const suites::Proportion p = suites::wilson(resolved, proposed);
  std::printf("ambiguous after one plate: %d of %d; a plate proposed: %d; resolved by pressing it: %s\n", ambiguous,
              cases, proposed, p.text().c_str());
  return 0;
}
