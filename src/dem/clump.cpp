// Multi-sphere clump templates, voxel mass properties of sphere unions, and the analytic foot closest point.
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>

#include "terrafit/dem/system.h"
#include "terrafit/error.h"

namespace terrafit::dem {

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kInf = std::numeric_limits<double>::infinity();
}  // namespace

std::string_view to_string(ParticleShape s) {
  switch (s) {
    case ParticleShape::kSphere: return "sphere";
    case ParticleShape::kStrip: return "strip";
    case ParticleShape::kPolygon: return "polygon";
  }
  return "sphere";
}

MassProperties union_mass_properties(const std::vector<SphereMember>& spheres, int n) {
  MassProperties mp;
  if (spheres.empty() || n < 2) return mp;
  Vec3 lo = Vec3::Constant(kInf), hi = Vec3::Constant(-kInf);
  for (const auto& s : spheres) {
    lo = lo.cwiseMin(s.offset - Vec3::Constant(s.radius));
    hi = hi.cwiseMax(s.offset + Vec3::Constant(s.radius));
  }
  const Vec3 h = (hi - lo) / n;
  const double dv = h.x() * h.y() * h.z();
  // Pass 1: volume and first moment; pass 2 about the centroid (better rounding).
  double count = 0.0;
  Vec3 sum = Vec3::Zero();
  std::vector<Vec3> inside;
  inside.reserve(static_cast<std::size_t>(n) * n * n / 2);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        const Vec3 p = lo + Vec3((i + 0.5) * h.x(), (j + 0.5) * h.y(), (k + 0.5) * h.z());
        for (const auto& s : spheres)
          if ((p - s.offset).squaredNorm() <= s.radius * s.radius) {
            inside.push_back(p);
            count += 1.0;
            sum += p;
            break;
          }
      }
  if (count == 0.0) return mp;
  mp.volume = count * dv;
  mp.centroid = sum / count;
  Mat3 in = Mat3::Zero();
  for (const Vec3& p : inside) {
    const Vec3 r = p - mp.centroid;
    in += r.squaredNorm() * Mat3::Identity() - r * r.transpose();
  }
  // Each cell also carries its own moment about its centre: dv (hy^2+hz^2)/12 etc.
  Mat3 cell = Mat3::Zero();
  cell(0, 0) = (h.y() * h.y() + h.z() * h.z()) / 12.0;
  cell(1, 1) = (h.x() * h.x() + h.z() * h.z()) / 12.0;
  cell(2, 2) = (h.x() * h.x() + h.y() * h.y()) / 12.0;
  mp.inertia = (in + count * cell) * dv;
  return mp;
}

ClumpTemplate make_clump_template(ParticleShape shape, int n_grid) {
  std::vector<SphereMember> raw;
  switch (shape) {
    case ParticleShape::kSphere:
      raw.push_back({Vec3::Zero(), 0.5});
      break;
    case ParticleShape::kStrip:
      // Three equal spheres in a row, centres 0.55 apart: an elongated grain of aspect ratio about 2.1.
      for (int k = -1; k <= 1; ++k) raw.push_back({Vec3(0.55 * k, 0.0, 0.0), 0.5});
      break;
    case ParticleShape::kPolygon: {
      // Four spheres on the vertices of a slightly flattened tetrahedron: a compact angular grain.
      const double a = 0.42;
      raw.push_back({Vec3(a, a, 0.6 * a), 0.5});
      raw.push_back({Vec3(-a, -a, 0.6 * a), 0.5});
      raw.push_back({Vec3(-a, a, -0.6 * a), 0.5});
      raw.push_back({Vec3(a, -a, -0.6 * a), 0.5});
      break;
    }
  }
  if (shape != ParticleShape::kSphere) {
    ClumpTemplate t = make_clump_template(raw, n_grid);
    t.shape = shape;
    return t;
  }
  ClumpTemplate t;
  t.shape = shape;
  {
    t.members = raw;
    const double v = kPi / 6.0;
    t.principal_inertia = Vec3::Constant(0.4 * v * 0.25);
    t.bounding_radius = 0.5;
    return t;
  }
  return t;
}

ClumpTemplate make_clump_template(const std::vector<SphereMember>& raw, int n_grid) {
  ClumpTemplate t;
  t.shape = ParticleShape::kPolygon;
  MassProperties mp = union_mass_properties(raw, n_grid);
  const double d_eq = std::cbrt(6.0 * mp.volume / kPi);
  const double s = 1.0 / d_eq;
  Eigen::SelfAdjointEigenSolver<Mat3> es(mp.inertia);
  Mat3 q = es.eigenvectors();
  if (q.determinant() < 0.0) q.col(2) = -q.col(2);
  t.bounding_radius = 0.0;
  for (const auto& m : raw) {
    SphereMember sm;
    sm.offset = s * (q.transpose() * (m.offset - mp.centroid));
    sm.radius = s * m.radius;
    t.bounding_radius = std::max(t.bounding_radius, sm.offset.norm() + sm.radius);
    t.members.push_back(sm);
  }
  t.principal_inertia = es.eigenvalues() * std::pow(s, 5);
  return t;
}

