// The seed paper's four robot feet as exact analytic solids (Han et al., Energies 2020, 13, 1867, Sec. 2.1).
// Each foot is 35 mm thick with a 9815 mm^2 plantar (sand-contacting) surface; docs/geometry.md derives every
// other dimension from those two facts. Depth Z is measured from the foot's lowest point down into the bed.
// Above its thickness each foot continues as a prism of its full cross-section (the leg/fixture), so A(Z) is
// constant for Z > thickness, as the paper's revised model assumes (Table 6).
#pragma once

#include <string>
#include <string_view>

#include "terrafit/io/curve.h"

namespace terrafit::geometry {

enum class FootShape { kHemispherical, kSemicylindrical, kRectangular, kCircular };

std::string_view to_string(FootShape shape);
// Accepts the names to_string gives (and "hemisphere", "semicylinder", "rectangle", "circle", "plate").
// Throws InputError naming the accepted values.
FootShape foot_shape_from_string(std::string_view name);

// Dimensions [m]. Meaning depends on the shape:
//   hemispherical   : spherical cap, sphere radius `radius_m`, cap height `thickness_m`
//   semicylindrical : cylinder segment of radius `radius_m`, height `thickness_m`, axis length `length_m`
//   rectangular     : flat box `length_m` x `width_m`, `thickness_m` thick
//   circular        : flat disc of radius `radius_m`, `thickness_m` thick
struct Foot {
  FootShape shape = FootShape::kCircular;
  double thickness_m = 0.035;  // height of the shaped part [m]
  double radius_m = 0.0;       // see above [m]
  double length_m = 0.0;       // see above [m]
  double width_m = 0.0;        // see above [m]

  // The paper's foot of this shape at a linear scale (1 = full size, 0.25 = the DEM feet).
  static Foot paper(FootShape shape, double scale = 1.0);
  static Foot paper(std::string_view name, double scale = 1.0);

  std::string name() const { return std::string(to_string(shape)); }
  // True for the curved feet whose cross-section grows with depth (hemispherical, semicylindrical).
  bool variable_area() const;
  // Depth at which the cross-section stops growing [m] (= thickness for curved feet, 0 for flat ones).
  double transition_depth_m() const;
  // Horizontal cross-section at depth z >= 0 [m^2]; 0 for z <= 0 on curved feet; full area for flat feet.
  double cross_section_m2(double z) const;
  // dA/dz [m]
  double cross_section_slope_m(double z) const;
  // Volume of the foot (and its prismatic continuation) below the plane at depth z [m^3].
  double displaced_volume_m3(double z) const;
  // Cross-section once fully immersed [m^2].
  double full_area_m2() const;
  // Area of the sand-contacting (plantar) surface [m^2]: the curved surface for curved feet, the flat sole
  // otherwise. 9815 mm^2 for every paper foot at scale 1.
  double plantar_area_m2() const;
  // Horizontal footprint extents [m]: along x (length) and y (width) of the full cross-section.
  double extent_x_m() const;
  double extent_y_m() const;
  // Height above the lowest point of the foot's surface at horizontal offset (x, y) from its axis [m],
  // or +infinity where (x, y) lies outside the footprint. Used by the DEM for exact contact geometry.
  double surface_height_m(double x, double y) const;
  // Throws InputError if a dimension is not positive/finite.
  void validate() const;
};

// Bekker's plate width b of a flat foot [m]: the radius of a circular plate, the smaller side of a rectangular
// one (docs/models.md, "Bekker plate width"). Throws InputError for a curved foot (its area grows with depth:
// it is no Bekker plate).
double bekker_plate_width_m(const Foot& foot);

// Linear scale of the paper foot a curve was recorded with, from its `# foot_scale:` metadata line (as
// `terrafit simulate` writes it); `fallback` when the line is absent. Throws InputError naming `source` if the
// value is not a positive number.
double foot_scale_from_metadata(const CurveMetadata& meta, double fallback, const std::string& source);

// Paper constants.
inline constexpr double kPaperThickness_m = 0.035;
inline constexpr double kPaperPlantarArea_m2 = 9815e-6;

}  // namespace terrafit::geometry
