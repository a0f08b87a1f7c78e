// Open verdicts, instrument effects and input checks of the diagnosis (issue 16 parts 2, 3, 5; issue 15 part 4):
// `none` only for no mismatch beyond the noise, `unexplained` for a located mismatch no plausible effect
// explains, load-cell gain and tare against their physical look-alikes, curves that cannot be compared refused,
// and measured replicate-vs-replicate nulls (../shared/data/pavlov-2022, read in place, skipped when absent).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <sstream>
#include <stdexcept>

#include "diagnosis/synthetic.h"
#include "terrafit/diagnosis/diagnosis.h"
#include "terrafit/error.h"
#include "terrafit/io/csv.h"
#ifdef TERRAFIT_TEST_HAS_REPORT
#include "terrafit/report/report.h"
#endif

using namespace terrafit;
using namespace terrafit::diagnosis;
using namespace terrafit::diagnosis::synth;

namespace {

bool listed(const Diagnosis& d, Effect e) {
  return d.verdict.effect == e ||
         std::find(d.verdict.ambiguous_with.begin(), d.verdict.ambiguous_with.end(), e) != d.verdict.ambiguous_with.end();
}

const geometry::Foot& quarter_circular() {
  static const geometry::Foot f = geometry::Foot::paper(geometry::FootShape::kCircular, 0.25);
  return f;
}

}  // namespace

// ---- One bed against one bed (docs/diagnosis.md 1.5) --------------------------------------------------------
TEST(DiagnosisBedVsBed, TwoSingleDemBedsWithinThePreparationSpreadAreNoneAndBeyondItAreNamed) {
  // One DEM bed per side, 1 % correlated scatter over 200 points: within the curves, an 8 % scale-up is far
  // beyond the noise, but two prepared beds differ in level by 6.2 % RMS (288 bed-vs-bed nulls; prior 4 % per
  // bed). Between two beds it is `none`; against a model's curve (no preparation of its own) it is named.
  auto bed = [](double f, std::uint64_t seed, const char* source) {
    Curve c = replicated_curve([f](double z) { return f * dem_like_force(z); }, 0.01, 4.0, seed, 200)[0];
    c.meta.source = source;
    return c;
  };
  for (std::uint64_t seed = 1; seed <= 2; ++seed) {
    const Diagnosis beds = diagnose(bed(1.0, 900 + seed, "dem"), bed(1.08, 950 + seed, "dem"), quarter_circular());
    EXPECT_EQ(beds.verdict.effect, Effect::kNone) << beds.verdict.text;
    EXPECT_NEAR(beds.noise.prep_level_sd, std::sqrt(2.0) * 0.04, 1e-12);
    const Diagnosis model = diagnose(bed(1.0, 900 + seed, ""), bed(1.08, 950 + seed, "dem"), quarter_circular());
    EXPECT_TRUE(listed(model, Effect::kShape)) << model.verdict.text;
    EXPECT_EQ(model.noise.prep_level_sd, 0.0);
    // Beyond the spread: 1.5x is named (shape or its look-alikes, never none), 6x is never none.
    for (double f : {1.5, 6.0}) {
      const Diagnosis big = diagnose(bed(1.0, 900 + seed, "dem"), bed(f, 950 + seed, "dem"), quarter_circular());
      EXPECT_NE(big.verdict.effect, Effect::kNone) << f << ": " << big.verdict.text;
      if (f == 1.5) {
        EXPECT_TRUE(listed(big, Effect::kShape)) << big.verdict.text;
      }
    }
  }
}