// ---- Foot closest point --------------------------------------------------------------------------------------
namespace {

enum Feature { kFlat = 0, kCurved = 1, kEdge = 2 };

struct Closest2 {
  double u = 0.0, z = 0.0, dist = kInf;  // closest point, unsigned distance
  Feature feature = kFlat;
};

// Profile {u^2 + (z-R)^2 <= R^2 for z < h} U {|u| <= c for z >= h}, queried at u >= 0.
Closest2 segment_profile(double R, double h, double u, double z, bool* inside) {
  const double c = h >= R ? R : std::sqrt(h * (2.0 * R - h));
  const double du = u, dz = z - R;
  const double dn = std::sqrt(du * du + dz * dz);
  *inside = (z >= h) ? (u <= c) : (z >= 0.0 && dn <= R);
  Closest2 best;
  // Arc (radial projection) if it falls inside the arc's range.
  if (dn > 0.0) {
    const double pu = R * du / dn, pz = R + R * dz / dn;
    if (pz <= h && pu >= 0.0) {
      best.u = pu;
      best.z = pz;
      best.dist = std::abs(dn - R);
      best.feature = kCurved;
    }
  }
  // Vertical side above the rim (includes the rim corner).
  const double sz = std::max(z, h);
  const double ds = std::hypot(u - c, z - sz);
  if (ds < best.dist) {
    best.u = c;
    best.z = sz;
    best.dist = ds;
    best.feature = (sz == h && z < h && c < R) ? kEdge : kFlat;
  }
  return best;
}

// Profile {|u| <= c, z >= 0}, queried at u >= 0.
Closest2 flat_profile(double c, double u, double z, bool* inside) {
  *inside = z >= 0.0 && u <= c;
  Closest2 best;
  if (*inside) {
    if (z <= c - u) {
      best = {u, 0.0, z, kFlat};
    } else {
      best = {c, z, c - u, kFlat};
    }
    return best;
  }
  const double bu = std::min(u, c), bz = std::max(z, 0.0);
  best.u = bu;
  best.z = bz;
  best.dist = std::hypot(u - bu, z - bz);
  best.feature = (u > c && z < 0.0) ? kEdge : kFlat;
  return best;
}

FootClosest finish(const Vec3& p, const Vec3& q, bool inside, double dist, double curvature) {
  FootClosest fc;
  fc.point = q;
  fc.curvature_radius = curvature;
  Vec3 d = inside ? Vec3(q - p) : Vec3(p - q);
  const double dn = d.norm();
  fc.distance = inside ? -dist : dist;
  fc.normal = dn > 0.0 ? Vec3(d / dn) : Vec3(0.0, 0.0, -1.0);
  return fc;
}

}  // namespace

FootClosest foot_closest_point(const geometry::Foot& foot, const Vec3& p) {
  using geometry::FootShape;
  switch (foot.shape) {
    case FootShape::kHemispherical:
    case FootShape::kCircular: {
      const double rho = std::hypot(p.x(), p.y());
      const double ex = rho > 0.0 ? p.x() / rho : 1.0, ey = rho > 0.0 ? p.y() / rho : 0.0;
      bool inside = false;
      const Closest2 c = foot.shape == FootShape::kHemispherical
                             ? segment_profile(foot.radius_m, foot.thickness_m, rho, p.z(), &inside)
                             : flat_profile(foot.radius_m, rho, p.z(), &inside);
      const double curv = c.feature == kCurved ? foot.radius_m : (c.feature == kEdge ? 0.0 : kInf);
      return finish(p, Vec3(c.u * ex, c.u * ey, c.z), inside, c.dist, curv);
    }
    case FootShape::kSemicylindrical: {
      const double hl = 0.5 * foot.length_m;
      bool in2 = false;
      const double sy = p.y() < 0.0 ? -1.0 : 1.0;
      const Closest2 c = segment_profile(foot.radius_m, foot.thickness_m, std::abs(p.y()), p.z(), &in2);
      const double ax = std::abs(p.x());
      const double sx = p.x() < 0.0 ? -1.0 : 1.0;
      if (ax <= hl) {
        if (in2) {
          const double dend = hl - ax;
          if (dend < c.dist) return finish(p, Vec3(sx * hl, p.y(), p.z()), true, dend, kInf);
        }
        const double curv = c.feature == kCurved ? -foot.radius_m : (c.feature == kEdge ? 0.0 : kInf);
        return finish(p, Vec3(p.x(), sy * c.u, c.z), in2, c.dist, curv);
      }
      // Beyond an end face.
      const Vec3 q(sx * hl, in2 ? p.y() : sy * c.u, in2 ? p.z() : c.z);
      return finish(p, q, false, (p - q).norm(), in2 ? kInf : 0.0);
    }
    case FootShape::kRectangular: {
      const double hx = 0.5 * foot.length_m, hy = 0.5 * foot.width_m;
      const bool inside = std::abs(p.x()) <= hx && std::abs(p.y()) <= hy && p.z() >= 0.0;
      if (inside) {
        const double dz = p.z(), dx = hx - std::abs(p.x()), dy = hy - std::abs(p.y());
        if (dz <= dx && dz <= dy) return finish(p, Vec3(p.x(), p.y(), 0.0), true, dz, kInf);
        if (dx <= dy) return finish(p, Vec3(p.x() < 0 ? -hx : hx, p.y(), p.z()), true, dx, kInf);
        return finish(p, Vec3(p.x(), p.y() < 0 ? -hy : hy, p.z()), true, dy, kInf);
      }
      const Vec3 q(std::clamp(p.x(), -hx, hx), std::clamp(p.y(), -hy, hy), std::max(p.z(), 0.0));
      const int clamped = (q.x() != p.x()) + (q.y() != p.y()) + (q.z() != p.z());
      return finish(p, q, false, (p - q).norm(), clamped >= 2 ? 0.0 : kInf);
    }
  }
  return {};
}

}  // namespace terrafit::dem
