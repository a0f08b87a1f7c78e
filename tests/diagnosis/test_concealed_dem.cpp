// The DEM-made part of the concealed suite (generate_dem_pairs, docs/concealed-dem.md) and `diagnose --confirm`
// (confirm_in_dem): the plan covers every DEM-producible effect for two feet x two magnitudes plus null pairs,
// SIM and REAL never share a bed, cohesion acts between grains only; and a tiny confirm runs end to end.
#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <set>

#include "terrafit/diagnosis/concealed.h"
#include "terrafit/diagnosis/confirm.h"
#include "terrafit/diagnosis/diagnosis.h"
#include "terrafit/error.h"
#include "terrafit/io/csv.h"
#if defined(TERRAFIT_TEST_HAS_DEM)
#include "terrafit/dem/scenario.h"
#endif

namespace fs = std::filesystem;
using namespace terrafit;
using namespace terrafit::diagnosis;

#if defined(TERRAFIT_TEST_HAS_DEM)

namespace {

DemSuitePlan plan() {
  DemSuiteOptions o;
  o.out_dir = (fs::temp_directory_path() / "terrafit_dem_plan").string();
  return dem_suite_plan(o);
}

DemSuitePlan plan_of(const std::string& magnitude, std::uint64_t seed) {
  DemSuiteOptions o;
  o.out_dir = (fs::temp_directory_path() / "terrafit_dem_plan").string();
  o.magnitude = magnitude;
  o.seed = seed;
  return dem_suite_plan(o);
}

std::map<std::string, nlohmann::json> run_scenarios(const DemSuitePlan& p) {
  std::map<std::string, nlohmann::json> m;
  for (const auto& r : p.runs) m[r.key] = nlohmann::json::parse(r.scenario_json);
  return m;
}

}  // namespace

TEST(ConcealedDem, MagnitudeSubsetKeepsTheNullPairsAndOneMagnitudeOfEveryEffect) {
  // A cheaper fresh validation draw: --dem-magnitude large --seed 7 plans 6 effects x 2 feet + the 4 nulls,
  // on beds whose seeds differ from the bundled suite's.
  const DemSuitePlan p = plan_of("large", 7);
  ASSERT_EQ(p.pairs.size(), 16u);
  int nulls = 0;
  for (const auto& ps : p.pairs) {
    if (ps.effect == "none") ++nulls;
    else EXPECT_EQ(ps.magnitude, "large") << ps.id;
  }
  EXPECT_EQ(nulls, 4);
  std::set<std::uint64_t> fresh, bundled;
  for (const auto& [k, js] : p.beds) fresh.insert(nlohmann::json::parse(js)["bed"]["seed"].get<std::uint64_t>());
  for (const auto& [k, js] : plan().beds) bundled.insert(nlohmann::json::parse(js)["bed"]["seed"].get<std::uint64_t>());
  for (std::uint64_t sd : fresh) EXPECT_EQ(bundled.count(sd), 0u) << sd;
  EXPECT_THROW(plan_of("medium", 7), InputError);
}

TEST(ConcealedDem, OtherFeetGetEveryEffectOnTheSameBedsAndUnknownFeetAreRejected) {
  // --dem-feet rectangular,semicylindrical: a fresh draw on the paper's other two feet; the beds are the
  // circular plan's (a bed does not depend on the foot), the runs and pairs are the named feet's only.
  DemSuiteOptions o;
  o.out_dir = (fs::temp_directory_path() / "terrafit_dem_plan").string();
  o.magnitude = "large";
  o.seed = 8;
  o.feet = {"rectangular", "semicylindrical"};
  const DemSuitePlan p = dem_suite_plan(o);
  // The large wall pair of the rectangular foot is not drawn: its 35 mm sole plus two 3.2 mm grains does not fit
  // the 40 mm box; the key's settings say so.
  ASSERT_EQ(p.pairs.size(), 15u);
  std::map<std::string, std::set<std::string>> feet;
  for (const auto& ps : p.pairs) feet[ps.effect].insert(ps.foot);
  for (const char* e : {"none", "cohesion", "shape", "compaction", "floor", "inertia"})
    EXPECT_EQ(feet[e], (std::set<std::string>{"rectangular", "semicylindrical"})) << e;
  EXPECT_EQ(feet["wall"], (std::set<std::string>{"semicylindrical"}));
  ASSERT_TRUE(p.settings.contains("skipped"));
  ASSERT_EQ(p.settings["skipped"].size(), 1u);
  EXPECT_NE(p.settings["skipped"][0].get<std::string>().find("wall large on the rectangular foot"), std::string::npos);
  o.magnitude = "small";  // the 44 mm box holds it
  EXPECT_FALSE(dem_suite_plan(o).settings.contains("skipped"));
  o.magnitude = "large";
  for (const auto& [key, js] : run_scenarios(p)) {
    const std::string foot = js["foot"].get<std::string>();
    EXPECT_TRUE(foot == "rectangular" || foot == "semicylindrical") << key;
  }
  DemSuiteOptions circ = o;
  circ.feet = {"circular"};
  EXPECT_EQ(dem_suite_plan(circ).beds.size(), p.beds.size());
  o.feet = {"square"};
  EXPECT_THROW(dem_suite_plan(o), InputError);
  o.feet = {"circular", "circular"};
  EXPECT_THROW(dem_suite_plan(o), InputError);
  o.feet.clear();
  EXPECT_THROW(dem_suite_plan(o), InputError);
}

