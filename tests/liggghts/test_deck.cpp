// The deck renderer: materials and pairs per atom type, each contact sub-model and its "none", the bed recipe,
// and the one-line refusal of a key LIGGGHTS has no counterpart for.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "terrafit/dem/bed.h"
#include "terrafit/dem/contact.h"
#include "terrafit/dem/scenario.h"
#include "terrafit/error.h"
#include "terrafit/io/number_format.h"
#include "terrafit/liggghts/deck.h"

using terrafit::dem::Scenario;
namespace lg = terrafit::liggghts;

namespace {
std::string n17(double v) { return terrafit::io::number::significant(v, 17); }

// The presets' rolling model is EDEM's (edem-cdt), which LIGGGHTS lacks; its cdt is terrafit's constant-torque.
Scenario base() {
  Scenario s = Scenario::preset("circular", "quartz-sand-3");
  s.physics.rolling = terrafit::dem::RollingModel::kConstantTorque;
  return s;
}

std::string refusal(const Scenario& s, int ranks = 1) {
  try {
    (void)lg::render_deck(s, {.ranks = ranks});
  } catch (const terrafit::InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no refusal";
  return "";
}

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) ++n;
  return n;
}
}  // namespace

TEST(LiggghtsDeck, ParticleFootAndWallAreThreeTypesWithTheirOwnPairParameters) {
  Scenario s = base();
  s.sand.particle_wall.restitution = 0.5;
  s.sand.particle_wall.friction = 0.45;
  s.sand.wall_material.poisson = 0.25;
  s.sand.wall_material.shear_modulus_Pa = 3.0e10;
  const lg::Deck d = lg::render_deck(s);
  using terrafit::dem::youngs_modulus;
  EXPECT_NE(d.input.find("youngsModulus peratomtype " + n17(youngs_modulus(s.sand.particle)) + " " +
                         n17(youngs_modulus(s.sand.foot_material)) + " " + n17(youngs_modulus(s.sand.wall_material)) + "\n"),
            std::string::npos);
  EXPECT_NE(d.input.find("poissonsRatio peratomtype 0.47999999999999998 0.29999999999999999 0.25\n"), std::string::npos);
  const std::string pp = n17(s.sand.particle_particle.restitution), pf = n17(s.sand.particle_foot.restitution),
                    pw = n17(0.5);
  EXPECT_NE(d.input.find("coefficientRestitution peratomtypepair 3 " + pp + " " + pf + " " + pw + " " + pf + " " + pw +
                         " " + pw + " " + pw + " " + pw + " " + pw + "\n"),
            std::string::npos)
      << d.input.substr(d.input.find("coefficientRestitution"), 200);
  EXPECT_NE(d.input.find("coefficientFriction peratomtypepair 3 " + n17(1.16) + " " + n17(0.3) + " " + n17(0.45)),
            std::string::npos);
  // Walls are type 3, the foot type 2.
  EXPECT_EQ(count(d.input, "primitive type 3 "), 5u);
  EXPECT_NE(d.input.find("mesh/surface/stress file foot.stl type 2 "), std::string::npos);
}

TEST(LiggghtsDeck, DefaultSubModelsAreHertzHistoryCdtWithoutCohesionInPairsAndWalls) {
  const lg::Deck d = lg::render_deck(base());
  const std::string model = "model hertz tangential history rolling_friction cdt";
  EXPECT_NE(d.input.find("pair_style      gran " + model + "\n"), std::string::npos);
  EXPECT_EQ(count(d.input, "wall/gran " + model + " "), 6u);  // five box walls and the foot
  EXPECT_NE(d.input.find("coefficientRollingFriction peratomtypepair"), std::string::npos);
  EXPECT_EQ(d.input.find("cohesion"), std::string::npos);
}

TEST(LiggghtsDeck, EachSubModelsNoneBecomesItsLiggghtsCounterpart) {
  Scenario s = base();
  s.physics.tangential = terrafit::dem::TangentialModel::kNone;
  s.physics.rolling = terrafit::dem::RollingModel::kNone;
  s.physics.damping = terrafit::dem::DampingModel::kNone;
  const lg::Deck d = lg::render_deck(s);
  EXPECT_NE(d.input.find("pair_style      gran model hertz tangential no_history\n"), std::string::npos);
  EXPECT_EQ(d.input.find("rolling_friction"), std::string::npos);
  EXPECT_EQ(d.input.find("coefficientRollingFriction"), std::string::npos);
  EXPECT_NE(d.input.find("coefficientFriction peratomtypepair 3 0 0 0 0 0 0 0 0 0\n"), std::string::npos);
  EXPECT_NE(d.input.find("coefficientRestitution peratomtypepair 3 1 1 1 1 1 1 1 1 1\n"), std::string::npos);
}

