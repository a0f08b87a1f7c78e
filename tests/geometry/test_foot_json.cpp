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
