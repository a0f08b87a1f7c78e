// The foot's one JSON form (terrafit/geometry/foot_json.h): every paper foot at two scales round-trips to the
// same exact geometry; a paper foot's bare name is accepted; malformed forms are one-line InputErrors naming
// where they were read.
#include <gtest/gtest.h>

#include <string>

#include "terrafit/error.h"
#include "terrafit/geometry/foot_json.h"

namespace geo = terrafit::geometry;

TEST(FootJson, EveryPaperFootAtTwoScalesRoundTripsToTheSameGeometry) {
  for (auto shape : {geo::FootShape::kHemispherical, geo::FootShape::kSemicylindrical, geo::FootShape::kRectangular,
                     geo::FootShape::kCircular})
    for (double scale : {1.0, 0.25}) {
      const geo::Foot f = geo::Foot::paper(shape, scale);
      const nlohmann::json j = geo::foot_to_json(f);
      EXPECT_EQ(j.at("shape"), std::string(geo::to_string(shape)));
      const geo::Foot g = geo::foot_from_json(nlohmann::json::parse(j.dump()), "test");
      EXPECT_EQ(g.shape, f.shape);
      for (double z : {0.001, 0.5 * f.thickness_m, 2.0 * f.thickness_m}) {
        EXPECT_DOUBLE_EQ(g.cross_section_m2(z), f.cross_section_m2(z)) << j.dump() << " z " << z;
      }
      EXPECT_DOUBLE_EQ(g.full_area_m2(), f.full_area_m2());
    }
  EXPECT_DOUBLE_EQ(geo::foot_from_json("hemispherical", "test").full_area_m2(),
                   geo::Foot::paper(geo::FootShape::kHemispherical).full_area_m2());
}

TEST(FootJson, MalformedFormsAreInputErrorsNamingWhereTheyWereRead) {
  auto message = [](const nlohmann::json& j) {
    try {
      geo::foot_from_json(j, "fit.json: context.foot");
    } catch (const terrafit::InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message(3), "fit.json: context.foot must be an object with a 'shape' string, found 3");
  EXPECT_EQ(message({{"shape", "circular"}, {"radius_m", "big"}}),
            "fit.json: context.foot.radius_m must be a number in m, found \"big\"");
  EXPECT_NE(message({{"shape", "circular"}, {"radius_m", -0.01}}).find("fit.json: context.foot: "), std::string::npos);
  EXPECT_NE(message({{"shape", "triangle"}}).find("triangle"), std::string::npos);
}

TEST(FootJson, ACurveFilesFootMetadataNamesAPaperFootOrAFootByItsDimensions) {
  // A foot given by its dimensions round-trips through `# foot:` + `# foot_json:` (as `terrafit simulate` writes).
  geo::Foot plate;
  plate.shape = geo::FootShape::kCircular;
  plate.radius_m = 0.04;
  plate.thickness_m = 0.01;
  terrafit::CurveMetadata m;
  geo::foot_to_metadata(plate, &m);
  EXPECT_EQ(m.foot, "circular");
  const auto back = geo::foot_from_metadata(m, "plate.csv");
  ASSERT_TRUE(back.has_value());
  EXPECT_DOUBLE_EQ(back->radius_m, 0.04);
  EXPECT_DOUBLE_EQ(back->full_area_m2(), std::numbers::pi * 0.04 * 0.04);
  // A shape name: the paper's foot at the file's `# foot_scale:`, else at the default scale.
  terrafit::CurveMetadata p;
  p.foot = "rectangular";
  EXPECT_DOUBLE_EQ(geo::foot_from_metadata(p, "p.csv", 0.5)->length_m,
                   geo::Foot::paper(geo::FootShape::kRectangular, 0.5).length_m);
  p.extra["foot_scale"] = "0.25";
  EXPECT_DOUBLE_EQ(geo::foot_from_metadata(p, "p.csv", 0.5)->length_m,
                   geo::Foot::paper(geo::FootShape::kRectangular, 0.25).length_m);
  EXPECT_FALSE(geo::foot_from_metadata(terrafit::CurveMetadata{}, "none.csv").has_value());
  // A `# foot_json:` that contradicts `# foot:` or is not JSON is refused, naming the file.
  m.foot = "hemispherical";
  EXPECT_THROW(geo::foot_from_metadata(m, "plate.csv"), terrafit::InputError);
  m.foot = "circular";
  m.extra["foot_json"] = "{radius";
  try {
    geo::foot_from_metadata(m, "plate.csv");
    ADD_FAILURE() << "no error";
  } catch (const terrafit::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("plate.csv"), std::string::npos) << e.what();
  }
}

TEST(FootJson, BekkerPlateWidthIsTheRadiusOfADiscAndTheSmallerSideOfABox) {
  geo::Foot disc;
  disc.shape = geo::FootShape::kCircular;
  disc.radius_m = 0.03;
  EXPECT_DOUBLE_EQ(geo::bekker_plate_width_m(disc), 0.03);
  geo::Foot box;
  box.shape = geo::FootShape::kRectangular;
  box.length_m = 0.1;
  box.width_m = 0.04;
  EXPECT_DOUBLE_EQ(geo::bekker_plate_width_m(box), 0.04);
  EXPECT_THROW(geo::bekker_plate_width_m(geo::Foot::paper(geo::FootShape::kHemispherical)), terrafit::InputError);
}