// ---- Open verdicts -----------------------------------------------------------------------------------------
TEST(DiagnosisOpenVerdict, UniformScaleUpsOfSixTwoAndOnePointTwoAreNeverNone) {
  // REAL = f SIM on a DEM-like curve, three replicate beds per side with 3 % correlated scatter.
  for (double f : {6.0, 2.0, 1.2}) {
    for (std::uint64_t seed = 1; seed <= 2; ++seed) {
      const auto sim = replicated_curve(dem_like_force, 0.03, 4.0, 700 + seed);
      const auto real = replicated_curve([f](double z) { return f * dem_like_force(z); }, 0.03, 4.0, 800 + seed);
      const Diagnosis d = diagnose_replicated(sim, real, quarter_circular());
      SCOPED_TRACE("factor " + std::to_string(f) + " seed " + std::to_string(seed) + ": " + d.verdict.text);
      EXPECT_NE(d.verdict.effect, Effect::kNone);
      ASSERT_FALSE(d.intervals.empty());
      if (f == 6.0) {
        // More than particle shape (0.5-2.5) or a sensitivity mix-up (<= 3) explains, and no unit factor: an
        // open verdict with its best candidate, unless a form with an unbounded magnitude (a wall ramp from the
        // surface) reproduces it.
        if (d.verdict.effect == Effect::kUnexplained) {
          EXPECT_FALSE(d.verdict.best_candidate.empty());
          EXPECT_FALSE(d.verdict.unexplained_reason.empty());
        }
        // Among the scale-up forms alone, the verdict is unexplained and says what to check.
        DiagnoseOptions o;
        o.effects = {Effect::kShape, Effect::kGain, Effect::kCompaction};
        const Diagnosis u = diagnose_replicated(sim, real, quarter_circular(), o);
        EXPECT_EQ(u.verdict.effect, Effect::kUnexplained) << u.verdict.text;
        EXPECT_TRUE(u.verdict.best_candidate == "shape" || u.verdict.best_candidate == "gain") << u.verdict.best_candidate;
        ASSERT_FALSE(u.verdict.best_candidate_parameters.empty());
        EXPECT_NEAR(u.verdict.best_candidate_parameters.front().value, 6.0, 0.3);
        EXPECT_NE(u.verdict.text.find("scale-up"), std::string::npos) << u.verdict.text;
        EXPECT_NE(u.verdict.text.find("check the force units"), std::string::npos);
      } else {
        // A plausible scale-up: shape named or listed (on a flat foot with n ~ 1 overburden's V(z) = A z is
        // nearly a scale-up too); a gain the curves cannot tell from shape is listed, never named first.
        EXPECT_TRUE(listed(d, Effect::kShape));
        EXPECT_TRUE(listed(d, Effect::kGain));
        EXPECT_NE(d.verdict.effect, Effect::kGain);
        EXPECT_NE(d.verdict.effect, Effect::kUnexplained);
        for (const auto& c : d.candidates)
          if (c.id == "shape") {
            EXPECT_NEAR(c.parameters.front().value, f, 0.05 * f);
          }
      }
    }
  }
}

TEST(DiagnosisOpenVerdict, ALargeLocatedMismatchNoFormReproducesIsUnexplainedWithItsBestCandidate) {
  // REAL = SIM x (1 + 0.6 bump(z)), a bump centred at 5 mm that no effect forms; the located interval's mean
  // exceeds 3 noise SDs and 20 % of SIM, so the verdict cannot be none.
  auto real_mean = [](double z) { return dem_like_force(z) * (1.0 + 0.6 * std::exp(-std::pow((z - 0.005) / 0.0012, 2))); };
  const auto sim = replicated_curve(dem_like_force, 0.03, 4.0, 501);
  const auto real = replicated_curve(real_mean, 0.03, 4.0, 502);
  const Diagnosis d = diagnose_replicated(sim, real, quarter_circular());
  ASSERT_FALSE(d.intervals.empty());
  EXPECT_EQ(d.verdict.effect, Effect::kUnexplained) << d.verdict.text;
  EXPECT_FALSE(d.verdict.best_candidate.empty());
  EXPECT_FALSE(d.verdict.unexplained_reason.empty());
  EXPECT_DOUBLE_EQ(d.rmse_after_N, d.rmse_before_N);  // nothing is corrected
  const nlohmann::json j = to_json(d);
  EXPECT_EQ(j["verdict"]["effect"], "unexplained");
  EXPECT_EQ(j["verdict"]["best_candidate"]["id"], d.verdict.best_candidate);
  EXPECT_FALSE(j["verdict"]["best_candidate"]["parameters"].empty());
  EXPECT_FALSE(j["verdict"]["evidence"]["curves"].get<std::string>().empty());
  const std::string html = render_html(d, "bump");
  EXPECT_NE(html.find("magnitude it would need"), std::string::npos);
#ifdef TERRAFIT_TEST_HAS_REPORT
  // `terrafit report`'s diagnosis section from the JSON: the located interval and the best candidate.
  const report::html::Section sec = report::diagnosis_section(j, "bump");
  std::string text;
  for (const auto& b : sec.blocks) text += b;
  EXPECT_NE(text.find("best candidate: " + d.verdict.best_candidate), std::string::npos) << text;
  EXPECT_NE(text.find("magnitude it would need"), std::string::npos);
  EXPECT_NE(text.find("Located mismatch"), std::string::npos);
  EXPECT_NE(text.find("from the curves"), std::string::npos);
#endif
}

TEST(DiagnosisOpenVerdict, NullPairsStayNoneAndSayTheEvidenceComesFromTheCurvesAlone) {
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    const auto sim = replicated_curve(dem_like_force, 0.05, 4.0, 900 + seed);
    const auto real = replicated_curve(dem_like_force, 0.05, 4.0, 950 + seed);
    const Diagnosis d = diagnose_replicated(sim, real, quarter_circular());
    EXPECT_EQ(d.verdict.effect, Effect::kNone) << d.verdict.text;
    EXPECT_TRUE(d.verdict.best_candidate.empty());
    EXPECT_EQ(d.verdict.evidence_conditions, "no stated test condition bears on the verdict");
  }
}

