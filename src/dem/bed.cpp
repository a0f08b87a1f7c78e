// Bed preparation, prepared-bed files and VTK snapshots.
#include "terrafit/dem/bed.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>

#include "terrafit/error.h"
#include "terrafit/io/csv.h"

namespace terrafit::dem {

namespace {
constexpr double kPi = 3.14159265358979323846;
}

const ClumpTemplate& clump_template(ParticleShape shape) {
  static const ClumpTemplate t[3] = {make_clump_template(ParticleShape::kSphere),
                                     make_clump_template(ParticleShape::kStrip),
                                     make_clump_template(ParticleShape::kPolygon)};
  return t[static_cast<int>(shape)];
}

int resolve_threads(int requested) { return requested > 0 ? requested : std::max(1, omp_get_max_threads()); }

std::vector<SizeClass> used_size_classes(const Sand& sand) {
  std::vector<SizeClass> out;
  double total = 0.0;
  for (const auto& c : sand.size_distribution) {
    if (c.d_max_m <= sand.min_diameter_m || c.mass_fraction <= 0.0) continue;
    SizeClass u = c;
    u.d_min_m = std::max(c.d_min_m, sand.min_diameter_m);
    u.d_min_m *= sand.size_scale;
    u.d_max_m *= sand.size_scale;
    total += c.mass_fraction;
    out.push_back(u);
  }
  for (auto& c : out) c.mass_fraction /= total;
  return out;
}

double smallest_sphere_radius(const Scenario& s) {
  const auto cls = used_size_classes(s.sand);
  double dmin = 1e300;
  for (const auto& c : cls) dmin = std::min(dmin, std::max(c.d_min_m, 1e-9));
  double rmin = 0.5;
  if (s.shape == ShapeMix::kIrregular) {
    if (s.sand.share_strip > 0.0)
      for (const auto& m : clump_template(ParticleShape::kStrip).members) rmin = std::min(rmin, m.radius);
    if (s.sand.share_polygon > 0.0)
      for (const auto& m : clump_template(ParticleShape::kPolygon).members) rmin = std::min(rmin, m.radius);
  }
  return rmin * dmin;
}

double choose_time_step(const Scenario& s, double* rayleigh) {
  const double tr = rayleigh_time(smallest_sphere_radius(s), s.sand.particle);
  if (rayleigh) *rayleigh = tr;
  if (s.numerics.dt_s > 0.0) {
    if (s.numerics.dt_s > s.numerics.dt_stable_limit * tr) {
      std::ostringstream m;
      m << "numerics.dt_s: requested time step " << s.numerics.dt_s << " s exceeds the stable limit "
        << s.numerics.dt_stable_limit << " x Rayleigh time " << tr << " s = " << s.numerics.dt_stable_limit * tr
        << " s (smallest sphere radius " << smallest_sphere_radius(s) << " m)";
      throw InputError(m.str());
    }
    return s.numerics.dt_s;
  }
  return s.numerics.dt_safety * tr;
}

SystemOptions system_options(const Scenario& s, double dt, int threads) {
  SystemOptions o;
  o.models = s.physics;
  o.particle = s.sand.particle;
  o.foot_material = s.sand.foot_material;
  o.wall_material = s.sand.wall_material;
  o.pp = s.sand.particle_particle;
  o.pf = s.sand.particle_foot;
  o.pw = s.sand.particle_wall;
  o.gravity = s.numerics.gravity_m_s2;
  o.dt = dt;
  double dmax = 0.0;
  for (const auto& c : used_size_classes(s.sand)) dmax = std::max(dmax, c.d_max_m);
  double rmax = 0.5;
  for (int k = 0; k < 3; ++k)
    for (const auto& m : clump_template(static_cast<ParticleShape>(k)).members) rmax = std::max(rmax, m.radius);
  o.skin = s.numerics.skin_fraction * rmax * dmax;
  o.threads = threads;
  return o;
}

std::vector<BodyState> sample_bodies(const Scenario& s, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const auto cls = used_size_classes(s.sand);
  // Number probability of a class: mass fraction / mean d^3 (d uniform within the class).
  std::vector<double> p;
  for (const auto& c : cls) {
    const double a = c.d_min_m, b = c.d_max_m;
    const double mean_d3 = (std::pow(b, 4) - std::pow(a, 4)) / (4.0 * (b - a));
    p.push_back(c.mass_fraction / mean_d3);
  }
  double psum = 0.0;
  for (double v : p) psum += v;
  const double shares[3] = {s.sand.share_sphere, s.sand.share_strip, s.sand.share_polygon};
  const double ssum = shares[0] + shares[1] + shares[2];
  const double target = s.bed.assumed_packing * s.bed.box_x_m * s.bed.box_y_m * s.bed.bed_depth_m;
  std::vector<BodyState> out;
  double vol = 0.0;
  while (vol < target && out.size() < kMaxBodies) {
    double x = u01(rng) * psum;
    std::size_t k = 0;
    while (k + 1 < p.size() && x > p[k]) x -= p[k++];
    BodyState b;
    b.diameter = cls[k].d_min_m + u01(rng) * (cls[k].d_max_m - cls[k].d_min_m);
    b.shape = 0;
    const double y = u01(rng) * ssum;  // always drawn, so both mixes see the same sizes
    if (s.shape == ShapeMix::kIrregular) b.shape = y < shares[0] ? 0 : (y < shares[0] + shares[1] ? 1 : 2);
    // Uniform random orientation (Shoemake).
    const double u1 = u01(rng), u2 = 2 * kPi * u01(rng), u3 = 2 * kPi * u01(rng);
    b.orientation = Quat(std::sqrt(u1) * std::cos(u3), std::sqrt(1 - u1) * std::sin(u2),
                         std::sqrt(1 - u1) * std::cos(u2), std::sqrt(u1) * std::sin(u3));
    vol += kPi / 6.0 * b.diameter * b.diameter * b.diameter;
    out.push_back(b);
  }
  return out;
}

void place_bodies(std::vector<BodyState>& bodies, double lx, double ly, uint64_t seed) {
  // Random sequential addition with an overlap test on the member spheres (not on bounding spheres, which
  // would leave elongated clumps far apart): each body tries random spots in a thin layer above the current
  // fill level; when it finds none, the layer moves up.
  std::mt19937_64 rng(seed ^ 0x9e3779b97f4a7c15ULL);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  double rb_max = 0.0, rm_max = 0.0;
  auto tmpl = [&](const BodyState& b) -> const ClumpTemplate& { return clump_template(static_cast<ParticleShape>(b.shape)); };
  for (const auto& b : bodies) {
    rb_max = std::max(rb_max, tmpl(b).bounding_radius * b.diameter);
    for (const auto& m : tmpl(b).members) rm_max = std::max(rm_max, m.radius * b.diameter);
  }
  const double cell = 2.0 * rm_max * 1.01;
  const int nx = std::max(1, static_cast<int>(lx / cell)), ny = std::max(1, static_cast<int>(ly / cell));
  const double cx = lx / nx, cy = ly / ny;
  struct Placed { Vec3 c; double r; };
  std::vector<std::vector<Placed>> grid;  // (iz * ny + iy) * nx + ix
  auto index = [&](const Vec3& p, int& ix, int& iy, int& iz) {
    ix = std::clamp(static_cast<int>(p.x() / cx), 0, nx - 1);
    iy = std::clamp(static_cast<int>(p.y() / cy), 0, ny - 1);
    iz = std::max(0, static_cast<int>(p.z() / cell));
  };
  const double gap = 1.005;  // members start 0.5 % apart
  double z_lo = 0.0;
  std::vector<Vec3> world;
  for (std::size_t k = 0; k < bodies.size(); ++k) {
    const ClumpTemplate& t = tmpl(bodies[k]);
    const double d = bodies[k].diameter, rb = t.bounding_radius * d;
    const Mat3 R = bodies[k].orientation.toRotationMatrix();
    bool placed = false;
    while (!placed) {
      for (int attempt = 0; attempt < 60 && !placed; ++attempt) {
        const Vec3 p(rb + u01(rng) * std::max(0.0, lx - 2 * rb), rb + u01(rng) * std::max(0.0, ly - 2 * rb),
                     z_lo + rb + u01(rng) * 2.0 * rb_max);
        world.clear();
        bool ok = true;
        for (const auto& m : t.members) {
          const Vec3 c = p + R * (m.offset * d);
          const double r = m.radius * d;
          world.push_back(c);
          if (c.z() < r) ok = false;
          int ix, iy, iz;
          index(c, ix, iy, iz);
          for (int dz = -1; dz <= 1 && ok; ++dz)
            for (int dy = -1; dy <= 1 && ok; ++dy)
              for (int dx = -1; dx <= 1 && ok; ++dx) {
                const int jx = ix + dx, jy = iy + dy, jz = iz + dz;
                if (jx < 0 || jy < 0 || jz < 0 || jx >= nx || jy >= ny) continue;
                const std::size_t g = (static_cast<std::size_t>(jz) * ny + jy) * nx + jx;
                if (g >= grid.size()) continue;
                for (const Placed& o : grid[g])
                  if ((o.c - c).squaredNorm() < gap * gap * (r + o.r) * (r + o.r)) {
                    ok = false;
                    break;
                  }
              }
          if (!ok) break;
        }
        if (!ok) continue;
        bodies[k].position = p;
        for (std::size_t m = 0; m < t.members.size(); ++m) {
          int ix, iy, iz;
          index(world[m], ix, iy, iz);
          const std::size_t g = (static_cast<std::size_t>(iz) * ny + iy) * nx + ix;
          if (g >= grid.size()) grid.resize(g + 1 + static_cast<std::size_t>(nx) * ny);
          grid[g].push_back({world[m], t.members[m].radius * d});
        }
        placed = true;
      }
      if (!placed) z_lo += 0.1 * rb_max;
    }
  }
}

void load_into(System& sys, const std::vector<BodyState>& bodies, double lx, double ly) {
  for (const auto& b : bodies)
    sys.add_body(clump_template(static_cast<ParticleShape>(b.shape)), b.diameter, b.position, b.orientation,
                 b.velocity, b.omega);
  Walls& w = sys.walls();
  w.x_max = lx;
  w.y_max = ly;
  w.floor = true;
  w.sides = true;
}

std::vector<BodyState> extract_bodies(const System& sys) {
  std::vector<BodyState> out(sys.n_bodies());
  for (std::size_t b = 0; b < sys.n_bodies(); ++b) {
    out[b].shape = sys.body_shape(b);
    out[b].diameter = sys.body_diameter(b);
    out[b].position = sys.body_position(b);
    out[b].orientation = sys.body_orientation(b);
    out[b].velocity = sys.body_velocity(b);
    out[b].omega = sys.body_omega(b);
  }
  return out;
}

namespace {
double mean_diameter(const System& sys) {
  double s = 0.0;
  for (std::size_t b = 0; b < sys.n_bodies(); ++b) s += sys.body_diameter(b);
  return sys.n_bodies() ? s / sys.n_bodies() : 0.0;
}
double max_diameter(const System& sys) {
  double s = 0.0;
  for (std::size_t b = 0; b < sys.n_bodies(); ++b) s = std::max(s, sys.body_diameter(b));
  return s;
}
}  // namespace

double measure_free_surface(const System& sys, double lx, double ly) {
  const double dm = mean_diameter(sys), dmax = max_diameter(sys);
  const double margin = std::min(2.0 * dmax, 0.25 * std::min(lx, ly));
  const double w = 2.0 * dm;
  const int nx = std::max(1, static_cast<int>((lx - 2 * margin) / w)), ny = std::max(1, static_cast<int>((ly - 2 * margin) / w));
  std::vector<double> top(static_cast<std::size_t>(nx) * ny, -1e300);
  const double cx = (lx - 2 * margin) / nx, cy = (ly - 2 * margin) / ny;
  for (std::size_t s = 0; s < sys.n_spheres(); ++s) {
    const Vec3 p = sys.sphere_position(s);
    const int ix = static_cast<int>(std::floor((p.x() - margin) / cx)), iy = static_cast<int>(std::floor((p.y() - margin) / cy));
    if (ix < 0 || iy < 0 || ix >= nx || iy >= ny) continue;
    double& t = top[static_cast<std::size_t>(iy) * nx + ix];
    t = std::max(t, p.z() + sys.sphere_radius(s));
  }
  double sum = 0.0;
  int n = 0;
  for (double t : top)
    if (t > -1e299) {
      sum += t;
      ++n;
    }
  return n ? sum / n : 0.0;
}

double measure_packing_fraction(const System& sys, double lx, double ly, double surface_z) {
  // Core region: 2 mean diameters from the side walls, the floor and the free surface. Each body counts with
  // its mass times the share of its volume inside the core: 1 when its member spheres' bounding box lies inside,
  // 0 when outside, and for a body cut by the core's boundary the share by point sampling of its members' union
  // (16 points per body diameter). Interior bodies are counted exactly, so a lattice whose cells tile the core
  // gives its exact solid fraction (tests/dem/test_bulk.cpp).
  const double dm = mean_diameter(sys);
  const double m = 2.0 * dm;
  const Vec3 lo(m, m, m), hi(lx - m, ly - m, surface_z - m);
  if (!(hi.x() > lo.x() && hi.y() > lo.y() && hi.z() > lo.z())) return 0.0;
  const double rho = sys.options().particle.density_kg_m3;
  double mass_in = 0.0;
  const std::size_t ns = sys.n_spheres();
  for (std::size_t s0 = 0; s0 < ns;) {
    const std::size_t b = sys.sphere_body(s0);
    std::size_t s1 = s0;
    Vec3 bmin = Vec3::Constant(1e300), bmax = Vec3::Constant(-1e300);
    while (s1 < ns && sys.sphere_body(s1) == b) {
      const Vec3 p = sys.sphere_position(s1);
      const double r = sys.sphere_radius(s1);
      bmin = bmin.cwiseMin(p - Vec3::Constant(r));
      bmax = bmax.cwiseMax(p + Vec3::Constant(r));
      ++s1;
    }
    const double mass = sys.body_mass(b);
    if ((bmin.array() >= lo.array()).all() && (bmax.array() <= hi.array()).all()) {
      mass_in += mass;
    } else if ((bmax.array() > lo.array()).all() && (bmin.array() < hi.array()).all()) {
      // Sample points on a grid anchored at the core's corner, so that the core's faces fall between points:
      // the in/out test is then exact and only the sphere surfaces are discretised (in both counts alike).
      const double h = sys.body_diameter(b) / 16.0;
      int i0[3], i1[3];
      for (int a = 0; a < 3; ++a) {
        i0[a] = static_cast<int>(std::floor((bmin[a] - lo[a]) / h));
        i1[a] = static_cast<int>(std::ceil((bmax[a] - lo[a]) / h));
      }
      std::size_t all = 0, in = 0;
      for (int k = i0[2]; k < i1[2]; ++k)
        for (int j = i0[1]; j < i1[1]; ++j)
          for (int i = i0[0]; i < i1[0]; ++i) {
            const Vec3 q = lo + h * Vec3(i + 0.5, j + 0.5, k + 0.5);
            bool inside = false;
            for (std::size_t t = s0; t < s1 && !inside; ++t) {
              const double r = sys.sphere_radius(t);
              inside = (q - sys.sphere_position(t)).squaredNorm() <= r * r;
            }
            if (!inside) continue;
            ++all;
            if ((q.array() >= lo.array()).all() && (q.array() <= hi.array()).all()) ++in;
          }
      if (all > 0) mass_in += mass * static_cast<double>(in) / static_cast<double>(all);
    }
    s0 = s1;
  }
  const Vec3 e = hi - lo;
  return mass_in / (rho * e.x() * e.y() * e.z());
}

double measure_bulk_density(const System& sys, double lx, double ly, double surface_z) {
  return sys.options().particle.density_kg_m3 * measure_packing_fraction(sys, lx, ly, surface_z);
}

double settle_measure(const System& sys) {
  const std::size_t n = sys.n_bodies();
  if (n == 0) return 0.0;
  double mass = 0.0;
  for (std::size_t b = 0; b < n; ++b) mass += sys.body_mass(b);
  const double g = std::max(sys.options().gravity, 1e-12);
  return (sys.kinetic_energy() / n) / ((mass / n) * g * mean_diameter(sys));
}

std::size_t settle(System& sys, const BedOptions& o, const ProgressFn& progress, double p0, double p1) {
  const std::size_t start = sys.steps();
  const double t0 = sys.time();
  for (;;) {
    sys.run(100);
    const double t = sys.time() - t0;
    if (progress) progress(p0 + (p1 - p0) * std::min(1.0, t / std::max(o.min_settle_time_s * 3.0, 1e-9)), "settle");
    if (t >= o.min_settle_time_s && settle_measure(sys) < o.settle_ke_fraction) break;
    if (t > o.max_settle_time_s) {
      std::ostringstream m;
      m << "bed did not settle within bed.max_settle_time_s = " << o.max_settle_time_s
        << " s (kinetic energy measure " << settle_measure(sys) << " > " << o.settle_ke_fraction << ")";
      throw SolverError(m.str());
    }
  }
  return sys.steps() - start;
}

PreparedBed prepare_bed(const Scenario& given, const ProgressFn& progress) {
  std::string err;
  if (!given.IsValid(&err)) throw InputError("scenario: " + err);
  // The physics the bed is prepared with: the scenario's, with the preparation's own rolling friction if given.
  Scenario s = given;
  if (!std::isnan(s.bed.preparation_rolling_friction))
    s.sand.particle_particle.rolling_friction = s.bed.preparation_rolling_friction;
  const double dt = choose_time_step(s);
  System sys(system_options(s, dt, resolve_threads(s.numerics.threads)));
  std::vector<BodyState> bodies = sample_bodies(s, s.bed.seed);
  place_bodies(bodies, s.bed.box_x_m, s.bed.box_y_m, s.bed.seed);
  load_into(sys, bodies, s.bed.box_x_m, s.bed.box_y_m);
  sys.sort_spatially();
  const double pmid = s.bed.compacted ? 0.5 : 1.0;
  settle(sys, s.bed, progress, 0.0, pmid);
  if (s.bed.compacted) {
    const double lx = s.bed.box_x_m, ly = s.bed.box_y_m;
    double dmax = 0.0;
    for (std::size_t b = 0; b < sys.n_bodies(); ++b) dmax = std::max(dmax, sys.body_diameter(b));
    double top = 0.0;
    for (std::size_t k = 0; k < sys.n_spheres(); ++k) top = std::max(top, sys.sphere_position(k).z() + sys.sphere_radius(k));
    Walls& w = sys.walls();
    w.plate = true;
    w.plate_z = top + 0.5 * dmax;
    w.plate_vz = -s.bed.compaction_speed_m_per_s;
    const double area = lx * ly;
    const double t_limit = sys.time() + 2.0 * top / s.bed.compaction_speed_m_per_s + 0.1;
    // Press until the mean pressure is reached.
    while (sys.plate_force_z() / area < s.bed.compaction_pressure_Pa) {
      sys.step();
      if (sys.time() > t_limit) throw SolverError("compaction plate did not reach bed.compaction_pressure_Pa");
    }
    // Hold 20 ms, then lift the plate off at the same speed.
    w.plate_vz = 0.0;
    sys.run(static_cast<std::size_t>(0.02 / dt) + 1);
    if (progress) progress(0.7, "compact");
    w.plate_vz = s.bed.compaction_speed_m_per_s;
    while (sys.plate_force_z() > 0.0 || w.plate_z < top) {
      sys.step();
      if (w.plate_z > top + dmax) break;
    }
    w.plate = false;
    settle(sys, s.bed, progress, 0.7, 1.0);
  }
  PreparedBed bed;
  for (auto& b : (bed.bodies = extract_bodies(sys))) {
    b.velocity.setZero();
    b.omega.setZero();
  }
  bed.box_x_m = s.bed.box_x_m;
  bed.box_y_m = s.bed.box_y_m;
  bed.free_surface_z_m = measure_free_surface(sys, bed.box_x_m, bed.box_y_m);
  bed.packing_fraction = measure_packing_fraction(sys, bed.box_x_m, bed.box_y_m, bed.free_surface_z_m);
  bed.compacted = s.bed.compacted;
  bed.sand = s.sand.name;
  bed.shape_mix = std::string(to_string(s.shape));
  bed.size_scale = s.sand.size_scale;
  bed.seed = s.bed.seed;
  bed.steps = sys.steps();
  return bed;
}

// ---- bed files ----------------------------------------------------------------------------------------------
namespace {
constexpr char kMagic[8] = {'T', 'F', 'D', 'E', 'M', 'B', 'D', '1'};

template <typename T>
void put(std::string& out, const T& v) {
  out.append(reinterpret_cast<const char*>(&v), sizeof(T));
}
template <typename T>
T get(const std::string& in, std::size_t& pos, const std::string& path) {
  if (pos + sizeof(T) > in.size()) throw InputError(path + ": truncated bed file");
  T v;
  std::memcpy(&v, in.data() + pos, sizeof(T));
  pos += sizeof(T);
  return v;
}
}  // namespace

void save_bed(const std::string& path, const PreparedBed& bed, BedFileFormat format) {
  if (format == BedFileFormat::kJson) {
    nlohmann::json j;
    j["format"] = "terrafit-dem-bed";
    j["version"] = 1;
    j["box_x_m"] = bed.box_x_m;
    j["box_y_m"] = bed.box_y_m;
    j["free_surface_z_m"] = bed.free_surface_z_m;
    j["packing_fraction"] = bed.packing_fraction;
    j["compacted"] = bed.compacted;
    j["sand"] = bed.sand;
    j["shape_mix"] = bed.shape_mix;
    j["size_scale"] = bed.size_scale;
    j["seed"] = bed.seed;
    j["steps"] = bed.steps;
    nlohmann::json arr = nlohmann::json::array();
    for (const auto& b : bed.bodies)
      arr.push_back({b.shape, b.diameter, b.position.x(), b.position.y(), b.position.z(), b.orientation.w(),
                     b.orientation.x(), b.orientation.y(), b.orientation.z()});
    j["bodies"] = arr;
    j["bodies_columns"] = {"shape", "diameter_m", "x_m", "y_m", "z_m", "qw", "qx", "qy", "qz"};
    io::write_file_atomic(path, j.dump() + "\n");
    return;
  }
  std::string out(kMagic, 8);
  put(out, static_cast<uint64_t>(bed.bodies.size()));
  for (double v : {bed.box_x_m, bed.box_y_m, bed.free_surface_z_m, bed.packing_fraction, bed.size_scale}) put(out, v);
  put(out, static_cast<uint64_t>(bed.seed));
  put(out, static_cast<uint64_t>(bed.steps));
  put(out, static_cast<uint8_t>(bed.compacted));
  for (const std::string* str : {&bed.sand, &bed.shape_mix}) {
    put(out, static_cast<uint32_t>(str->size()));
    out += *str;
  }
  for (const auto& b : bed.bodies) {
    put(out, static_cast<int32_t>(b.shape));
    for (double v : {b.diameter, b.position.x(), b.position.y(), b.position.z(), b.orientation.w(), b.orientation.x(),
                     b.orientation.y(), b.orientation.z()})
      put(out, v);
  }
  io::write_file_atomic(path, out);
}

PreparedBed load_bed(const std::string& path) {
  const std::string in = io::read_file(path);
  PreparedBed bed;
  auto check_body = [&](const BodyState& b, std::size_t k) {
    if (b.shape < 0 || b.shape > 2 || !(b.diameter > 0.0) || !b.position.allFinite())
      throw InputError(path + ": body " + std::to_string(k) + " is not valid (shape 0-2, diameter > 0)");
  };
  if (in.size() >= 8 && std::memcmp(in.data(), kMagic, 8) == 0) {
    std::size_t pos = 8;
    const uint64_t n = get<uint64_t>(in, pos, path);
    bed.box_x_m = get<double>(in, pos, path);
    bed.box_y_m = get<double>(in, pos, path);
    bed.free_surface_z_m = get<double>(in, pos, path);
    bed.packing_fraction = get<double>(in, pos, path);
    bed.size_scale = get<double>(in, pos, path);
    bed.seed = get<uint64_t>(in, pos, path);
    bed.steps = get<uint64_t>(in, pos, path);
    bed.compacted = get<uint8_t>(in, pos, path) != 0;
    for (std::string* str : {&bed.sand, &bed.shape_mix}) {
      const uint32_t len = get<uint32_t>(in, pos, path);
      if (pos + len > in.size()) throw InputError(path + ": truncated bed file");
      *str = in.substr(pos, len);
      pos += len;
    }
    if (n > (in.size() - pos) / (4 + 8 * 8)) throw InputError(path + ": truncated bed file");
    bed.bodies.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
      BodyState& b = bed.bodies[k];
      b.shape = get<int32_t>(in, pos, path);
      double v[8];
      for (double& x : v) x = get<double>(in, pos, path);
      b.diameter = v[0];
      b.position = Vec3(v[1], v[2], v[3]);
      b.orientation = Quat(v[4], v[5], v[6], v[7]).normalized();
      check_body(b, k);
    }
  } else {
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(in);
      if (j.value("format", "") != "terrafit-dem-bed") throw InputError(path + ": not a terrafit DEM bed file");
      bed.box_x_m = j.at("box_x_m").get<double>();
      bed.box_y_m = j.at("box_y_m").get<double>();
      bed.free_surface_z_m = j.at("free_surface_z_m").get<double>();
      bed.packing_fraction = j.at("packing_fraction").get<double>();
      bed.compacted = j.at("compacted").get<bool>();
      bed.sand = j.at("sand").get<std::string>();
      bed.shape_mix = j.at("shape_mix").get<std::string>();
      bed.size_scale = j.at("size_scale").get<double>();
      bed.seed = j.at("seed").get<uint64_t>();
      bed.steps = j.at("steps").get<std::size_t>();
      std::size_t k = 0;
      for (const auto& r : j.at("bodies")) {
        BodyState b;
        b.shape = r.at(0).get<int>();
        b.diameter = r.at(1).get<double>();
        b.position = Vec3(r.at(2).get<double>(), r.at(3).get<double>(), r.at(4).get<double>());
        b.orientation = Quat(r.at(5).get<double>(), r.at(6).get<double>(), r.at(7).get<double>(), r.at(8).get<double>())
                            .normalized();
        check_body(b, k++);
        bed.bodies.push_back(b);
      }
    } catch (const nlohmann::json::exception& e) {
      throw InputError(path + ": not a valid terrafit DEM bed file: " + e.what());
    }
  }
  if (!(bed.box_x_m > 0.0 && bed.box_y_m > 0.0) || bed.bodies.empty())
    throw InputError(path + ": bed file has no bodies or no box");
  return bed;
}

