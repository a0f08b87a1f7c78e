// The joint diagnosis over several test conditions (include/terrafit/diagnosis/joint.h): three circular plates
// pressed into one sand on one rig, SIM a Bekker law whose pressure depends on the plate size (k_c / b), REAL
// the same with one effect added whose parameter is one value for all three plates. On one flat plate with
// n = 1 an overburden term, a grain-shape scale-up and rig compliance all bend the curve alike; across plate
// sizes they scale differently, and the joint fit must name the added one and recover its value.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <map>

#include "synthetic.h"
#include "terrafit/diagnosis/joint.h"
#include "terrafit/error.h"

namespace terrafit::diagnosis {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kKc = 2.0e4, kKphi = 5.0e5, kN = 1.0;  // Bekker k_c [N/m^(n+1)], k_phi [N/m^(n+2)], n [-]
constexpr double kRadii[3] = {0.03, 0.04, 0.05};         // 60, 80, 100 mm plates [m]

geometry::Foot plate(double r) {
  geometry::Foot f;
  f.shape = geometry::FootShape::kCircular;
  f.radius_m = r;
  f.thickness_m = 0.01;
  return f;
}

// Bekker's P = (k_c / b + k_phi) z^n on a plate of radius b [N].
double bekker(double r, double z) { return z <= 0 ? 0.0 : (kKc / r + kKphi) * std::pow(z, kN) * kPi * r * r; }

// Solves F = S(z - C F) by bisection (compliance C [m/N]).
double compliant(const std::function<double(double)>& S, double C, double z) {
  double lo = 0.0, hi = S(z);
  for (int it = 0; it < 200; ++it) {
    const double m = 0.5 * (lo + hi);
    (m - S(z - C * m) > 0 ? hi : lo) = m;
  }
  return 0.5 * (lo + hi);
}

// Three entries; `real_of(r, S)` gives REAL's mean curve for the plate of radius r with SIM's mean S.
std::vector<JointEntry> plates(
    const std::function<double(double, const std::function<double(double)>&, double)>& real_of,
    std::uint64_t seed) {
  std::vector<JointEntry> out;
  for (int k = 0; k < 3; ++k) {
    const double r = kRadii[k];
    const std::function<double(double)> S = [r](double z) { return bekker(r, z); };
    const auto sim = synth::replicated_curve(S, 0.02, 3.0, seed + 10 * k, 120, 0.03);
    const auto real = synth::replicated_curve([&](double z) { return real_of(r, S, z); }, 0.02, 3.0,
                                              seed + 10 * k + 5, 120, 0.03);
    JointEntry e;
    e.label = std::to_string(static_cast<int>(std::lround(2000 * r))) + " mm plate";
    e.sim = combine_replicates(sim);
    e.real = combine_replicates(real);
    e.replicates = ReplicateCurves{sim, real, {}, {}};
    e.foot = plate(r);
    out.push_back(e);
  }
  return out;
}

const JointParameter* shared(const JointDiagnosis& d, const std::string& name) {
  const JointCandidate* c = d.chosen();
  if (!c) return nullptr;
  for (const auto& p : c->parameters)
    if (p.name == name && !p.fixed) return &p;
  return nullptr;
}

TEST(DiagnosisJoint, ThreePlatesWithoutAnAddedEffectAreNone) {
  const auto d = diagnose_joint(plates([](double, const auto& S, double z) { return S(z); }, 101));
  EXPECT_EQ(d.verdict.effect, Effect::kNone) << d.verdict.text;
  ASSERT_EQ(d.single.size(), 3u);
}

TEST(DiagnosisJoint, OverburdenSharedOverThreePlatesIsNamedAndItsUnitWeightRecovered) {
  // A 5 % rise at 30 mm: one by one, the three plates name overburden, wall and shape, each ambiguous with
  // three or four others (seed 202); jointly overburden leads shape by 8 in the criterion.
  constexpr double g_v = 5.0e4;  // rho g N_q-like overburden coefficient [N/m^3]
  const auto d = diagnose_joint(plates(
      [](double r, const auto& S, double z) {
        const double A = kPi * r * r;
        return S(z) + (z > 0 ? g_v * A * z * (1.0 + 0.276 * z / (2 * r)) : 0.0);
      },
      202));
  ASSERT_EQ(d.verdict.effect, Effect::kOverburden) << d.verdict.text;
  const JointParameter* p = shared(d, "g_v");
  ASSERT_NE(p, nullptr);
  EXPECT_EQ(p->entries.size(), 3u);  // one value for the material
  EXPECT_GT(p->stderr_, 0.0);
  EXPECT_NEAR(p->value, g_v, 3.0 * p->stderr_) << d.verdict.text;
}

TEST(DiagnosisJoint, OneRigComplianceOverThreePlatesIsNamedAndRecovered) {
  // One by one the plates name compliance, shape, compliance, each ambiguous with three or four others (seed
  // 303); jointly compliance leads compaction by 7.
  constexpr double C = 1.0e-5;  // rig compliance [m/N]
  const auto d = diagnose_joint(plates([](double, const auto& S, double z) { return compliant(S, C, z); }, 303));
  ASSERT_EQ(d.verdict.effect, Effect::kCompliance) << d.verdict.text;
  const JointParameter* p = shared(d, "C");
  ASSERT_NE(p, nullptr);
  EXPECT_EQ(p->shared_over, "rig");
  EXPECT_NEAR(p->value, C, 3.0 * p->stderr_) << d.verdict.text;
}

TEST(DiagnosisJoint, OneEntryGivesTheSingleDiagnosisAlongsideAndRefusesNoEntries) {
  auto e = plates([](double, const auto& S, double z) { return S(z); }, 404);
  e.resize(1);
  const auto d = diagnose_joint(e);
  ASSERT_EQ(d.single.size(), 1u);
  EXPECT_EQ(d.verdict.effect, Effect::kNone);
  EXPECT_THROW(diagnose_joint({}), InputError);
  auto dup = plates([](double, const auto& S, double z) { return S(z); }, 405);
  dup[1].label = dup[0].label;
  EXPECT_THROW(diagnose_joint(dup), InputError);
}

}  // namespace
}  // namespace terrafit::diagnosis

