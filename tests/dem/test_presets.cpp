// Sand presets: the calibrated ones (quartz-sand-N-calibrated, docs/dem-calibration.md) against their table and
// their base preset, the names accepted, and a scenario naming one.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>

#include "terrafit/dem/scenario.h"
#include "terrafit/error.h"

using namespace terrafit::dem;

namespace {
std::string refusal(std::string_view name) {
  try {
    (void)sand_preset(name);
  } catch (const terrafit::InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError for " << name;
  return "";
}
}  // namespace

TEST(CalibratedPreset, DiffersFromItsBaseExactlyInTheTwoFrictionsAndEqualsItsTable) {
  int usable = 0;
  for (const CalibratedSandPreset& p : calibrated_sand_presets()) {
    if (!p.usable) continue;
    ++usable;
    const Scenario cal = Scenario::preset("circular", p.name);
    const Scenario base = Scenario::preset("circular", p.base);
    EXPECT_EQ(cal.sand.name, p.name);
    EXPECT_EQ(cal.sand.particle_particle.friction, p.static_friction) << p.name;
    EXPECT_EQ(cal.sand.particle_particle.rolling_friction, p.rolling_friction) << p.name;
    // Everything else is the base's: put the name and the two frictions back and the whole scenario is equal.
    Scenario back = cal;
    back.sand.name = base.sand.name;
    back.sand.particle_particle.friction = base.sand.particle_particle.friction;
    back.sand.particle_particle.rolling_friction = base.sand.particle_particle.rolling_friction;
    EXPECT_EQ(scenario_to_json_text(back), scenario_to_json_text(base)) << p.name;
    // And the two frictions did change (a preset equal to its base would not be a calibration).
    EXPECT_NE(scenario_to_json_text(cal), scenario_to_json_text(base)) << p.name;
  }
  EXPECT_GE(usable, 1);
}

TEST(CalibratedPreset, TableCarriesItsProvenanceAndValuesInsideTheirIntervals) {
  for (const CalibratedSandPreset& p : calibrated_sand_presets()) {
    EXPECT_EQ(std::string(p.name), std::string(p.base) + "-calibrated");
    EXPECT_NE(p.command.find("terrafit calibrate-dem --sand " + std::string(p.base) + " "), std::string::npos) << p.name;
    EXPECT_NE(p.command.find("--seed " + std::to_string(p.seed)), std::string::npos) << p.name;
    EXPECT_FALSE(p.note.empty()) << p.name;
    if (!p.usable) continue;
    EXPECT_LE(p.static_lo95, p.static_friction) << p.name;
    EXPECT_LE(p.static_friction, p.static_hi95) << p.name;
    EXPECT_LE(p.rolling_lo95, p.rolling_friction) << p.name;
    EXPECT_LE(p.rolling_friction, p.rolling_hi95) << p.name;
    EXPECT_GE(p.confirm_beds, p.confirm_angles);
    EXPECT_LE(p.confirm_density_lo95, p.confirm_density_kg_m3) << p.name;
    EXPECT_LE(p.confirm_density_kg_m3, p.confirm_density_hi95) << p.name;
    // Resolved means the angle's interval was measured (two or more angles) and is at most +-2 deg.
    if (p.angle_resolved) {
      EXPECT_GE(p.confirm_angles, 2) << p.name;
      EXPECT_LE(p.confirm_angle_hi95 - p.confirm_angle_lo95, 4.0) << p.name;
    }
  }
}

TEST(CalibratedPreset, NamesAreAcceptedOnlyForUsableCalibrations) {
  const std::vector<std::string> names = sand_preset_names();
  EXPECT_EQ(std::vector<std::string>(names.begin(), names.begin() + 3),
            (std::vector<std::string>{"quartz-sand-1", "quartz-sand-2", "quartz-sand-3"}));
  EXPECT_EQ(paper_sand_names().size(), 3u);
  for (const CalibratedSandPreset& p : calibrated_sand_presets()) {
    const bool listed = std::find(names.begin(), names.end(), std::string(p.name)) != names.end();
    EXPECT_EQ(listed, p.usable) << p.name;
    EXPECT_EQ(base_sand_name(p.name), p.base);
    if (!p.usable) {  // not a preset, and the refusal says why
      const std::string e = refusal(p.name);
      EXPECT_NE(e.find("is not a preset: its calibration"), std::string::npos) << e;
      EXPECT_NE(e.find(std::string(p.note)), std::string::npos) << e;
    }
  }
  EXPECT_EQ(base_sand_name("quartz-sand-2"), "quartz-sand-2");
  EXPECT_EQ(base_sand_name("my-sand"), "my-sand");
}

TEST(CalibratedPreset, UnknownSandNameListsEveryAcceptedName) {
  const std::string e = refusal("quartz-sand-4");
  EXPECT_EQ(e.rfind("unknown sand 'quartz-sand-4' (expected ", 0), 0u) << e;
  for (const std::string& n : sand_preset_names()) EXPECT_NE(e.find(n), std::string::npos) << n << " in " << e;
  EXPECT_NE(e.find("quartz-sand-3-calibrated"), std::string::npos) << e;
  // The same list in a scenario file naming an unknown sand.
  try {
    (void)scenario_from_json_text(R"({"foot": "circular", "sand": "quartz-sand-9-calibrated"})", "s.json");
    ADD_FAILURE() << "no InputError";
  } catch (const terrafit::InputError& x) {
    const std::string m = x.what();
    EXPECT_EQ(m.rfind("s.json: key 'sand': unknown sand 'quartz-sand-9-calibrated' (expected ", 0), 0u) << m;
    EXPECT_NE(m.find(sand_preset_list()), std::string::npos) << m;
  }
}

TEST(CalibratedPreset, ScenarioJsonNamingTheCalibratedSandRoundTrips) {
  const Scenario s = scenario_from_json_text(R"({"foot": "circular", "sand": "quartz-sand-3-calibrated"})", "s.json",
                                             {.require_foot_and_sand = true});
  const CalibratedSandPreset* p = calibrated_sand_preset("quartz-sand-3-calibrated");
  ASSERT_NE(p, nullptr);
  ASSERT_TRUE(p->usable);
  EXPECT_EQ(s.sand.name, "quartz-sand-3-calibrated");
  EXPECT_EQ(s.sand.particle_particle.friction, p->static_friction);
  EXPECT_EQ(s.sand.particle_particle.rolling_friction, p->rolling_friction);
  const std::string text = scenario_to_json_text(s);
  EXPECT_EQ(nlohmann::json::parse(text)["sand"], "quartz-sand-3-calibrated");
  const Scenario back = scenario_from_json_text(text, "back.json", {.require_foot_and_sand = true});
  EXPECT_EQ(scenario_to_json_text(back), text);
  EXPECT_EQ(text, scenario_to_json_text(Scenario::preset("circular", "quartz-sand-3-calibrated")));
}

TEST(CalibratedPreset, Sand3CarriesRun3OfItsCalibration) {
  // docs/dem-calibration.md, "Measured: sand 3", run 3: pinned here so that a change of the table is deliberate.
  const CalibratedSandPreset* p = calibrated_sand_preset("quartz-sand-3-calibrated");
  ASSERT_NE(p, nullptr);
  EXPECT_TRUE(p->usable);
  EXPECT_EQ(p->seed, 201u);
  EXPECT_EQ(p->command, "terrafit calibrate-dem --sand quartz-sand-3 --replicates 2 --verify 3 --rolling-range 0,0.1 "
                        "--seed 201");
  EXPECT_EQ(p->static_friction, 0.914);
  EXPECT_EQ(p->rolling_friction, 0.0365);
  EXPECT_EQ(p->static_lo95, 0.595);
  EXPECT_EQ(p->static_hi95, 1.2);
  EXPECT_EQ(p->rolling_lo95, 0.017);
  EXPECT_EQ(p->rolling_hi95, 0.1);
  EXPECT_FALSE(p->angle_resolved);
  const Sand s = sand_preset("quartz-sand-3-calibrated");
  EXPECT_EQ(s.particle_particle.friction, 0.914);
  EXPECT_EQ(s.particle_particle.rolling_friction, 0.0365);
  EXPECT_EQ(s.particle_particle.restitution, 0.35);  // Table 3's, not searched
}

TEST(CalibratedPreset, Sand1CarriesItsCalibrationAndSand2WhoseAngleSurfaceLacksFitIsNotAPreset) {
  // docs/dem-calibration.md, "Measured: sand 1" (seed 301) and "Measured: sand 2" (seed 401: lack of fit p = 0.037).
  const Sand s = sand_preset("quartz-sand-1-calibrated");
  EXPECT_EQ(s.particle_particle.friction, 0.1935);
  EXPECT_EQ(s.particle_particle.rolling_friction, 0.076);
  EXPECT_EQ(s.particle_particle.restitution, 0.55);
  const CalibratedSandPreset* p = calibrated_sand_preset("quartz-sand-1-calibrated");
  ASSERT_NE(p, nullptr);
  EXPECT_EQ(p->seed, 301u);
  EXPECT_EQ(p->confirm_angles, 3);
  EXPECT_FALSE(p->angle_resolved);
  const CalibratedSandPreset* two = calibrated_sand_preset("quartz-sand-2-calibrated");
  ASSERT_NE(two, nullptr);
  EXPECT_FALSE(two->usable);
  try {
    (void)sand_preset("quartz-sand-2-calibrated");
    ADD_FAILURE() << "sand 2's calibration became a preset";
  } catch (const terrafit::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("lack of fit"), std::string::npos) << e.what();
  }
}
