// The seed paper's published numbers (Han, Zhang, Zhang, Hu, Li, "Mechanical Performances of Typical Robot
// Feet Intruding into Sands", Energies 2020, 13(8), 1867, doi:10.3390/en13081867), as decoded in
// ../shared/seed/tables.md. One table in code, so reports, generators and tests cite the same values.
#pragma once

#include <array>
#include <optional>
#include <string_view>

#include "terrafit/geometry/foot.h"

namespace terrafit::models::han2020 {

// Table 4: P = K Z^n with P in MPa, Z in m, K in MPa m^-n.
struct BernsteinRow {
  geometry::FootShape foot;
  int sand;            // 1, 2, 3
  double K_MPa;        // [MPa m^-n]
  double n;            // [-]
  double r2;           // [-]
  double K_Pa() const { return K_MPa * 1e6; }  // [Pa m^-n]
};

inline constexpr std::array<BernsteinRow, 12> kTable4{{
    {geometry::FootShape::kHemispherical, 1, 0.10536, 0.91888, 0.85962},
    {geometry::FootShape::kHemispherical, 2, 0.13966, 0.90701, 0.89583},
    {geometry::FootShape::kHemispherical, 3, 0.36103, 0.67265, 0.58719},
    {geometry::FootShape::kSemicylindrical, 1, 0.06263, 1.20465, 0.98445},
    {geometry::FootShape::kSemicylindrical, 2, 0.09946, 1.13823, 0.98547},
    {geometry::FootShape::kSemicylindrical, 3, 0.08381, 1.12071, 0.97505},
    {geometry::FootShape::kRectangular, 1, 0.18920, 1.06698, 0.99601},
    {geometry::FootShape::kRectangular, 2, 0.23688, 1.07143, 0.99614},
    {geometry::FootShape::kRectangular, 3, 0.26057, 0.98692, 0.99464},
    {geometry::FootShape::kCircular, 1, 0.30313, 0.99680, 0.99203},
    {geometry::FootShape::kCircular, 2, 0.24921, 1.09116, 0.99652},
    {geometry::FootShape::kCircular, 3, 0.25219, 1.02336, 0.99379},
}};

// Table 5: A = a Z^b, A in m^2, Z in m, valid for Z <= 0.035 m.
struct AreaRow {
  geometry::FootShape foot;
  double a;   // [m^(2-b)]
  double b;   // [-]
  double r2;  // [-]
};
inline constexpr std::array<AreaRow, 2> kTable5{{
    {geometry::FootShape::kHemispherical, 0.1125, 0.8409, 0.9921},
    {geometry::FootShape::kSemicylindrical, 0.0330, 0.4576, 0.9406},
}};

// Tables 1-3, the sands' intrinsic and DEM interaction parameters.
struct SandRow {
  int sand;
  double bulk_density_kg_m3;
  double angle_of_stability_deg;  // mean of drawing-plate and funnel methods
  double youngs_modulus_Pa;
  double poisson;
  double shear_modulus_Pa;
  double restitution;             // particle-particle
  double static_friction;         // particle-particle
  double rolling_friction;        // particle-particle
};
inline constexpr std::array<SandRow, 3> kSands{{
    {1, 1464.44, 31.37, 23.97e6, 0.48, 8.12e6, 0.55, 0.32, 0.05},
    {2, 1394.90, 32.35, 17.28e6, 0.48, 5.85e6, 0.15, 0.20, 0.20},
    {3, 1294.59, 33.82, 15.59e6, 0.48, 5.28e6, 0.35, 1.16, 0.00},
}};

inline std::optional<BernsteinRow> table4(geometry::FootShape foot, int sand) {
  for (const auto& r : kTable4)
    if (r.foot == foot && r.sand == sand) return r;
  return std::nullopt;
}
inline std::optional<AreaRow> table5(geometry::FootShape foot) {
  for (const auto& r : kTable5)
    if (r.foot == foot) return r;
  return std::nullopt;
}

}  // namespace terrafit::models::han2020