namespace terrafit::diagnosis {
namespace {

// One plate with an overburden term: the look-alikes remain, and the proposal says which plate to press next.
// Pressing it (REAL from the same truth, SIM from the same Bekker law) must resolve what the first one could not.
TEST(DiagnosisJoint, TheProposedNextPlateSeparatesTheLookAlikesItWasProposedFor) {
  constexpr double g_v = 5.0e4;
  const auto truth = [](double r, const std::function<double(double)>& S, double z) {
    return S(z) + (z > 0 ? g_v * kPi * r * r * z * (1.0 + 0.276 * z / (2 * r)) : 0.0);
  };
  auto all = plates(truth, 606);
  std::vector<JointEntry> one{all[1]};
  one[0].sim_at = [](const geometry::Foot& f) {  // SIM is a model: its law gives it under any plate
    Curve c;
    for (int i = 0; i <= 120; ++i) {
      c.depth_m.push_back(0.03 * i / 120.0);
      c.force_N.push_back(bekker(f.radius_m, c.depth_m.back()));
    }
    return c;
  };
  const auto d1 = diagnose_joint(one);
  ASSERT_FALSE(d1.verdict.ambiguous_with.empty()) << d1.verdict.text;
  const ExperimentProposal& p = d1.verdict.proposal;
  ASSERT_FALSE(p.condition.empty()) << d1.verdict.text;
  const double r = p.foot.radius_m;
  const std::function<double(double)> S = [r](double z) { return bekker(r, z); };
  JointEntry next;
  next.label = "proposed plate";
  const auto sim = synth::replicated_curve(S, 0.02, 3.0, 6061, 120, 0.03);
  const auto real = synth::replicated_curve([&](double z) { return truth(r, S, z); }, 0.02, 3.0, 6062, 120, 0.03);
  next.sim = combine_replicates(sim);
  next.real = combine_replicates(real);
  next.replicates = ReplicateCurves{sim, real, {}, {}};
  next.foot = plate(r);
  one.push_back(next);
  const auto d2 = diagnose_joint(one);
  EXPECT_EQ(d2.verdict.effect, Effect::kOverburden) << d2.verdict.text;
  // What it was proposed for: each look-alike it separates is expected beyond the threshold with 80 % power
  // ((sqrt 2 + 0.84)^2 = 5.08) and is gone from the verdict's group once the plate is pressed.
  ASSERT_FALSE(p.separates.empty()) << d1.verdict.text;
  ASSERT_EQ(p.expected_delta.size() + 1, p.candidates.size());
  for (std::size_t u = 1; u < p.candidates.size(); ++u) {
    const bool sep = std::find(p.separates.begin(), p.separates.end(), p.candidates[u]) != p.separates.end();
    EXPECT_EQ(sep, p.expected_delta[u - 1] >= 5.08) << p.candidates[u] << " " << p.expected_delta[u - 1];
  }
  for (const std::string& id : p.separates)
    for (Effect e : d2.verdict.ambiguous_with) EXPECT_NE(to_string(e), id) << d2.verdict.text;
}

// REAL pressed faster than SIM (0.3 against 0.1 m/s) on `faster` of the three plates and at SIM's speed on the
// others, both speeds stated; REAL's mean from `real_of(r, S, z, fast)`.
std::vector<JointEntry> plates_at_speeds(
    const std::function<double(double, const std::function<double(double)>&, double, bool)>& real_of,
    const std::vector<bool>& faster, std::uint64_t seed) {
  std::vector<JointEntry> out;
  for (int k = 0; k < 3; ++k) {
    const bool fast = faster[static_cast<std::size_t>(k)];
    auto one = plates([&](double r, const std::function<double(double)>& S, double z) { return real_of(r, S, z, fast); },
                      seed + 100 * k);
    JointEntry e = one[static_cast<std::size_t>(k)];
    e.sim.meta.speed_m_per_s = 0.1;
    for (auto& c : e.replicates.sim) c.meta.speed_m_per_s = 0.1;
    e.speed_m_per_s = fast ? 0.3 : 0.1;
    out.push_back(e);
  }
  return out;
}

// A stress on the cross-section mobilised over 1 mm: cohesion's form, and inertia's at speed (q [Pa]).
double stress_on_area(double r, double z, double q) { return z > 0 ? q * kPi * r * r * -std::expm1(-z / 0.001) : 0.0; }

bool listed(const std::vector<Effect>& v, Effect e) { return std::find(v.begin(), v.end(), e) != v.end(); }

TEST(DiagnosisJoint, APlatePressedAtSimsSpeedHoldsInertiaOffItAndSeparatesInertiaFromCohesion) {
  // Cohesion: the same stress on every plate, whatever the speed; inertia: only where REAL was faster.
  const auto cohesive = [](double r, const std::function<double(double)>& S, double z, bool) {
    return S(z) + stress_on_area(r, z, 1500.0);
  };
  const auto rate = [](double r, const std::function<double(double)>& S, double z, bool fast) {
    return S(z) + (fast ? stress_on_area(r, z, 1500.0) : 0.0);
  };
  const std::vector<bool> faster{true, true, false};
  const auto dc = diagnose_joint(plates_at_speeds(cohesive, faster, 707));
  EXPECT_EQ(dc.verdict.effect, Effect::kCohesion) << dc.verdict.text;
  EXPECT_FALSE(listed(dc.verdict.ambiguous_with, Effect::kInertia)) << dc.verdict.text;
  const auto di = diagnose_joint(plates_at_speeds(rate, faster, 708));
  EXPECT_EQ(di.verdict.effect, Effect::kInertia) << di.verdict.text;
  EXPECT_FALSE(listed(di.verdict.ambiguous_with, Effect::kCohesion)) << di.verdict.text;
  // The plate at SIM's speed is held off inertia (no note of its own), not a reason to call inertia implausible.
  const JointCandidate* in = di.chosen();
  ASSERT_NE(in, nullptr);
  EXPECT_TRUE(in->plausible);
  for (const auto& n : in->notes) EXPECT_EQ(n.rfind(di.labels[2], 0), std::string::npos) << n;
}

TEST(DiagnosisJoint, ACohesionInertiaTieWithTheSpeedsStatedProposesPressingAtSimsSpeedAndThatTestResolvesIt) {
  const auto cohesive = [](double r, const std::function<double(double)>& S, double z, bool) {
    return S(z) + stress_on_area(r, z, 1500.0);
  };
  // One plate (80 mm), REAL faster than SIM: on a flat plate cohesion's stress and a rate-dependent stress are
  // the same curve.
  auto es = std::vector<JointEntry>{plates_at_speeds(cohesive, {true, true, true}, 709)[1]};
  const auto d1 = diagnose_joint(es);
  ASSERT_TRUE(d1.verdict.effect == Effect::kCohesion || d1.verdict.effect == Effect::kInertia) << d1.verdict.text;
  const Effect other = d1.verdict.effect == Effect::kCohesion ? Effect::kInertia : Effect::kCohesion;
  ASSERT_TRUE(listed(d1.verdict.ambiguous_with, other)) << d1.verdict.text;
  const ExperimentProposal& p = d1.verdict.proposal;
  ASSERT_EQ(p.kind, "speed") << d1.verdict.text;
  EXPECT_DOUBLE_EQ(p.value, 0.1);
  EXPECT_NE(std::find(p.separates.begin(), p.separates.end(), std::string(to_string(other))), p.separates.end())
      << d1.verdict.text;
  // Pressing it: the reference plate again, REAL at SIM's speed, the truth (cohesion) with new noise.
  std::size_t ref = 0;
  while (ref < es.size() && es[ref].label != p.reference) ++ref;
  ASSERT_LT(ref, es.size());
  auto again = plates_at_speeds(cohesive, {false, false, false}, 7090)[1];
  again.label = "again at SIM's speed";
  es.push_back(again);
  const auto d2 = diagnose_joint(es);
  EXPECT_EQ(d2.verdict.effect, Effect::kCohesion) << d2.verdict.text;
  EXPECT_FALSE(listed(d2.verdict.ambiguous_with, Effect::kInertia)) << d2.verdict.text;
}

}  // namespace
}  // namespace terrafit::diagnosis

