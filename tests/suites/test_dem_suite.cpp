// The DEM-made part of the concealed suite (terrafit::suites, tools/suites/dem_suite.cpp; docs/concealed-dem.md):
// the plan covers every DEM-producible effect for two feet x two magnitudes plus null pairs, SIM and REAL never
// share a bed, cohesion acts between grains only. (`diagnose --confirm` on the plan's scenarios:
// tests/diagnosis/test_concealed_dem.cpp.)
#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <set>
#include <string>

#include <nlohmann/json.hpp>

#include "suites/dem_suite.h"
#include "terrafit/error.h"

namespace fs = std::filesystem;
using namespace terrafit;
using namespace terrafit::suites;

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

TEST(ConcealedDem, SeriesDrawPressesEveryFootWithOneMagnitudePerEffectOnTheSameBeds) {
  // --dem-magnitude series: the random draw's effects and decoys, each effect's magnitude drawn once for every
  // foot and its own beds shared by the feet, so that tools/suites/joint_cases.py groups a series per effect.
  DemSuiteOptions o;
  o.out_dir = (fs::temp_directory_path() / "terrafit_dem_plan").string();
  o.magnitude = "series";
  o.seed = 2712;
  o.feet = {"circular", "hemispherical"};
  const DemSuitePlan p = dem_suite_plan(o);
  std::map<std::string, std::set<std::string>> truth_of;  // effect -> its truths over the feet
  std::map<std::string, std::set<std::string>> real_beds;
  std::map<std::string, int> per_effect;
  for (const auto& ps : p.pairs) {
    ++per_effect[ps.effect];
    if (ps.effect == "none") continue;  // two kinds of null per foot (beds B, and the deeper beds D)
    truth_of[ps.effect + (ps.magnitude == "milder" ? "/milder" : "")].insert(ps.truth.dump());
    // A run key is <foot>_<configuration>_<bed>; the bed part must not name the foot in a series.
    const std::string& run = ps.real_runs.front();
    real_beds[ps.effect].insert(run.substr(run.find('_', run.find('_') + 1) + 1));
  }
  for (const auto& [effect, truths] : truth_of) EXPECT_EQ(truths.size(), 1u) << effect << " differs between the feet";
  for (const char* e : {"cohesion", "shape", "compaction", "floor"}) {
    EXPECT_EQ(per_effect[e], 2) << e;
    EXPECT_EQ(real_beds[e].size(), 1u) << e << " is pressed on bed groups of its own per foot";
  }
  EXPECT_EQ(per_effect["none"], 4);
  // The random draw gives every foot a magnitude of its own.
  o.magnitude = "random";
  std::map<std::string, std::set<std::string>> random_truths;
  for (const auto& ps : dem_suite_plan(o).pairs)
    if (ps.magnitude == "random") random_truths[ps.effect].insert(ps.truth.dump());
  EXPECT_EQ(random_truths["cohesion"].size(), 2u);
}