TEST(ConcealedDem, PlanCoversEveryDemEffectForTwoFeetAndTwoMagnitudes) {
  const DemSuitePlan p = plan();
  EXPECT_FALSE(p.settings.contains("skipped"));  // both feet fit every box of the design
  std::map<std::string, std::set<std::string>> feet, mags;
  std::set<std::string> ids;
  int nulls = 0;
  for (const auto& ps : p.pairs) {
    EXPECT_TRUE(ids.insert(ps.id).second) << "duplicate id " << ps.id;
    feet[ps.effect].insert(ps.foot);
    mags[ps.effect + "/" + ps.foot].insert(ps.magnitude);
    EXPECT_EQ(ps.sim_runs.size(), 5u) << ps.id;  // 5 bed seeds per curve, as the paper's 5 repeats
    EXPECT_EQ(ps.real_runs.size(), 5u) << ps.id;
    if (ps.effect == "none") ++nulls;
  }
  EXPECT_GE(nulls, 3);
  for (const char* e : {"cohesion", "shape", "compaction", "floor", "wall", "inertia"}) {
    EXPECT_GE(feet[e].size(), 2u) << e;
    for (const auto& f : feet[e]) EXPECT_GE(mags[std::string(e) + "/" + f].size(), 2u) << e << " " << f;
  }
}

TEST(ConcealedDem, SimAndRealNeverShareABedAndNullsShareThePhysics) {
  const DemSuitePlan p = plan();
  std::map<std::string, std::string> bed_of;
  for (const auto& r : p.runs) bed_of[r.key] = r.bed;
  const auto sc = run_scenarios(p);
  for (const auto& ps : p.pairs) {
    std::set<std::string> sim_beds;
    for (const auto& k : ps.sim_runs) sim_beds.insert(bed_of.at(k));
    for (const auto& k : ps.real_runs) EXPECT_EQ(sim_beds.count(bed_of.at(k)), 0u) << ps.id << ": " << k;
    if (ps.effect == "none") {
      // Same physics and intrusion; only the bed (seed) differs.
      nlohmann::json a = sc.at(ps.sim_runs.front()), b = sc.at(ps.real_runs.front());
      for (auto* j : {&a, &b}) {
        j->erase("bed_file");
        (*j)["bed"].erase("seed");
      }
      EXPECT_EQ(a, b) << ps.id;
    }
  }
}

TEST(ConcealedDem, CohesionActsBetweenGrainsOnlyOnABedPreparedWithoutIt) {
  const DemSuitePlan p = plan();
  const auto sc = run_scenarios(p);
  std::map<std::string, nlohmann::json> beds;
  for (const auto& [k, j] : p.beds) beds[k] = nlohmann::json::parse(j);
  std::map<std::string, std::string> bed_of;
  for (const auto& r : p.runs) bed_of[r.key] = r.bed;
  int n = 0;
  for (const auto& ps : p.pairs) {
    if (ps.effect != "cohesion") continue;
    for (const auto& k : ps.real_runs) {
      const auto& j = sc.at(k);
      EXPECT_EQ(j["physics"]["cohesion"], "sjkr");
      EXPECT_GT(j["sand_parameters"]["particle_particle"]["cohesion_energy_density_J_m3"].get<double>(), 0.0);
      EXPECT_EQ(j["sand_parameters"]["particle_foot"]["cohesion_energy_density_J_m3"].get<double>(), 0.0);
      EXPECT_EQ(beds.at(bed_of.at(k))["physics"]["cohesion"], "none");
      ++n;
    }
    for (const auto& k : ps.sim_runs) EXPECT_EQ(sc.at(k)["physics"]["cohesion"], "none");
  }
  EXPECT_EQ(n, 4 * 5);  // 4 cohesion pairs x 5 replicates
}

