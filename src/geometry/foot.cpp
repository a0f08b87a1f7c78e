// Exact geometry of the paper's four feet. Derivations: docs/geometry.md.
#include "terrafit/geometry/foot.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <numbers>
#include <string>

#include "terrafit/error.h"
#include "terrafit/name_key.h"

namespace terrafit::geometry {

namespace {
constexpr double kPi = std::numbers::pi;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr FootShape kAllShapes[] = {FootShape::kHemispherical, FootShape::kSemicylindrical,
                                    FootShape::kRectangular, FootShape::kCircular};
// Half-width of a circular segment of radius r and height h (the chord's half-length) [m].
double segment_half_width(double r, double h) { return std::sqrt(std::max(0.0, h * (2.0 * r - h))); }
}  // namespace

std::string_view to_string(FootShape shape) {
  switch (shape) {
    case FootShape::kHemispherical: return "hemispherical";
    case FootShape::kSemicylindrical: return "semicylindrical";
    case FootShape::kRectangular: return "rectangular";
    case FootShape::kCircular: return "circular";
  }
  return "unknown";
}

FootShape foot_shape_from_string(std::string_view name) {
  // Spelling is not the user's problem: case, surrounding blanks and the separators in "Semi-cylindrical",
  // "semi_cylindrical", "half cylinder" are ignored.
  const std::string key = name_key(name);
  for (FootShape s : kAllShapes)
    if (key == to_string(s)) return s;
  if (key == "hemisphere" || key == "spherical" || key == "sphere" || key == "spheretip") return FootShape::kHemispherical;
  if (key == "semicylinder" || key == "cylindrical" || key == "halfcylinder" || key == "halfcylindrical")
    return FootShape::kSemicylindrical;
  if (key == "rectangle" || key == "box" || key == "rectangularplate") return FootShape::kRectangular;
  if (key == "circle" || key == "disc" || key == "disk" || key == "plate" || key == "circularplate")
    return FootShape::kCircular;
  throw InputError("unknown foot '" + std::string(name) +
                   "': expected one of hemispherical, semicylindrical, rectangular, circular");
}

Foot Foot::paper(FootShape shape, double scale) {
  if (!(scale > 0.0) || !std::isfinite(scale))
    throw InputError("foot scale must be a positive number, got " + std::to_string(scale));
  const double h = kPaperThickness_m;
  const double s = kPaperPlantarArea_m2;
  Foot f;
  f.shape = shape;
  f.thickness_m = h;
  switch (shape) {
    case FootShape::kHemispherical:
      // Spherical cap of height h whose curved surface 2 pi R h equals the plantar area.
      f.radius_m = s / (2.0 * kPi * h);
      break;
    case FootShape::kSemicylindrical:
      // Half cylinder (radius = thickness) whose curved surface pi R L equals the plantar area.
      f.radius_m = h;
      f.length_m = s / (kPi * h);
      break;
    case FootShape::kRectangular:
      // Flat sole L x W = plantar area with L = 2 W (aspect ratio chosen, see docs/geometry.md).
      f.width_m = std::sqrt(s / 2.0);
      f.length_m = 2.0 * f.width_m;
      break;
    case FootShape::kCircular:
      f.radius_m = std::sqrt(s / kPi);
      break;
  }
  f.thickness_m *= scale;
  f.radius_m *= scale;
  f.length_m *= scale;
  f.width_m *= scale;
  return f;
}

Foot Foot::paper(std::string_view name, double scale) { return paper(foot_shape_from_string(name), scale); }

bool Foot::variable_area() const {
  return shape == FootShape::kHemispherical || shape == FootShape::kSemicylindrical;
}

double Foot::transition_depth_m() const { return variable_area() ? thickness_m : 0.0; }

double Foot::full_area_m2() const {
  switch (shape) {
    case FootShape::kHemispherical: {
      const double a = segment_half_width(radius_m, thickness_m);
      return kPi * a * a;
    }
    case FootShape::kSemicylindrical: return 2.0 * segment_half_width(radius_m, thickness_m) * length_m;
    case FootShape::kRectangular: return length_m * width_m;
    case FootShape::kCircular: return kPi * radius_m * radius_m;
  }
  return 0.0;
}

double Foot::cross_section_m2(double z) const {
  if (!variable_area()) return z < 0.0 ? 0.0 : full_area_m2();
  if (z <= 0.0) return 0.0;
  if (z >= thickness_m) return full_area_m2();
  if (shape == FootShape::kHemispherical) return kPi * z * (2.0 * radius_m - z);
  return 2.0 * segment_half_width(radius_m, z) * length_m;
}

double Foot::cross_section_slope_m(double z) const {
  if (!variable_area() || z <= 0.0 || z >= thickness_m) return 0.0;
  if (shape == FootShape::kHemispherical) return 2.0 * kPi * (radius_m - z);
  return 2.0 * length_m * (radius_m - z) / segment_half_width(radius_m, z);
}

double Foot::displaced_volume_m3(double z) const {
  if (z <= 0.0) return 0.0;
  const double zc = std::min(z, thickness_m);
  double v = 0.0;
  switch (shape) {
    case FootShape::kHemispherical:
      v = kPi * zc * zc * (radius_m - zc / 3.0);
      break;
    case FootShape::kSemicylindrical: {
      const double r = radius_m;
      const double seg = r * r * std::acos((r - zc) / r) - (r - zc) * segment_half_width(r, zc);
      v = seg * length_m;
      break;
    }
    case FootShape::kRectangular:
    case FootShape::kCircular:
      return full_area_m2() * z;
  }
  return v + full_area_m2() * std::max(0.0, z - thickness_m);
}

double Foot::plantar_area_m2() const {
  switch (shape) {
    case FootShape::kHemispherical: return 2.0 * kPi * radius_m * thickness_m;
    case FootShape::kSemicylindrical: {
      const double theta = std::acos((radius_m - thickness_m) / radius_m);  // half-angle of the arc
      return 2.0 * radius_m * theta * length_m;
    }
    case FootShape::kRectangular: return length_m * width_m;
    case FootShape::kCircular: return kPi * radius_m * radius_m;
  }
  return 0.0;
}

double Foot::extent_x_m() const {
  switch (shape) {
    case FootShape::kHemispherical: return 2.0 * segment_half_width(radius_m, thickness_m);
    case FootShape::kSemicylindrical: return length_m;
    case FootShape::kRectangular: return length_m;
    case FootShape::kCircular: return 2.0 * radius_m;
  }
  return 0.0;
}

double Foot::extent_y_m() const {
  switch (shape) {
    case FootShape::kHemispherical: return extent_x_m();
    case FootShape::kSemicylindrical: return 2.0 * segment_half_width(radius_m, thickness_m);
    case FootShape::kRectangular: return width_m;
    case FootShape::kCircular: return 2.0 * radius_m;
  }
  return 0.0;
}

double Foot::surface_height_m(double x, double y) const {
  switch (shape) {
    case FootShape::kHemispherical: {
      const double a = segment_half_width(radius_m, thickness_m);
      const double r2 = x * x + y * y;
      if (r2 > a * a) return kInf;
      return radius_m - std::sqrt(radius_m * radius_m - r2);
    }
    case FootShape::kSemicylindrical: {
      const double w = segment_half_width(radius_m, thickness_m);
      if (std::abs(x) > 0.5 * length_m || std::abs(y) > w) return kInf;
      return radius_m - std::sqrt(radius_m * radius_m - y * y);
    }
    case FootShape::kRectangular:
      return (std::abs(x) > 0.5 * length_m || std::abs(y) > 0.5 * width_m) ? kInf : 0.0;
    case FootShape::kCircular:
      return (x * x + y * y > radius_m * radius_m) ? kInf : 0.0;
  }
  return kInf;
}

double bekker_plate_width_m(const Foot& foot) {
  foot.validate();
  switch (foot.shape) {
    case FootShape::kCircular: return foot.radius_m;
    case FootShape::kRectangular: return std::min(foot.length_m, foot.width_m);
    case FootShape::kHemispherical:
    case FootShape::kSemicylindrical: break;
  }
  throw InputError("Bekker plate: expected a flat plate (circular or rectangular), found a " + foot.name() +
                   " foot (its area grows with depth)");
}

double foot_scale_from_metadata(const CurveMetadata& meta, double fallback, const std::string& source) {
  const auto it = meta.extra.find("foot_scale");
  if (it == meta.extra.end()) return fallback;
  const char* text = it->second.c_str();
  char* end = nullptr;
  const double scale = std::strtod(text, &end);
  if (end == text || *end != '\0' || !(scale > 0.0) || !std::isfinite(scale))
    throw InputError(source, 0, "foot_scale",
                     "expected a positive number in '# foot_scale:', found '" + it->second + "'");
  return scale;
}

void Foot::validate() const {
  auto pos = [&](double v, const char* what) {
    if (!(v > 0.0) || !std::isfinite(v))
      throw InputError(name() + " foot: " + what + " must be a positive length in m, got " + std::to_string(v));
  };
  pos(thickness_m, "thickness_m");
  switch (shape) {
    case FootShape::kHemispherical:
      pos(radius_m, "radius_m");
      if (thickness_m > radius_m)
        throw InputError("hemispherical foot: cap height thickness_m (" + std::to_string(thickness_m) +
                         " m) must not exceed the sphere radius radius_m (" + std::to_string(radius_m) + " m)");
      break;
    case FootShape::kSemicylindrical:
      pos(radius_m, "radius_m");
      pos(length_m, "length_m");
      if (thickness_m > radius_m)
        throw InputError("semicylindrical foot: segment height thickness_m must not exceed radius_m");
      break;
    case FootShape::kRectangular:
      pos(length_m, "length_m");
      pos(width_m, "width_m");
      break;
    case FootShape::kCircular:
      pos(radius_m, "radius_m");
      break;
  }
}

}  // namespace terrafit::geometry