// ---- VTK --------------------------------------------------------------------------------------------------
void write_vtk_snapshot(const std::string& path, const System& sys) {
  std::ostringstream o;
  o << std::setprecision(7);
  const std::size_t n = sys.n_spheres();
  o << "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
    << "<PolyData>\n<FieldData>\n<DataArray type=\"Float64\" Name=\"TIME\" NumberOfTuples=\"1\" format=\"ascii\">"
    << sys.time() << "</DataArray>\n"
    << "<DataArray type=\"Float64\" Name=\"foot_origin_m\" NumberOfComponents=\"3\" NumberOfTuples=\"1\" format=\"ascii\">"
    << sys.walls().foot_origin.x() << " " << sys.walls().foot_origin.y() << " " << sys.walls().foot_origin.z()
    << "</DataArray>\n</FieldData>\n"
    << "<Piece NumberOfPoints=\"" << n << "\" NumberOfVerts=\"" << n << "\">\n<Points>\n"
    << "<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (std::size_t s = 0; s < n; ++s) {
    const Vec3 p = sys.sphere_position(s);
    o << p.x() << " " << p.y() << " " << p.z() << "\n";
  }
  o << "</DataArray>\n</Points>\n<PointData Scalars=\"radius\" Vectors=\"velocity\">\n"
    << "<DataArray type=\"Float64\" Name=\"radius\" format=\"ascii\">\n";
  for (std::size_t s = 0; s < n; ++s) o << sys.sphere_radius(s) << "\n";
  o << "</DataArray>\n<DataArray type=\"Float64\" Name=\"velocity\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (std::size_t s = 0; s < n; ++s) {
    const std::size_t b = sys.sphere_body(s);
    const Vec3 v = sys.body_velocity(b) + sys.body_omega(b).cross(sys.sphere_position(s) - sys.body_position(b));
    o << v.x() << " " << v.y() << " " << v.z() << "\n";
  }
  o << "</DataArray>\n<DataArray type=\"Int32\" Name=\"body\" format=\"ascii\">\n";
  for (std::size_t s = 0; s < n; ++s) o << sys.sphere_body(s) << "\n";
  o << "</DataArray>\n<DataArray type=\"Int32\" Name=\"shape\" format=\"ascii\">\n";
  for (std::size_t s = 0; s < n; ++s) o << sys.body_shape(sys.sphere_body(s)) << "\n";
  o << "</DataArray>\n</PointData>\n<Verts>\n<DataArray type=\"Int32\" Name=\"connectivity\" format=\"ascii\">\n";
  for (std::size_t s = 0; s < n; ++s) o << s << "\n";
  o << "</DataArray>\n<DataArray type=\"Int32\" Name=\"offsets\" format=\"ascii\">\n";
  for (std::size_t s = 0; s < n; ++s) o << s + 1 << "\n";
  o << "</DataArray>\n</Verts>\n</Piece>\n</PolyData>\n</VTKFile>\n";
  io::write_file_atomic(path, o.str());
}

}  // namespace terrafit::dem