TEST(ConcealedDem, ConfirmLadderSwitchesCohesionOnGrainsNotTheFoot) {
  const DemSuitePlan p = plan();
  Diagnosis d;
  d.verdict.effect = Effect::kCohesion;
  ConfirmOptions o;
  o.scenario_path = "unused";
  const auto ladder = confirm_ladder(d, p.runs.front().scenario_json, o);
  ASSERT_EQ(ladder.size(), 3u);
  for (const auto& [label, json] : ladder) {
    const auto j = nlohmann::json::parse(json);
    EXPECT_EQ(j["physics"]["cohesion"], "sjkr") << label;
    EXPECT_GT(j["sand_parameters"]["particle_particle"]["cohesion_energy_density_J_m3"].get<double>(), 0.0);
    EXPECT_EQ(j["sand_parameters"]["particle_foot"]["cohesion_energy_density_J_m3"].get<double>(), 0.0);
  }
  d.verdict.effect = Effect::kDatum;
  EXPECT_TRUE(confirm_ladder(d, p.runs.front().scenario_json, o).empty());
}

// A tiny confirm end to end (a few hundred spheres, ~3 s of CPU): SIM = base physics on two beds, REAL = SJKR
// cohesion 1e5 J/m^3 (grains and walls) switched on for the intrusion of the same two beds. The verdict is set
// to cohesion; confirm_in_dem re-simulates its ladder (1e4, 3e4, 1e5) on SIM's bed seeds (from
// run.replicate_bed_seeds), preparing each bed once with SIM's physics: its 1e5 step must reproduce REAL (same
// beds, same physics, same thread count: the same curve), whatever the DEM's details.
TEST(ConcealedDem, TinyConfirmOfCohesionClosesTheGap) {
  dem::Scenario s = dem::Scenario::preset("circular", "quartz-sand-2");
  s.shape = dem::ShapeMix::kSpheres;
  s.sand.size_scale = 3.0;
  s.intrusion.foot_scale = 0.1;
  s.bed.box_x_m = s.bed.box_y_m = 0.024;
  s.bed.bed_depth_m = 0.016;
  s.intrusion.max_depth_m = 0.003;
  s.intrusion.depth_step_m = s.intrusion.average_window_m = 0.00015;
  s.intrusion.speed_m_per_s = 0.1;
  s.intrusion.start_gap_m = 0.0005;
  s.bed.seed = 11;
  std::string err;
  ASSERT_TRUE(s.IsValid(&err)) << err;
  const fs::path dir = fs::temp_directory_path() / "terrafit_tiny_confirm";
  fs::remove_all(dir);
  fs::create_directories(dir);
  auto bed = [&](std::uint64_t sd) { return (dir / ("bed_" + std::to_string(sd) + ".bin")).string(); };
  auto runs = [&](dem::Scenario x, std::vector<std::uint64_t> seeds, bool save) {
    std::vector<Curve> cs;
    for (auto sd : seeds) {
      x.bed.seed = sd;
      if (save) x.output.save_bed = bed(sd);
      else x.bed_file = bed(sd);
      cs.push_back(dem::run_intrusion(x));
      cs.back().replicate = std::to_string(cs.size());
    }
    return cs;
  };
  dem::Scenario r = s;
  r.physics.cohesion = dem::CohesionModel::kSjkr;
  r.sand.particle_particle.cohesion_energy_density_J_m3 = 1e5;
  r.sand.particle_wall.cohesion_energy_density_J_m3 = 1e5;
  io::write_replicates_csv((dir / "sim.csv").string(), runs(s, {11, 12}, true));
  io::write_replicates_csv((dir / "real.csv").string(), runs(r, {11, 12}, false));
  nlohmann::json j = nlohmann::json::parse(dem::scenario_to_json_text(s));
  j["run"] = {{"replicate_bed_seeds", {11, 12}}};
  io::write_file_atomic((dir / "sim.scenario.json").string(), j.dump(2));

  const Recording sim = io::read_curve_csv((dir / "sim.csv").string());
  const Recording real = io::read_curve_csv((dir / "real.csv").string());
  const geometry::Foot foot = geometry::Foot::paper("circular", 0.1);
  Diagnosis d = diagnose(sim.combined, real.combined, foot);
  d.verdict.effect = Effect::kCohesion;  // what is tested here is the confirmation, not the verdict
  ConfirmOptions o;
  o.scenario_path = (dir / "sim.scenario.json").string();
  o.replicates = 2;
  const ConfirmResult c = confirm_in_dem(d, real.combined, o);
  ASSERT_TRUE(c.confirmable) << c.note;
  ASSERT_EQ(c.runs.size(), 3u);
  ASSERT_GE(c.best, 0);
  for (const auto& run : c.runs) EXPECT_EQ(run.seeds, 2);
  EXPECT_GT(c.rmse_sim_N, 0.0);
  EXPECT_EQ(c.best, 2) << c.note;  // the 1e5 step
  EXPECT_LT(c.runs[2].rmse_N, 1e-6 + 1e-3 * c.rmse_sim_N) << c.note;
  EXPECT_EQ(c.best_curve.n_replicates, 2);
  const auto js = c.to_json();
  EXPECT_TRUE(js["confirmable"].get<bool>());
  fs::remove_all(dir);
}

#else
TEST(ConcealedDem, NeedsTheDem) { GTEST_SKIP() << "built without the DEM module"; }
#endif
