#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "terrafit/error.h"
#include "terrafit/geometry/foot.h"

using terrafit::geometry::Foot;
using terrafit::geometry::FootShape;

namespace {
constexpr FootShape kShapes[] = {FootShape::kHemispherical, FootShape::kSemicylindrical, FootShape::kRectangular,
                                 FootShape::kCircular};
constexpr double kPi = std::numbers::pi;

// Volume below depth z by Simpson integration of A(z') over [0, z]: an independent check of V(Z).
double integrate_area(const Foot& f, double z, int n = 4000) {
  const double h = z / n;
  double s = f.cross_section_m2(1e-15) + f.cross_section_m2(z);
  for (int i = 1; i < n; ++i) s += (i % 2 ? 4.0 : 2.0) * f.cross_section_m2(i * h);
  return s * h / 3.0;
}
// Cross-section at depth z counted on a fine grid of the footprint from the surface height: independent of
// the closed-form A(Z).
double grid_area(const Foot& f, double z, int n = 1200) {
  const double lx = f.extent_x_m(), ly = f.extent_y_m();
  const double dx = lx / n, dy = ly / n;
  int count = 0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      if (f.surface_height_m(-0.5 * lx + (i + 0.5) * dx, -0.5 * ly + (j + 0.5) * dy) <= z) ++count;
  return count * dx * dy;
}
}  // namespace

TEST(Foot, EveryPaperFootHasThePlantarAreaAndThickness) {
  for (FootShape s : kShapes) {
    const Foot f = Foot::paper(s);
    EXPECT_NEAR(f.plantar_area_m2(), 9815e-6, 1e-12) << f.name();
    EXPECT_DOUBLE_EQ(f.thickness_m, 0.035);
  }
}

TEST(Foot, DerivedDimensionsMatchClosedForms) {
  EXPECT_NEAR(Foot::paper(FootShape::kCircular).radius_m, std::sqrt(9815e-6 / kPi), 1e-15);
  EXPECT_NEAR(Foot::paper(FootShape::kCircular).radius_m, 0.05590, 1e-5);
  EXPECT_NEAR(Foot::paper(FootShape::kHemispherical).radius_m, 9815e-6 / (2 * kPi * 0.035), 1e-15);  // 44.63 mm
  EXPECT_NEAR(Foot::paper(FootShape::kSemicylindrical).length_m, 9815e-6 / (kPi * 0.035), 1e-15);  // 89.26 mm
  const Foot r = Foot::paper(FootShape::kRectangular);
  EXPECT_NEAR(r.length_m, 2 * r.width_m, 1e-15);
  EXPECT_NEAR(r.length_m * r.width_m, 9815e-6, 1e-15);
}

TEST(Foot, CurvedCrossSectionsFollowClosedFormsAndBecomeConstant) {
  const Foot h = Foot::paper(FootShape::kHemispherical);
  const double R = h.radius_m;
  EXPECT_NEAR(h.cross_section_m2(0.01), kPi * 0.01 * (2 * R - 0.01), 1e-15);
  EXPECT_NEAR(h.cross_section_m2(0.035), h.full_area_m2(), 1e-15);
  EXPECT_DOUBLE_EQ(h.cross_section_m2(0.05), h.full_area_m2());
  EXPECT_DOUBLE_EQ(h.cross_section_m2(0.0), 0.0);
  const Foot c = Foot::paper(FootShape::kSemicylindrical);
  EXPECT_NEAR(c.cross_section_m2(0.01), 2 * std::sqrt(0.01 * (2 * 0.035 - 0.01)) * c.length_m, 1e-15);
  EXPECT_NEAR(c.full_area_m2(), 2 * 0.035 * c.length_m, 1e-15);  // half cylinder: full width 2R
  EXPECT_DOUBLE_EQ(Foot::paper(FootShape::kCircular).cross_section_m2(0.02), Foot::paper(FootShape::kCircular).full_area_m2());
}

TEST(Foot, DisplacedVolumeIsTheIntegralOfTheCrossSection) {
  for (FootShape s : kShapes) {
    const Foot f = Foot::paper(s);
    for (double z : {0.005, 0.02, 0.035, 0.05}) {
      EXPECT_NEAR(f.displaced_volume_m3(z), integrate_area(f, z), 1e-6 * f.displaced_volume_m3(z) + 1e-12)
          << f.name() << " z=" << z;
    }
  }
  const Foot h = Foot::paper(FootShape::kHemispherical);
  EXPECT_NEAR(h.displaced_volume_m3(0.035), kPi * 0.035 * 0.035 * (h.radius_m - 0.035 / 3), 1e-15);
}

TEST(Foot, CrossSectionAgreesWithSurfaceHeightOnAGrid) {
  for (FootShape s : kShapes) {
    const Foot f = Foot::paper(s, 0.25);
    for (double z : {0.002, 0.005, 0.0087, 0.02}) {
      const double exact = f.cross_section_m2(z);
      EXPECT_NEAR(grid_area(f, z), exact, 0.01 * exact) << f.name() << " z=" << z;
    }
  }
}

TEST(Foot, CrossSectionSlopeMatchesFiniteDifferences) {
  for (FootShape s : {FootShape::kHemispherical, FootShape::kSemicylindrical}) {
    const Foot f = Foot::paper(s);
    for (double z : {0.003, 0.015, 0.03}) {
      const double h = 1e-7;
      const double fd = (f.cross_section_m2(z + h) - f.cross_section_m2(z - h)) / (2 * h);
      EXPECT_NEAR(f.cross_section_slope_m(z), fd, 1e-6 * std::abs(fd)) << f.name();
    }
  }
}

TEST(Foot, ScalingScalesAreasAndVolumes) {
  for (FootShape s : kShapes) {
    const Foot a = Foot::paper(s), b = Foot::paper(s, 0.25);
    EXPECT_NEAR(b.full_area_m2(), a.full_area_m2() / 16, 1e-15);
    EXPECT_NEAR(b.displaced_volume_m3(0.25 * 0.02), a.displaced_volume_m3(0.02) / 64, 1e-15);
    EXPECT_NEAR(b.transition_depth_m(), 0.25 * a.transition_depth_m(), 1e-15);
  }
}

TEST(Foot, NamesAreReadWhateverTheirCaseOrSeparatorsAndUnknownOnesAreRejected) {
  for (FootShape s : kShapes) EXPECT_EQ(terrafit::geometry::foot_shape_from_string(to_string(s)), s);
  EXPECT_EQ(terrafit::geometry::foot_shape_from_string("plate"), FootShape::kCircular);
  // Case, blanks and separators are not part of the name.
  EXPECT_EQ(terrafit::geometry::foot_shape_from_string(" Hemispherical "), FootShape::kHemispherical);
  EXPECT_EQ(terrafit::geometry::foot_shape_from_string("Semi-cylindrical"), FootShape::kSemicylindrical);
  EXPECT_EQ(terrafit::geometry::foot_shape_from_string("half_cylinder"), FootShape::kSemicylindrical);
  EXPECT_EQ(terrafit::geometry::foot_shape_from_string("CIRCULAR"), FootShape::kCircular);
  try {
    terrafit::geometry::foot_shape_from_string("hoof");
    FAIL();
  } catch (const terrafit::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("expected one of hemispherical"), std::string::npos);
  }
  EXPECT_THROW(Foot::paper(FootShape::kCircular, -1.0), terrafit::InputError);
  Foot bad = Foot::paper(FootShape::kHemispherical);
  bad.thickness_m = 0.1;  // cap higher than the sphere radius
  EXPECT_THROW(bad.validate(), terrafit::InputError);
}