// ---- Instrument effects ------------------------------------------------------------------------------------
TEST(DiagnosisInstrument, GainAndOffsetFollowTheirClosedForms) {
  const geometry::Foot& foot = quarter_circular();
  std::vector<double> z, s;
  for (int i = 1; i <= 50; ++i) {
    z.push_back(2e-4 * i);
    s.push_back(dem_like_force(z.back()));
  }
  const EffectContext ctx = make_context(foot, z, s);
  const BaseFn base = dem_like_force;
  const auto gp = parameters(Effect::kGain, ctx);
  const auto op = parameters(Effect::kOffset, ctx);
  ASSERT_EQ(gp.size(), 1u);
  ASSERT_EQ(op.size(), 1u);
  EXPECT_EQ(gp[0].unit, "-");
  EXPECT_EQ(op[0].unit, "N");
  const double g = 1.7, F0 = -2.5;
  const double pg[] = {(g - gp[0].offset) / gp[0].scale}, po[] = {(F0 - op[0].offset) / op[0].scale};
  for (double zz : {1e-5, 1e-3, 7e-3}) {
    EXPECT_NEAR(apply(Effect::kGain, ctx, pg, zz, base), g * dem_like_force(zz), 1e-9);
    EXPECT_NEAR(apply(Effect::kOffset, ctx, po, zz, base), dem_like_force(zz) + F0, 1e-9);  // there at z -> 0
  }
  EXPECT_TRUE(is_instrument(Effect::kGain) && is_instrument(Effect::kOffset) && !is_instrument(Effect::kShape));
  EXPECT_EQ(look_alikes(Effect::kGain, foot), std::vector<Effect>{Effect::kShape});
  EXPECT_EQ(effect_from_label("tare"), Effect::kOffset);
  EXPECT_EQ(effect_from_label("load-cell gain"), Effect::kGain);
  EXPECT_EQ(effect_from_label("unexplained"), Effect::kUnexplained);
  // In the catalogue (fitted), `unexplained` is not (a verdict only).
  const auto& cat = catalogue();
  EXPECT_NE(std::find(cat.begin(), cat.end(), Effect::kGain), cat.end());
  EXPECT_EQ(std::find(cat.begin(), cat.end(), Effect::kUnexplained), cat.end());
}

TEST(DiagnosisInstrument, AGainBeyondParticleShapeButWithinASensitivityMixUpIsNamedGain) {
  const auto sim = replicated_curve(dem_like_force, 0.03, 4.0, 1101);
  const auto real = replicated_curve([](double z) { return 2.8 * dem_like_force(z); }, 0.03, 4.0, 1102);
  const Diagnosis d = diagnose_replicated(sim, real, quarter_circular());
  ASSERT_EQ(d.verdict.effect, Effect::kGain) << d.verdict.text;
  EXPECT_NEAR(d.verdict.parameters.front().value, 2.8, 0.1);
}

TEST(DiagnosisInstrument, AForceRecordedInKgfIsAGainWithItsUnitFactor) {
  const auto sim = replicated_curve(dem_like_force, 0.03, 4.0, 1201);
  const auto real = replicated_curve([](double z) { return 9.80665 * dem_like_force(z); }, 0.03, 4.0, 1202);
  const Diagnosis d = diagnose_replicated(sim, real, quarter_circular());
  ASSERT_EQ(d.verdict.effect, Effect::kGain) << d.verdict.text;
  const CandidateFit* c = d.chosen();
  ASSERT_NE(c, nullptr);
  EXPECT_TRUE(std::any_of(c->notes.begin(), c->notes.end(), [](const std::string& n) { return n.find("kgf") != std::string::npos; }));
}

TEST(DiagnosisInstrument, AShapeFactorMobilisedOverASettlementIsShapeNotGain) {
  // The first contacts do not feel shape's factor: s = 1.6 mobilised over l_s = 0.6 mm (B = 25 mm), sampled
  // finely from 0.1 mm. A gain scales from the first point and fits worse.
  const double s = 1.6, ls = 6e-4;
  auto real_mean = [&](double z) { return dem_like_force(z) * (1.0 + (s - 1.0) * -std::expm1(-z / ls)); };
  const auto sim = replicated_curve(dem_like_force, 0.02, 4.0, 1301, 100);
  const auto real = replicated_curve(real_mean, 0.02, 4.0, 1302, 100);
  const Diagnosis d = diagnose_replicated(sim, real, quarter_circular());
  ASSERT_EQ(d.verdict.effect, Effect::kShape) << d.verdict.text;
  const CandidateFit* gain = nullptr;
  for (const auto& c : d.candidates)
    if (c.id == "gain") gain = &c;
  ASSERT_NE(gain, nullptr);
  EXPECT_GT(gain->aicc - d.chosen()->aicc, 2.0);  // the curves themselves tell them apart
}