TEST(LiggghtsDeck, SjkrCohesionIsSwitchedOnWithItsEnergyDensities) {
  Scenario s = base();
  s.physics.cohesion = terrafit::dem::CohesionModel::kSjkr;
  s.sand.particle_particle.cohesion_energy_density_J_m3 = 5e4;
  s.sand.particle_foot.cohesion_energy_density_J_m3 = 2e4;
  const lg::Deck d = lg::render_deck(s);
  EXPECT_NE(d.input.find("pair_style      gran model hertz tangential history rolling_friction cdt cohesion sjkr "
                         "tangential_reduce on\n"),
            std::string::npos);
  EXPECT_NE(d.input.find("cohesionEnergyDensity peratomtypepair 3 50000 20000 0 20000 0 0 0 0 0\n"), std::string::npos);
  // A wall's model keywords come after its own arguments (LIGGGHTS parses them from what the wall leaves).
  EXPECT_NE(d.input.find("fix wz  all wall/gran model hertz tangential history rolling_friction cdt cohesion sjkr primitive "
                         "type 3 zplane 0.0 tangential_reduce on\n"),
            std::string::npos);
  EXPECT_NE(d.input.find(" mesh n_meshes 1 meshes foot tangential_reduce on\n"), std::string::npos);
}

TEST(LiggghtsDeck, KeysWithoutALiggghtsCounterpartAreRefusedNamingKeyAndValue) {
  Scenario s = base();
  s.physics.normal = terrafit::dem::NormalModel::kNone;
  s.physics.tangential = terrafit::dem::TangentialModel::kNone;
  s.physics.rolling = terrafit::dem::RollingModel::kNone;
  EXPECT_EQ(refusal(s),
            "scenario key 'physics.normal' = 'none' has no LIGGGHTS counterpart: pair gran and fix wall/gran need a "
            "normal model (hertz, hooke, ...); there is no 'none'");
  s = base();
  s.physics.rolling = terrafit::dem::RollingModel::kEdemCdt;  // EDEM's lever arm: LIGGGHTS's cdt is the R* form
  EXPECT_NE(refusal(s).find("'physics.rolling' = 'edem-cdt' has no LIGGGHTS counterpart"), std::string::npos);
  EXPECT_NE(refusal(s).find("--rolling constant-torque"), std::string::npos);
  s = base();
  s.numerics.threads = 2;
  EXPECT_EQ(refusal(s).rfind("scenario key 'numerics.threads' = '2' has no LIGGGHTS counterpart: ", 0), 0u);
  s = base();
  s.bed_file = "bed.bin";
  EXPECT_EQ(refusal(s).rfind("scenario key 'bed_file' = 'bed.bin' has no LIGGGHTS counterpart: ", 0), 0u);
  s = base();
  s.output.vtk_dir = "vtk";
  EXPECT_EQ(refusal(s).rfind("scenario key 'output.vtk_dir' = 'vtk' has no LIGGGHTS counterpart: ", 0), 0u);
  const std::string clumps = refusal(base(), 2);
  EXPECT_EQ(clumps.rfind("scenario key 'shape' = 'irregular' has no LIGGGHTS counterpart: LIGGGHTS-PUBLIC's fix "
                         "multisphere runs on one process only",
                         0),
            0u)
      << clumps;
  for (const std::string& m : {clumps, refusal(s)}) EXPECT_EQ(m.find('\n'), std::string::npos);
  Scenario spheres = base();
  spheres.shape = terrafit::dem::ShapeMix::kSpheres;
  EXPECT_NO_THROW((void)lg::render_deck(spheres, {.ranks = 2}));
}

TEST(LiggghtsDeck, IrregularShapesAreMultisphereClumpsWithTerrafitsLayoutAndMass) {
  const Scenario s = base();
  const lg::Deck d = lg::render_deck(s);
  EXPECT_NE(d.input.find("fix integr all multisphere\n"), std::string::npos);
  EXPECT_NE(d.input.find("fix integr_s singles nve/sphere\n"), std::string::npos);
  // 3 sieve classes x 4 sizes x 3 shapes; spheres are plain templates, strips and polygons clumps.
  ASSERT_EQ(d.templates.size(), 36u);
  EXPECT_EQ(count(d.input, "particletemplate/multisphere"), 24u);
  EXPECT_EQ(count(d.input, " singles particletemplate/sphere "), 12u);
  EXPECT_EQ(count(d.input, " nspheres 3 "), 12u);
  EXPECT_EQ(count(d.input, " nspheres 4 "), 12u);
  const lg::TemplateEntry& strip = d.templates[1];
  ASSERT_EQ(strip.shape, 1);
  const double mass = s.sand.particle.density_kg_m3 * 3.14159265358979323846 / 6.0 * std::pow(strip.diameter_m, 3);
  EXPECT_NE(d.input.find(" mass " + n17(mass) + " inertia_tensor "), std::string::npos);
}