namespace terrafit::diagnosis {
namespace {

std::string pavlov_plates(const char* box) {
  return std::string(TERRAFIT_SHARED_DIR) + "/data/pavlov-2022/pavlov_cmu_plate_sinkage_" + box + "_box.csv";
}

// A trial recorded through a rig of compliance C [m/N]: the frame's deflection C F added to the sinkage.
Curve through_rig(const Curve& t, double C) {
  Curve c = t;
  c.depth_m.clear();
  c.force_N.clear();
  c.time_s.clear();
  c.pressure_Pa.clear();
  c.sd_N.clear();
  c.sd_Pa.clear();
  for (std::size_t i = 0; i < t.size(); ++i) {
    const double z = t.depth_m[i] + C * t.force_N[i];
    if (!c.depth_m.empty() && z <= c.depth_m.back()) continue;  // a recording's depth only advances
    c.depth_m.push_back(z);
    c.force_N.push_back(t.force_N[i]);
  }
  return c;
}

// One box's three plate sizes (60, 80, 100 mm) as a joint case: REAL = the plate's three trials (optionally
// through a rig of compliance C), SIM = the model calibrated on them, F = K A z^n fitted to the pooled trials
// of that plate (least squares in log-log, which is all the calibration this test needs).
std::vector<JointEntry> measured_series(const char* box, double C) {
  const Recording rec = io::read_curve_csv(pavlov_plates(box));
  std::map<double, std::vector<Curve>> by_plate;
  for (const auto& c : rec.replicates) by_plate[std::stod(c.meta.extra.at("plate_diameter_m"))].push_back(c);
  std::vector<JointEntry> out;
  for (const auto& [diameter, trials] : by_plate) {
    JointEntry e;
    e.label = std::to_string(static_cast<int>(std::lround(diameter * 1e3))) + " mm plate";
    double sx = 0, sy = 0, sxx = 0, sxy = 0, m = 0, zmax = 0;
    for (const auto& t : trials)
      for (std::size_t i = 0; i < t.size(); ++i)
        if (t.depth_m[i] > 0.002 && t.force_N[i] > 0) {
          const double x = std::log(t.depth_m[i]), y = std::log(t.force_N[i]);
          sx += x, sy += y, sxx += x * x, sxy += x * y, ++m;
          zmax = std::max(zmax, t.depth_m[i]);
        }
    const double n = (m * sxy - sx * sy) / (m * sxx - sx * sx), lnk = (sy - n * sx) / m;
    Curve sim;
    for (int i = 1; i <= 200; ++i) {
      const double z = zmax * i / 200.0;
      sim.depth_m.push_back(z);
      sim.force_N.push_back(std::exp(lnk) * std::pow(z, n));
    }
    sim.meta.source = "model";
    std::vector<Curve> real;
    for (const auto& t : trials) real.push_back(C > 0 ? through_rig(t, C) : t);
    e.sim = sim;
    e.real = combine_replicates(real);
    e.replicates = ReplicateCurves{{sim}, real, {}, {}};
    e.foot.shape = geometry::FootShape::kCircular;
    e.foot.radius_m = diameter / 2;
    e.foot.thickness_m = 0.01;
    out.push_back(e);
  }
  return out;
}

TEST(DiagnosisJointMeasured, OneBoxsThreePlatesAgainstTheirCalibratedModelAreNoneAndAnAddedRigComplianceIsFound) {
  if (!std::filesystem::exists(pavlov_plates("large"))) GTEST_SKIP() << pavlov_plates("large") << " absent";
  constexpr double C = 1.0e-5;  // 3 mm of frame deflection at 300 N [m/N]
  for (const char* box : {"large", "small"}) {
    const auto null = diagnose_joint(measured_series(box, 0.0));
    EXPECT_EQ(null.verdict.effect, Effect::kNone) << box << " box: " << null.verdict.text;
  }
  // Large box (9 trials of 976-1524 rows): compliance named, one C for the three plates, within 5 % of the added
  // value (measured: 1.020e-5 +- 0.006e-5 m/N; one by one the plates name compaction, shape and compliance).
  // The 95 % interval (+-0.6 %) does NOT cover the 2 % bias: it is conditional on SIM, and SIM here is a model
  // calibrated on three trials whose own uncertainty the diagnosis does not yet propagate (docs/diagnosis.md 8).
  const auto large = diagnose_joint(measured_series("large", C));
  ASSERT_EQ(large.verdict.effect, Effect::kCompliance) << large.verdict.text;
  const JointParameter* p = shared(large, "C");
  ASSERT_NE(p, nullptr);
  EXPECT_EQ(p->entries.size(), 3u);
  EXPECT_NEAR(p->value, C, 0.05 * C) << large.verdict.text;
  EXPECT_GT(p->stderr_, 0.0);
  // Small box (421-1022 rows a trial): the data cannot tell compliance from a uniform scale-down (shape, gain);
  // compliance is named or listed, never missed (measured: shape named, compliance listed, dAICc 0.2).
  const auto small = diagnose_joint(measured_series("small", C));
  const auto& amb = small.verdict.ambiguous_with;
  EXPECT_TRUE(small.verdict.effect == Effect::kCompliance ||
              std::find(amb.begin(), amb.end(), Effect::kCompliance) != amb.end())
      << small.verdict.text;
}

}  // namespace
}  // namespace terrafit::diagnosis