TEST(DiagnosisInstrument, ATareOnACurvedFootIsAnOffsetNotCohesion) {
  // A constant +10 N at every depth (z -> 0 included) on a hemisphere: cohesion grows with the contact area
  // A(z) and cannot reproduce it.
  const geometry::Foot foot = geometry::Foot::paper(geometry::FootShape::kHemispherical, 0.25);
  auto sim_mean = [](double z) { return z <= 0 ? 0.0 : 4e5 * std::pow(z, 1.6); };
  const auto sim = replicated_curve(sim_mean, 0.03, 4.0, 1401);
  const auto real = replicated_curve([&](double z) { return sim_mean(z) + 10.0; }, 0.03, 4.0, 1402);
  const Diagnosis d = diagnose_replicated(sim, real, foot);
  ASSERT_EQ(d.verdict.effect, Effect::kOffset) << d.verdict.text;
  EXPECT_NEAR(d.verdict.parameters.front().value, 10.0, 1.0);
}

TEST(DiagnosisInstrument, ATareOnAFlatFootIsCohesionsLookAlikeAndListedWithTheSeparatingMeasurement) {
  // On a flat foot in full contact cohesion's q_c A is a constant force too: the curves cannot tell it from a
  // tare; the physical effect is named, the offset listed, and the force before contact would decide.
  const auto sim = replicated_curve(dem_like_force, 0.03, 4.0, 1501);
  const auto real = replicated_curve([](double z) { return dem_like_force(z) + 4.0; }, 0.03, 4.0, 1502);
  const Diagnosis d = diagnose_replicated(sim, real, quarter_circular());
  ASSERT_NE(d.verdict.effect, Effect::kNone) << d.verdict.text;
  ASSERT_NE(d.verdict.effect, Effect::kUnexplained) << d.verdict.text;
  EXPECT_TRUE(listed(d, Effect::kOffset)) << d.verdict.text;
  if (d.verdict.effect != Effect::kOffset) {
    EXPECT_FALSE(is_instrument(d.verdict.effect));
  }
}

