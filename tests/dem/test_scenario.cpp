// Scenario validation, JSON, time-step refusal, reproducibility and a tiny intrusion.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "terrafit/dem/bed.h"
#include "terrafit/dem/scenario.h"
#include "terrafit/error.h"
#include "terrafit/io/csv.h"
#include "tiny_scenario.h"

using namespace terrafit::dem;

namespace {
// The shared tiny intrusion (tests/tiny_scenario.h), 4 mm deep, on `threads` threads.
Scenario tiny(int threads) {
  Scenario s = terrafit::test::tiny_dem_scenario(0.004);
  s.numerics.threads = threads;
  return s;
}

std::string expect_input_error(const std::string& json) {
  try {
    (void)scenario_from_json_text(json, "test.json");
  } catch (const terrafit::InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError for " << json;
  return "";
}
}  // namespace

TEST(Scenario, PresetsCarryTheTablesOfThePaper) {
  const Sand s1 = sand_preset("quartz-sand-1"), s3 = sand_preset("quartz-sand-3");
  EXPECT_DOUBLE_EQ(s1.particle.shear_modulus_Pa, 8.12e6);
  EXPECT_DOUBLE_EQ(s1.particle_particle.restitution, 0.55);
  EXPECT_DOUBLE_EQ(s3.particle_particle.friction, 1.16);
  EXPECT_DOUBLE_EQ(s3.particle_foot.restitution, 0.3);
  EXPECT_DOUBLE_EQ(s3.particle_foot.rolling_friction, 0.2);
  EXPECT_THROW(sand_preset("quartz-sand-4"), terrafit::InputError);
}

TEST(Scenario, JsonRoundTripKeepsEveryParameter) {
  Scenario s = Scenario::preset("hemispherical", "quartz-sand-1");
  s.physics.cohesion = CohesionModel::kSjkr;
  s.sand.particle_particle.cohesion_energy_density_J_m3 = 1234.5;
  s.bed.seed = 99;
  s.intrusion.speed_m_per_s = 0.01;
  const std::string text = scenario_to_json_text(s);
  const Scenario back = scenario_from_json_text(text, "roundtrip");
  EXPECT_EQ(scenario_to_json_text(back), text);
  EXPECT_EQ(back.physics.cohesion, CohesionModel::kSjkr);
  EXPECT_EQ(back.intrusion.foot, "hemispherical");
  EXPECT_EQ(back.bed.seed, 99u);
}

TEST(Scenario, UnknownKeyIsRejectedNamingTheKey) {
  const std::string e = expect_input_error(R"({"bed": {"box_x_m": 0.07, "boxx_y_m": 0.07}})");
  EXPECT_NE(e.find("bed.boxx_y_m"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown key"), std::string::npos) << e;
  const std::string top = expect_input_error(R"({"foot": "circular", "colour": "red"})");
  EXPECT_NE(top.find("colour"), std::string::npos) << top;
}

TEST(Scenario, NegativeSizeAndImpossibleSetUpAreRejected) {
  const std::string neg = expect_input_error(
      R"({"sand_parameters": {"size_distribution": [{"d_min_m": -0.001, "d_max_m": 0.001, "mass_fraction": 1}]}})");
  EXPECT_NE(neg.find("size_distribution[0]"), std::string::npos) << neg;
  const std::string box = expect_input_error(R"({"foot": "rectangular", "bed": {"box_x_m": 0.03}})");
  EXPECT_NE(box.find("box_x_m"), std::string::npos) << box;
  const std::string deep = expect_input_error(R"({"intrusion": {"max_depth_m": 0.05}})");
  EXPECT_NE(deep.find("max_depth_m"), std::string::npos) << deep;
  const std::string type = expect_input_error(R"({"intrusion": {"speed_m_per_s": "fast"}})");
  EXPECT_NE(type.find("intrusion.speed_m_per_s"), std::string::npos) << type;
}

TEST(Scenario, TimeStepAboveTheStableLimitIsRefused) {
  Scenario s = tiny(1);
  double tr = 0.0;
  const double dt = choose_time_step(s, &tr);
  EXPECT_NEAR(dt, s.numerics.dt_safety * tr, 1e-18);
  s.numerics.dt_s = 0.5 * tr;  // above 0.35 x Rayleigh
  try {
    (void)run_intrusion(s);
    FAIL() << "unstable step accepted";
  } catch (const terrafit::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("stable limit"), std::string::npos) << e.what();
  }
  s.numerics.dt_s = 0.3 * tr;
  EXPECT_NEAR(choose_time_step(s), 0.3 * tr, 1e-18);
}

TEST(Intrusion, SameSeedGivesABitIdenticalCurveAndASavedBedIsReused) {
  const std::string path = (std::filesystem::temp_directory_path() / "terrafit_test_bed.bin").string();
  Scenario s = tiny(1);
  s.output.save_bed = path;
  const IntrusionResult a = run_intrusion_detailed(s);
  const IntrusionResult b = run_intrusion_detailed(tiny(1));
  ASSERT_EQ(a.curve.size(), 8u);
  EXPECT_EQ(a.curve.force_N, b.curve.force_N);
  EXPECT_EQ(a.curve.depth_m, b.curve.depth_m);
  // The foot meets resistance that grows with depth.
  EXPECT_GT(a.curve.force_N.back(), 0.0);
  EXPECT_GT(a.curve.force_N.back(), a.curve.force_N[1]);
  EXPECT_EQ(a.curve.meta.source, "dem");
  EXPECT_EQ(a.curve.meta.foot, "circular");
  // The foot torque is sampled with the force: one value per curve point.
  ASSERT_EQ(a.foot_torque_x_Nm.size(), a.curve.size());
  ASSERT_EQ(a.foot_torque_y_Nm.size(), a.curve.size());
  ASSERT_EQ(a.foot_torque_z_Nm.size(), a.curve.size());
  EXPECT_EQ(a.foot_torque_x_Nm, b.foot_torque_x_Nm);
  // The curve CSV (with the torque columns) is what `terrafit fit` reads: write it and read it back.
  const std::string csv = (std::filesystem::temp_directory_path() / "terrafit_test_dem_curve.csv").string();
  write_intrusion_csv(csv, a);
  EXPECT_NE(terrafit::io::read_file(csv).find("depth_m,force_N,pressure_Pa,torque_x_Nm,torque_y_Nm,torque_z_Nm\n"),
            std::string::npos);
  const terrafit::Recording rec = terrafit::io::read_curve_csv(csv);
  EXPECT_TRUE(rec.warnings.empty()) << rec.warnings.front();
  ASSERT_EQ(rec.combined.size(), a.curve.size());
  for (std::size_t k = 0; k < a.curve.size(); ++k) EXPECT_NEAR(rec.combined.force_N[k], a.curve.force_N[k], 1e-6 * (1 + std::abs(a.curve.force_N[k])));
  EXPECT_EQ(rec.combined.meta.source, "dem");
  EXPECT_EQ(rec.combined.meta.medium, "quartz-sand-2");
  std::filesystem::remove(csv);
  // Reuse of the saved bed: same bodies; the saved bed drops residual velocities, so the curves agree
  // closely but not bit for bit. It is pressed with two threads requested: the run block records the request
  // and the count the steps ran on, one (the bed is below the 5,000 spheres of the parallel loops).
  Scenario again = tiny(2);
  again.bed_file = path;
  const IntrusionResult c = run_intrusion_detailed(again);
  ASSERT_EQ(c.curve.size(), a.curve.size());
  EXPECT_EQ(c.n_bodies, a.n_bodies);
  ASSERT_LT(c.n_spheres, 5000u);
  for (const IntrusionResult* r : {&a, &c}) {
    const nlohmann::json run = nlohmann::json::parse(r->scenario_json)["run"];
    EXPECT_EQ(run["threads"], r == &a ? 1 : 2);
    EXPECT_EQ(run["threads"], r->threads);
    EXPECT_EQ(run["threads_used"], 1);
    EXPECT_LE(run["threads_used"].get<int>(), run["threads"].get<int>());
    EXPECT_EQ(run["intrusion_steps_one_thread"].get<std::size_t>() + run["intrusion_steps_parallel"].get<std::size_t>(),
              run["intrusion_steps"].get<std::size_t>());
    EXPECT_EQ(run["intrusion_steps_one_thread"], r->intrusion_steps);
    EXPECT_EQ(run["intrusion_steps_parallel"], 0);
    EXPECT_GT(r->intrusion_steps, 0u);
  }
  for (std::size_t k = 2; k < a.curve.size(); ++k)
    EXPECT_NEAR(c.curve.force_N[k], a.curve.force_N[k], 0.15 * a.curve.force_N.back()) << k;
  const PreparedBed bed = load_bed(path);
  EXPECT_EQ(bed.bodies.size(), a.n_bodies);
  std::filesystem::remove(path);
  // JSON format round trip.
  const std::string jpath = path + ".json";
  save_bed(jpath, bed, BedFileFormat::kJson);
  const PreparedBed jb = load_bed(jpath);
  EXPECT_EQ(jb.bodies.size(), bed.bodies.size());
  EXPECT_DOUBLE_EQ(jb.bodies[5].position.z(), bed.bodies[5].position.z());
  std::filesystem::remove(jpath);
}

TEST(Intrusion, BadBedFileIsAnInputError) {
  const std::string path = (std::filesystem::temp_directory_path() / "terrafit_bad_bed.bin").string();
  {
    std::FILE* f = std::fopen(path.c_str(), "wb");
    std::fputs("TFDEMBD1xx", f);
    std::fclose(f);
  }
  EXPECT_THROW(load_bed(path), terrafit::InputError);
  std::filesystem::remove(path);
}

TEST(Vtk, SnapshotHasOnePointPerSphereWithVelocities) {
  SystemOptions o;
  o.dt = 1e-6;
  System sys(o);
  sys.add_sphere(1e-3, Vec3(0.01, 0.01, 0.01), Vec3(0.5, 0, 0));
  sys.add_body(clump_template(ParticleShape::kStrip), 3e-3, Vec3(0.02, 0.01, 0.01), Quat::Identity(), Vec3::Zero(),
               Vec3(0, 0, 10.0));
  const std::string path = (std::filesystem::temp_directory_path() / "terrafit_test_snapshot.vtp").string();
  write_vtk_snapshot(path, sys);
  const std::string text = terrafit::io::read_file(path);
  EXPECT_NE(text.find("NumberOfPoints=\"4\""), std::string::npos);
  EXPECT_NE(text.find("Name=\"velocity\""), std::string::npos);
  EXPECT_NE(text.find("0.5 0 0"), std::string::npos);  // the sphere's velocity
  EXPECT_NE(text.find("</VTKFile>"), std::string::npos);
  std::filesystem::remove(path);
}

// A bed prepared with another rolling friction than the intrusion's (terrafit conceal's shape pairs) says so in
// bed.preparation_rolling_friction: prepare_bed makes it with that value, and the key round-trips.
TEST(Scenario, ABedPreparedWithItsOwnRollingFrictionIsTheBedOfThatFrictionAndTheKeyRoundTrips) {
  Scenario pressed = tiny(1);
  pressed.sand.particle_particle.rolling_friction = 0.02;
  pressed.bed.preparation_rolling_friction = 0.3;
  Scenario same = tiny(1);
  same.sand.particle_particle.rolling_friction = 0.3;
  Scenario own = pressed;
  own.bed.preparation_rolling_friction = std::nan("");
  const PreparedBed a = prepare_bed(pressed), b = prepare_bed(same), c = prepare_bed(own);
  ASSERT_EQ(a.bodies.size(), b.bodies.size());
  for (std::size_t i = 0; i < a.bodies.size(); ++i) ASSERT_EQ(a.bodies[i].position, b.bodies[i].position) << i;
  bool differs = a.bodies.size() != c.bodies.size();
  for (std::size_t i = 0; !differs && i < a.bodies.size(); ++i) differs = a.bodies[i].position != c.bodies[i].position;
  EXPECT_TRUE(differs) << "the preparation's rolling friction had no effect";
  const std::string text = scenario_to_json_text(pressed);
  EXPECT_NE(text.find("\"preparation_rolling_friction\""), std::string::npos);
  EXPECT_DOUBLE_EQ(scenario_from_json_text(text, "roundtrip").bed.preparation_rolling_friction, 0.3);
  EXPECT_EQ(scenario_to_json_text(own).find("preparation_rolling_friction"), std::string::npos);
  EXPECT_NE(expect_input_error(R"({"bed": {"preparation_rolling_friction": -1}})").find("bed.preparation_rolling_friction"),
            std::string::npos);
}
