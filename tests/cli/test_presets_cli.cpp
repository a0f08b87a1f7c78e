// The calibrated sand presets' names (dem::calibrated_sand_presets(), docs/dem-calibration.md) on the command
// line, run as a user runs it: a usable one is accepted by `--sand` and by a scenario file's "sand" and gives the
// preset's values; a refused calibration's name and an unknown name exit 2 with one line naming the accepted
// presets, in every command that takes a sand, before any run. The cheapest path that resolves the name:
// `simulate --print-scenario` (no DEM run); bulk-test, calibrate-dem and study resolve the sand first.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli_run.h"
#include "terrafit/dem/scenario.h"

namespace fs = std::filesystem;
namespace dem = terrafit::dem;
using terrafit::test::CliRun;

namespace {
CliRun run(const std::string& args) { return terrafit::test::run_cli("presets_cli", args); }
fs::path tmp(const std::string& name) {
  const fs::path p = terrafit::test::scratch("presets_cli", name);
  fs::remove_all(p);
  return p;
}
bool one_line(const std::string& err) { return !err.empty() && err.find('\n') == err.size() - 1; }
fs::path scenario_file(const std::string& name, const std::string& sand) {
  const fs::path p = tmp(name);
  std::ofstream(p) << R"({"foot": "circular", "sand": ")" << sand << "\"}\n";
  return p;
}

// The printed scenario names the preset and carries its table's two frictions and its base sand's particle
// density [kg/m^3], and is the scenario the library makes of the name.
void expect_preset(const CliRun& r, const dem::CalibratedSandPreset& p) {
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  const nlohmann::json& sp = j["sand_parameters"];
  EXPECT_EQ(j["sand"], std::string(p.name));
  EXPECT_EQ(sp["particle_particle"]["friction"].get<double>(), p.static_friction) << p.name;
  EXPECT_EQ(sp["particle_particle"]["rolling_friction"].get<double>(), p.rolling_friction) << p.name;
  EXPECT_EQ(sp["particle"]["density_kg_m3"].get<double>(), dem::sand_preset(p.base).particle.density_kg_m3) << p.name;
  EXPECT_EQ(j, nlohmann::json::parse(dem::scenario_to_json_text(dem::Scenario::preset("circular", p.name)))) << p.name;
}

// Exit 2, one line naming the sand and every accepted preset, nothing written.
void expect_refused(const CliRun& r, const std::string& sand, const fs::path& out, const std::string& what) {
  EXPECT_EQ(r.code, 2) << what << ": " << r.err;
  EXPECT_TRUE(one_line(r.err)) << what << ": " << r.err;
  EXPECT_NE(r.err.find("'" + sand + "'"), std::string::npos) << what << ": " << r.err;
  EXPECT_NE(r.err.find("(expected " + dem::sand_preset_list() + ")"), std::string::npos) << what << ": " << r.err;
  EXPECT_TRUE(r.out.empty()) << what << ": " << r.out;
  if (!out.empty()) {
    EXPECT_FALSE(fs::exists(out)) << what;
  }
}

// Every command that takes a sand, each refusing `sand` before it runs anything.
void expect_refused_everywhere(const std::string& sand) {
  const std::string tag = sand + "_";
  expect_refused(run("simulate --foot circular --sand " + sand + " --print-scenario"), sand, {}, "simulate --sand");
  const fs::path sim_out = tmp(tag + "sim.csv");
  expect_refused(run("simulate --foot circular --sand " + sand + " --no-progress --out " + sim_out.string()), sand,
                 sim_out, "simulate --out");
  expect_refused(run("simulate --scenario " + scenario_file(tag + "s.json", sand).string() + " --print-scenario"), sand,
                 {}, "simulate --scenario");
  const fs::path bulk = tmp(tag + "bulk");
  expect_refused(run("bulk-test --sand " + sand + " --method drawing-plate --out " + bulk.string()), sand, bulk,
                 "bulk-test");
  const fs::path cal = tmp(tag + "cal");
  expect_refused(run("calibrate-dem --sand " + sand + " --out " + cal.string()), sand, cal, "calibrate-dem");
  const fs::path study = tmp(tag + "study");
  expect_refused(run("study speed --foot circular --sand " + sand + " --out " + study.string()), sand, study, "study");
  expect_refused(run("study speed --scenario " + scenario_file(tag + "t.json", sand).string() + " --out " + study.string()),
                 sand, study, "study --scenario");
}
}  // namespace

TEST(PresetsCli, ACalibratedSandByNameGivesThePresetsValues) {
  const dem::CalibratedSandPreset* one = dem::calibrated_sand_preset("quartz-sand-1-calibrated");
  ASSERT_NE(one, nullptr);
  ASSERT_TRUE(one->usable);
  int usable = 0;
  for (const dem::CalibratedSandPreset& p : dem::calibrated_sand_presets()) {
    if (!p.usable) continue;
    ++usable;
    const std::string name(p.name);
    expect_preset(run("simulate --foot circular --sand " + name + " --print-scenario"), p);
    expect_preset(run("simulate --scenario " + scenario_file(name + ".json", name).string() + " --print-scenario"), p);
  }
  EXPECT_GE(usable, 2);  // quartz-sand-1-calibrated and quartz-sand-3-calibrated
}

TEST(PresetsCli, ARefusedCalibrationsNameExitsTwoWithOneLineNamingTheAcceptedPresets) {
  const dem::CalibratedSandPreset* two = dem::calibrated_sand_preset("quartz-sand-2-calibrated");
  ASSERT_NE(two, nullptr);
  ASSERT_FALSE(two->usable);  // its angle surface failed lack of fit
  for (const dem::CalibratedSandPreset& p : dem::calibrated_sand_presets()) {
    if (p.usable) continue;
    SCOPED_TRACE(std::string(p.name));
    expect_refused_everywhere(std::string(p.name));
    // And it says why the name is not a preset.
    const CliRun r = run("simulate --foot circular --sand " + std::string(p.name) + " --print-scenario");
    EXPECT_NE(r.err.find("is not a preset: its calibration"), std::string::npos) << r.err;
  }
}

TEST(PresetsCli, AnUnknownSandNameExitsTwoWithOneLineNamingTheAcceptedPresets) {
  ASSERT_EQ(dem::calibrated_sand_preset("quartz-sand-4-calibrated"), nullptr);
  expect_refused_everywhere("quartz-sand-4-calibrated");
  const CliRun r = run("simulate --foot circular --sand quartz-sand-4-calibrated --print-scenario");
  EXPECT_NE(r.err.find("unknown sand 'quartz-sand-4-calibrated'"), std::string::npos) << r.err;
}