// ---- Input checks (issue 15 part 4) ------------------------------------------------------------------------
namespace {
Curve line_curve(double slope, const std::string& foot = "", const std::string& scale = "") {
  Curve c;
  for (int i = 1; i <= 60; ++i) {
    c.depth_m.push_back(5e-4 * i);
    c.force_N.push_back(slope * c.depth_m.back());
  }
  c.meta.foot = foot;
  if (!scale.empty()) c.meta.extra["foot_scale"] = scale;
  return c;
}
std::string error_of(const Curve& sim, const Curve& real, const geometry::Foot& foot) {
  try {
    diagnose(sim, real, foot);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(DiagnosisInput, ASimWithNoForceIsRefusedNotCalledNone) {
  const geometry::Foot foot = geometry::Foot::paper(geometry::FootShape::kCircular);
  const std::string e = error_of(line_curve(0.0), line_curve(1e3), foot);  // 0 N against up to 30 N
  EXPECT_NE(e.find("SIM has no force"), std::string::npos) << e;
  EXPECT_NE(error_of(line_curve(1e3), line_curve(0.0), foot).find("REAL has no force"), std::string::npos);
  // A SIM in kN against a REAL in N is a gain to report, not a refusal.
  EXPECT_EQ(error_of(line_curve(1.0), line_curve(1e3), foot), "");
}

TEST(DiagnosisInput, CurvesOfDifferentFeetOrFootScalesAreRefused) {
  const geometry::Foot foot = geometry::Foot::paper(geometry::FootShape::kCircular);
  const std::string e = error_of(line_curve(1e3, "circular"), line_curve(1.2e3, "semi-cylindrical"), foot);
  EXPECT_NE(e.find("SIM's foot (# foot: circular) differs from REAL's (# foot: semi-cylindrical)"), std::string::npos) << e;
  const std::string s = error_of(line_curve(1e3, "circular", "0.25"), line_curve(1.2e3, "circular", "0.5"), foot);
  EXPECT_NE(s.find("foot scale"), std::string::npos) << s;
  // The same foot spelt differently, and scales within 1 %, are one foot.
  EXPECT_EQ(error_of(line_curve(1e3, "Circular", "0.25"), line_curve(1.2e3, "circular", "0.2501"), foot), "");
  // A foot given by the caller that differs from the curves' is used, with a warning.
  const Diagnosis d = diagnose(line_curve(1e3, "hemispherical"), line_curve(1e3, "hemispherical"), foot);
  EXPECT_TRUE(std::any_of(d.warnings.begin(), d.warnings.end(),
                          [](const std::string& w) { return w.find("differs from the one the curves name") != std::string::npos; }));
}

// ---- Measured replicate nulls ------------------------------------------------------------------------------
namespace {

std::string pavlov_dir() { return std::string(TERRAFIT_SHARED_DIR) + "/data/pavlov-2022"; }

// trial -> plate diameter [m], from the raw CSV (the curve reader keeps the trials, not this column).
std::map<std::string, double> plate_of_trial(const std::string& path) {
  std::istringstream in(io::read_file(path));
  std::string line;
  std::getline(in, line);
  std::map<std::string, double> out;
  while (std::getline(in, line)) {
    const auto a = line.find(','), b = line.find(',', a + 1);
    if (a != std::string::npos && b != std::string::npos) out[line.substr(0, a)] = std::stod(line.substr(a + 1, b - a - 1));
  }
  return out;
}

}  // namespace

TEST(DiagnosisMeasuredNulls, TrialsOfOnePlateInOneBoxAgainstEachOtherAreNoneForEveryPlateAndBox) {
  // Every plate (60, 80, 100 mm) in both boxes: two trials as SIM's replicates against the third as REAL (the
  // last trial of each plate held out: 6 nulls; every trial held out, 18 nulls, was checked the same way:
  // docs/diagnosis.md 1.5; the speed is bench_diagnose's to measure, not a test's). Separately prepared beds differ in level by 3.5-8.5 % (one 100 mm set 16 %).
  if (!std::filesystem::exists(pavlov_dir())) GTEST_SKIP() << pavlov_dir() << " absent";
  int nulls = 0;
  for (const char* box : {"large", "small"}) {
    const std::string path = pavlov_dir() + "/pavlov_cmu_plate_sinkage_" + box + "_box.csv";
    const Recording rec = io::read_curve_csv(path);
    const auto plate = plate_of_trial(path);
    std::map<double, std::vector<Curve>> by_plate;
    for (const auto& c : rec.replicates) by_plate[plate.at(c.replicate)].push_back(c);
    for (const auto& [diameter, trials] : by_plate) {
      ASSERT_EQ(trials.size(), 3u);
      geometry::Foot foot;
      foot.shape = geometry::FootShape::kCircular;
      foot.radius_m = diameter / 2;
      foot.thickness_m = 0.01;
      for (std::size_t k = trials.size() - 1; k < trials.size(); ++k) {
        std::vector<Curve> sim;
        for (std::size_t j = 0; j < trials.size(); ++j)
          if (j != k) sim.push_back(trials[j]);
        const Diagnosis d = diagnose(combine_replicates(sim), trials[k], foot, {}, ReplicateCurves{sim, {trials[k]}, {}, {}});
        ++nulls;
        EXPECT_EQ(d.verdict.effect, Effect::kNone)
            << box << " box, " << diameter * 1e3 << " mm plate, REAL = " << trials[k].replicate << ": " << d.verdict.text
            << " [noise: " << d.noise.method << "]";
      }
    }
  }
  EXPECT_EQ(nulls, 6);
}

// ---- Evidence from the recording's own rows (issue 16 parts 3-4; rig_evidence.h) -----------------------------
namespace {
const CandidateFit* candidate(const Diagnosis& d, const std::string& id) {
  for (const auto& c : d.candidates)
    if (c.id == id) return &c;
  return nullptr;
}
bool has_note(const CandidateFit& c, const std::string& part) {
  return std::any_of(c.notes.begin(), c.notes.end(), [&](const std::string& n) { return n.find(part) != std::string::npos; });
}
}  // namespace

TEST(DiagnosisRigEvidence, AMeasuredTareBeforeContactNamesTheOffsetOnAFlatFootAndAZeroOneRulesItOut) {
  // The flat-foot tare of the test above, which the curves cannot tell from cohesion: the force REAL's cell read
  // before contact decides. 4.0 +/- 0.05 N measured: the offset is named; 0.0 +/- 0.05 N: it is ruled out.
  const auto sim = replicated_curve(dem_like_force, 0.03, 4.0, 1501);
  const auto real = replicated_curve([](double z) { return dem_like_force(z) + 4.0; }, 0.03, 4.0, 1502);
  RigEvidence tare;
  tare.tare_N = 4.0, tare.tare_noise_N = 0.05, tare.tare_replicates = 3;
  const Diagnosis named = diagnose(combine_replicates(sim), combine_replicates(real), quarter_circular(), {},
                                   ReplicateCurves{sim, real, {}, tare});
  ASSERT_EQ(named.verdict.effect, Effect::kOffset) << named.verdict.text;
  EXPECT_NEAR(named.verdict.parameters.front().value, 4.0, 0.5);
  EXPECT_NE(named.verdict.text.find("before contact"), std::string::npos) << named.verdict.text;
  RigEvidence zero = tare;
  zero.tare_N = 0.0;
  const Diagnosis other = diagnose(combine_replicates(sim), combine_replicates(real), quarter_circular(), {},
                                   ReplicateCurves{sim, real, {}, zero});
  ASSERT_NE(other.verdict.effect, Effect::kNone) << other.verdict.text;
  EXPECT_NE(other.verdict.effect, Effect::kOffset) << other.verdict.text;
  EXPECT_FALSE(listed(other, Effect::kOffset)) << other.verdict.text;
  const CandidateFit* off = candidate(other, "offset");
  ASSERT_NE(off, nullptr);
  EXPECT_FALSE(off->plausible);
  EXPECT_TRUE(has_note(*off, "before contact")) << off->notes.front();
}

TEST(DiagnosisRigEvidence, AnUnloadingThatBarelyReboundsRulesOutRigComplianceAndOneThatReboundsAllowsIt) {
  // REAL = SIM behind a rig of compliance C = 7.5e-5 m/N (F = S(z - C F), solved by bisection): 1.5 mm of
  // the 10 mm at the deepest point. REAL's unloading springing back 1 um/N bounds C far below that; 200 um/N
  // leaves it possible.
  const double C = 7.5e-5;
  auto behind_rig = [C](double z) {
    double lo = 0.0, hi = dem_like_force(z);
    for (int i = 0; i < 100; ++i) {
      const double f = 0.5 * (lo + hi);
      (f - dem_like_force(z - C * f) > 0 ? hi : lo) = f;
    }
    return 0.5 * (lo + hi);
  };
  const auto sim = replicated_curve(dem_like_force, 0.03, 4.0, 1601);
  const auto real = replicated_curve(behind_rig, 0.03, 4.0, 1602);
  RigEvidence rigid, springy;
  rigid.max_compliance_m_per_N = 1e-6, rigid.unloading_branches = 3;
  springy.max_compliance_m_per_N = 2e-4, springy.unloading_branches = 3;
  const Diagnosis a = diagnose(combine_replicates(sim), combine_replicates(real), quarter_circular(), {},
                               ReplicateCurves{sim, real, {}, rigid});
  const CandidateFit* ca = candidate(a, "compliance");
  ASSERT_NE(ca, nullptr);
  EXPECT_FALSE(ca->plausible);
  EXPECT_TRUE(has_note(*ca, "springs back only")) << (ca->notes.empty() ? "" : ca->notes.front());
  EXPECT_NE(a.verdict.effect, Effect::kCompliance) << a.verdict.text;
  const Diagnosis b = diagnose(combine_replicates(sim), combine_replicates(real), quarter_circular(), {},
                               ReplicateCurves{sim, real, {}, springy});
  const CandidateFit* cb = candidate(b, "compliance");
  ASSERT_NE(cb, nullptr);
  EXPECT_TRUE(has_note(*cb, "within the bound")) << (cb->notes.empty() ? "" : cb->notes.front());
  EXPECT_NE(b.verdict.effect, Effect::kNone) << b.verdict.text;
}

TEST(DiagnosisRigEvidence, ARecordingsPreContactRowsReachTheDiagnosisThroughTheReader) {
  // Three trials per side as CSV text, REAL's with 5 pre-contact rows reading 4 N and every row 4 N higher:
  // the Recording overload measures the tare and reports it.
  auto csv = [](const std::vector<Curve>& reps, double tare, bool precontact) {
    std::string text = "trial,depth_m,force_N\n";
    for (std::size_t r = 0; r < reps.size(); ++r) {
      if (precontact)
        for (int i = 5; i >= 1; --i) text += std::to_string(r + 1) + "," + std::to_string(-1e-4 * i) + "," +
                                             std::to_string(tare + (i % 2 ? 0.02 : -0.02)) + "\n";
      for (std::size_t i = 0; i < reps[r].size(); ++i)
        text += std::to_string(r + 1) + "," + std::to_string(reps[r].depth_m[i]) + "," +
                std::to_string(reps[r].force_N[i] + tare) + "\n";
    }
    return text;
  };
  const auto sim = replicated_curve(dem_like_force, 0.03, 4.0, 1501);
  const auto real = replicated_curve(dem_like_force, 0.03, 4.0, 1502);
  const Recording rs = io::parse_curve_csv(csv(sim, 0.0, false), "sim.csv");
  const Recording rr = io::parse_curve_csv(csv(real, 4.0, true), "real.csv");
  const Diagnosis d = diagnose(rs, rr, quarter_circular());
  ASSERT_FALSE(d.rig_evidence.empty());
  EXPECT_NE(d.rig_evidence.front().find("REAL: force before contact (tare) 4"), std::string::npos)
      << d.rig_evidence.front();
  EXPECT_EQ(d.verdict.effect, Effect::kOffset) << d.verdict.text;
}

namespace {
// Three trials per side as CSV text with a time column, the rig pressing at 5 mm/s: 5 rows just above the
// surface (0.01 mm apart) reading the tare 0, the loading rows, then the foot lifted out in 24 rows of 0.5 mm.
// The cell's zero drifts at `rate` N/s from the tare on (`rate` 0: no drift); `extra(z)` is a force of the sand
// added to the loading rows only (gone once the foot is out).
std::string timed_csv(const std::vector<Curve>& reps, double rate, const std::function<double(double)>& extra,
                      bool with_time = true) {
  constexpr double v = 5e-3;  // [m/s]
  std::ostringstream os;
  os.precision(10);
  os << (with_time ? "trial,depth_m,force_N,time_s\n" : "trial,depth_m,force_N\n");
  for (std::size_t r = 0; r < reps.size(); ++r) {
    auto row = [&](double z, double f, double t) {
      os << r + 1 << "," << z << "," << f;
      if (with_time) os << "," << t;
      os << "\n";
    };
    const double t_c = 5 * 1e-5 / v;  // contact time; the tare's median row is 0.006 s before it
    for (int i = 5; i >= 1; --i) row(-1e-5 * i, (i % 2 ? 0.01 : -0.01) + rate * (t_c - 1e-5 * i / v - 0.006), t_c - 1e-5 * i / v);
    double t = t_c;
    for (std::size_t i = 0; i < reps[r].size(); ++i) {
      t = t_c + reps[r].depth_m[i] / v;
      row(reps[r].depth_m[i], reps[r].force_N[i] + extra(reps[r].depth_m[i]) + rate * (t - t_c + 0.006), t);
    }
    const double z_end = reps[r].depth_m.back();
    for (int j = 1; j <= 24; ++j) {
      const double tj = t + j * 0.5e-3 / v;
      row(z_end - j * 0.5e-3, (j % 2 ? 0.01 : -0.01) + rate * (tj - t_c + 0.006), tj);
    }
  }
  return os.str();
}
}  // namespace

TEST(DiagnosisRigEvidence, AZeroDriftingInTimeIsNamedDriftWhenTheZeroAfterLiftOffShowsIt) {
  // REAL = SIM read through a cell whose zero drifts 3 N/s (6 N over the 2 s loading, 19 % of the force at
  // 10 mm): on the flat foot r z / v is a force linear in depth like overburden's; the zero after lift-off
  // (here 3 N/s x 2.4 s) measures the rate and names the drift.
  const auto sim = replicated_curve(dem_like_force, 0.03, 4.0, 1701);
  const auto real = replicated_curve(dem_like_force, 0.03, 4.0, 1702);
  const auto none = [](double) { return 0.0; };
  const Recording rs = io::parse_curve_csv(timed_csv(sim, 0.0, none), "sim.csv");
  const Recording rr = io::parse_curve_csv(timed_csv(real, 3.0, none), "real.csv");
  const Diagnosis d = diagnose(rs, rr, quarter_circular());
  ASSERT_EQ(d.verdict.effect, Effect::kDrift) << d.verdict.text;
  EXPECT_NEAR(d.verdict.parameters.front().value, 3.0, 0.3);
  EXPECT_EQ(d.verdict.parameters.front().unit, "N/s");
  EXPECT_NE(d.verdict.text.find("after lift-off"), std::string::npos) << d.verdict.text;
}

TEST(DiagnosisRigEvidence, ALinearForceOfTheSandWithTheZeroBackAfterLiftOffRulesOutDrift) {
  // The same 6 N ramp, now a force of the sand (overburden-like, 600 N/m of depth): the cell reads the tare
  // again after lift-off, so the drift it would need is ruled out.
  const auto sim = replicated_curve(dem_like_force, 0.03, 4.0, 1701);
  const auto real = replicated_curve(dem_like_force, 0.03, 4.0, 1702);
  const auto ramp = [](double z) { return 600.0 * z; };
  const Recording rs = io::parse_curve_csv(timed_csv(sim, 0.0, [](double) { return 0.0; }), "sim.csv");
  const Recording rr = io::parse_curve_csv(timed_csv(real, 0.0, ramp), "real.csv");
  const Diagnosis d = diagnose(rs, rr, quarter_circular());
  ASSERT_NE(d.verdict.effect, Effect::kNone) << d.verdict.text;
  EXPECT_FALSE(listed(d, Effect::kDrift)) << d.verdict.text;
  const CandidateFit* dr = candidate(d, "drift");
  ASSERT_NE(dr, nullptr);
  EXPECT_FALSE(dr->plausible);
  EXPECT_TRUE(has_note(*dr, "after lift-off")) << (dr->notes.empty() ? "" : dr->notes.front());
}

TEST(DiagnosisRigEvidence, WithoutATimeColumnDriftIsNoCandidate) {
  // The drifting recording of the first drift test without its time column: nothing tells time from depth, so
  // drift is not fitted (a force linear in depth stays the sand's look-alikes').
  const auto sim = replicated_curve(dem_like_force, 0.03, 4.0, 1701);
  const auto real = replicated_curve(dem_like_force, 0.03, 4.0, 1702);
  const auto none = [](double) { return 0.0; };
  const Recording rs = io::parse_curve_csv(timed_csv(sim, 0.0, none, false), "sim.csv");
  const Recording rr = io::parse_curve_csv(timed_csv(real, 3.0, none, false), "real.csv");
  const Diagnosis d = diagnose(rs, rr, quarter_circular());
  EXPECT_EQ(candidate(d, "drift"), nullptr);
  EXPECT_NE(d.verdict.effect, Effect::kDrift);
  EXPECT_NE(d.verdict.effect, Effect::kNone) << d.verdict.text;
}

// ---- Conditions on the milder side: REAL in a wider box or slower than its simulation ------------------------
namespace {
std::vector<Curve> with_conditions(std::vector<Curve> reps, double width_m, double speed_m_per_s) {
  for (auto& c : reps) c.meta.container_width_m = width_m, c.meta.speed_m_per_s = speed_m_per_s;
  return reps;
}
const calibration::Parameter& param_of(const Diagnosis& d, const std::string& name) {
  const auto& ps = d.verdict.parameters;
  const auto it = std::find_if(ps.begin(), ps.end(), [&](const auto& p) { return p.name == name; });
  if (it == ps.end()) throw std::runtime_error("no parameter " + name + " in the verdict");
  return *it;
}
}  // namespace

TEST(DiagnosisMilderSide, ARealInAWiderBoxThanItsSimulationIsTheWallEffectOnSimsSide) {
  // SIM in a 50 mm box confines the quarter-scale circular foot (28 mm) from first contact; REAL in a 60 mm box
  // resists 25 % less at 10 mm, the gap growing with depth (the seed-42 DEM draw measured -18 to -30 %): the
  // wall effect with kappa < 0, SIM's walls confining. The same curves documented with REAL in the narrower box
  // rule it out.
  const auto sim = with_conditions(replicated_curve(dem_like_force, 0.03, 4.0, 1801), 0.05, 0.1);
  const auto real_mean = [](double z) { return dem_like_force(z) * (1.0 - 25.0 * z); };
  const auto real = with_conditions(replicated_curve(real_mean, 0.03, 4.0, 1802), 0.06, 0.1);
  const Diagnosis d = diagnose_replicated(sim, real, quarter_circular());
  ASSERT_EQ(d.verdict.effect, Effect::kWall) << d.verdict.text;
  EXPECT_LT(param_of(d, "kappa").value, 0.0);
  EXPECT_NE(d.verdict.text.find("SIM's narrower container"), std::string::npos) << d.verdict.text;
  const auto narrower = with_conditions(replicated_curve(real_mean, 0.03, 4.0, 1802), 0.04, 0.1);
  const Diagnosis n = diagnose_replicated(sim, narrower, quarter_circular());
  EXPECT_NE(n.verdict.effect, Effect::kWall) << n.verdict.text;
  const CandidateFit* w = candidate(n, "wall");
  ASSERT_NE(w, nullptr);
  EXPECT_FALSE(w->plausible && w->parameters[1].value < 0.0) << "a weaker REAL in a narrower box is no wall effect";
}

TEST(DiagnosisMilderSide, ARealPressedSlowerThanItsSimulationIsInertiaWithANegativeStress) {
  // SIM at 0.1 m/s, REAL at 0.07 m/s, REAL lower by q_i A(z) with q_i = -4 kPa (2.5 N on the 28 mm foot, within
  // |q_i| <= rho (20 |dv^2| + 100 m/s |dv|) = 4.7 kPa at 1500 kg/m^3): inertia named with q_i < 0. Documented
  // the other way round (REAL faster), the negative stress is ruled out.
  const geometry::Foot& foot = quarter_circular();
  const auto sim = with_conditions(replicated_curve(dem_like_force, 0.03, 4.0, 1901), 0.05, 0.1);
  const auto real_mean = [&foot](double z) { return dem_like_force(z) - 4000.0 * foot.cross_section_m2(z); };
  const auto real = with_conditions(replicated_curve(real_mean, 0.03, 4.0, 1902), 0.05, 0.07);
  const Diagnosis d = diagnose_replicated(sim, real, foot);
  ASSERT_EQ(d.verdict.effect, Effect::kInertia) << d.verdict.text;
  const CandidateFit* in = candidate(d, "inertia");
  ASSERT_NE(in, nullptr);
  EXPECT_TRUE(in->plausible) << (in->notes.empty() ? "" : in->notes.back());
  EXPECT_LT(in->parameters[0].value, 0.0);
  EXPECT_TRUE(has_note(*in, "slower than SIM")) << (in->notes.empty() ? "" : in->notes.back());
  const auto faster = with_conditions(replicated_curve(real_mean, 0.03, 4.0, 1902), 0.05, 0.15);
  const Diagnosis f = diagnose_replicated(sim, faster, foot);
  const CandidateFit* inf = candidate(f, "inertia");
  ASSERT_NE(inf, nullptr);
  EXPECT_FALSE(inf->plausible && inf->parameters[0].value < 0.0) << "a weaker REAL pressed faster is no inertia";
}