TEST(LiggghtsDeck, DiscreteSizesKeepEachSieveClassesMassFraction) {
  Scenario s = base();
  s.shape = terrafit::dem::ShapeMix::kSpheres;
  const auto classes = terrafit::dem::used_size_classes(s.sand);
  const auto t = lg::discrete_distribution(s, 4);
  ASSERT_EQ(t.size(), 4 * classes.size());
  double total = 0.0;
  for (std::size_t c = 0; c < classes.size(); ++c) {
    double sum = 0.0;
    for (int k = 0; k < 4; ++k) {
      const lg::TemplateEntry& e = t[4 * c + k];
      EXPECT_GT(e.diameter_m, classes[c].d_min_m);
      EXPECT_LT(e.diameter_m, classes[c].d_max_m);
      sum += e.mass_fraction;
    }
    EXPECT_NEAR(sum, classes[c].mass_fraction, 1e-12);
    total += sum;
  }
  EXPECT_NEAR(total, 1.0, 1e-12);
}

TEST(LiggghtsDeck, InsertsTheScenariosBedMassAndCompactsOnlyWhenAsked) {
  Scenario s = base();
  lg::Deck d = lg::render_deck(s);
  EXPECT_DOUBLE_EQ(d.insert_mass_kg, s.sand.particle.density_kg_m3 * s.bed.assumed_packing * s.bed.box_x_m * s.bed.box_y_m *
                                         s.bed.bed_depth_m);
  EXPECT_NE(d.input.find("insert/rate/region seed "), std::string::npos);
  EXPECT_NE(d.input.find(" nparticles " + std::to_string(d.insert_bodies) + " "), std::string::npos);
  EXPECT_EQ(d.files.size(), 1u);
  EXPECT_EQ(d.input.find("plate.stl"), std::string::npos);
  EXPECT_DOUBLE_EQ(d.dt_s, terrafit::dem::choose_time_step(s));
  s.bed.compacted = true;
  s.bed.compaction_pressure_Pa = 3500.0;
  d = lg::render_deck(s);
  ASSERT_EQ(d.files.size(), 2u);
  EXPECT_EQ(d.files[1].name, "plate.stl");
  EXPECT_NE(d.input.find("if \"${pplate} >= 3500\" then \"jump SELF press_done\""), std::string::npos);
  EXPECT_NE(d.input.find("label settle2_done"), std::string::npos);
}

// The insertion region reaches insertion_height_beds bed depths above the floor (no body falls from higher:
// terrafit's random-sequential-addition column is about two bed depths high), a wave tries to fill the region's
// room to the insertion fraction, and waves come every free-fall time over the region.
TEST(LiggghtsDeck, InsertionRegionHeightAndWavesFollowTheOptions) {
  const Scenario s = base();  // irregular clumps
  const double g = s.numerics.gravity_m_s2;
  for (const double beds : {2.0, 4.0}) {
    for (const double fraction : {0.2, 0.3}) {
      lg::DeckOptions o;
      o.insertion_height_beds = beds;
      o.insertion_fraction = fraction;
      const lg::Deck d = lg::render_deck(s, o);
      const double h = beds * s.bed.bed_depth_m;
      EXPECT_DOUBLE_EQ(d.insertion_height_m, h);
      EXPECT_EQ(d.insert_every, static_cast<long long>(std::ceil(std::sqrt(2.0 * h / g) / d.dt_s)));
      const double z_lo = 0.6 * d.max_diameter_m;
      EXPECT_NE(d.input.find("region ins block " + n17(z_lo) + " " + n17(s.bed.box_x_m - z_lo) + " " + n17(z_lo) + " " +
                             n17(s.bed.box_y_m - z_lo) + " " + n17(z_lo) + " " + n17(h) + " units box\n"),
                std::string::npos)
          << beds << " " << fraction;
      // The first wave's bodies fill the empty region to the fraction (of bounding-sphere volume, for clumps).
      double bound = 0.0;
      for (const lg::TemplateEntry& t : d.templates) {
        const auto& ct = terrafit::dem::clump_template(static_cast<terrafit::dem::ParticleShape>(t.shape));
        bound += t.mass_fraction * std::pow(2.0 * ct.bounding_radius, 3);  // bounding over solid volume
      }
      const double a = (s.bed.box_x_m - 2 * z_lo) * (s.bed.box_y_m - 2 * z_lo);
      const double v_body = d.insert_mass_kg / s.sand.particle.density_kg_m3 / static_cast<double>(d.insert_bodies);
      EXPECT_NEAR(static_cast<double>(d.insert_per_wave), fraction / bound * a * (h - z_lo) / v_body, 1.0);
      EXPECT_GE(d.insert_waves * (d.insert_per_wave + 1), d.insert_bodies);
      EXPECT_NE(d.input.find("run             " + std::to_string(d.insert_every) + "\nvariable ins_i loop 50\n"),
                std::string::npos);
      EXPECT_NE(d.input.find(" insert_every " + std::to_string(d.insert_every) + " "), std::string::npos);
    }
  }
  // Lower and more waves than the old two-wave rule (region top 0.19 m for these clumps).
  const lg::Deck d = lg::render_deck(s);
  EXPECT_DOUBLE_EQ(d.insertion_height_m, 2.0 * s.bed.bed_depth_m);
  EXPECT_GT(d.insert_waves, 2);
  lg::DeckOptions bad;
  bad.insertion_height_beds = 1.0;
  EXPECT_THROW((void)lg::render_deck(s, bad), terrafit::InputError);
}
