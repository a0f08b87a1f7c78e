// Particle system: storage, velocity-Verlet integration, neighbour list, contact force loop.
#include "terrafit/dem/system.h"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>

#include "terrafit/error.h"

namespace terrafit::dem {

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr std::size_t kParallelMin = 5000;  // spheres; below, barriers cost more than threads save

inline Mat3 rotation(double w, double x, double y, double z) {
  return Quat(w, x, y, z).toRotationMatrix();
}

// Hertz effective radius of a sphere (radius r) on a foot feature with convex curvature radius rc
// (+inf flat, 0 edge treated as flat, < 0 cylindrical of radius |rc|).
inline double foot_r_eff(double r, double rc) {
  if (!(rc != 0.0) || std::isinf(rc)) return r;
  if (rc > 0.0) return r * rc / (r + rc);
  const double rp = r * (-rc) / (r - rc);  // across the axis
  return std::sqrt(rp * r);                // along the axis the surface is straight
}

// SJKR: squared radius a^2 [m^2] of the curve where a sphere (radius r, overlap delta) meets a foot feature of
// curvature radius rc (as foot_r_eff). Flat faces and edges: the plane circle 2 r delta - delta^2. Spherical
// cap (rc > 0): the circle where the two spheres' surfaces intersect, centres r + rc - delta apart. Cylinder
// (rc < 0): the intersection curve is an ellipse to leading order in delta, with half-axes a_1 (across the axis:
// the circle-circle chord of radii r and |rc|) and a_2 (along it: the plane chord); pi a^2 = pi a_1 a_2.
inline double foot_radius_sq(double r, double rc, double delta) {
  if (!(rc != 0.0) || std::isinf(rc)) return plane_radius_sq(r, delta);
  const double rcc = std::abs(rc), d = r + rcc - delta;
  const double across = lens_radius_sq(r, rcc, d * d);
  if (rc > 0.0) return across;
  return std::sqrt(across * plane_radius_sq(r, delta));
}
}  // namespace

System::System(SystemOptions options) : opt_(std::move(options)) {
  pc_pp_ = make_pair_constants(opt_.particle, opt_.particle, opt_.pp);
  pc_pf_ = make_pair_constants(opt_.particle, opt_.foot_material, opt_.pf);
  pc_pw_ = make_pair_constants(opt_.particle, opt_.wall_material, opt_.pw);
  if (opt_.threads < 1) opt_.threads = 1;
  active_threads_ = opt_.threads;
}

std::size_t System::add_body(const ClumpTemplate& t, double d, const Vec3& pos, const Quat& orient,
                             const Vec3& vel, const Vec3& omega) {
  const std::size_t b = mass_.size();
  const double rho = opt_.particle.density_kg_m3;
  const double m = rho * kPi / 6.0 * d * d * d;
  const Vec3 inertia = t.principal_inertia * rho * std::pow(d, 5);
  const Quat q = orient.normalized();
  bx_.push_back(pos.x()); by_.push_back(pos.y()); bz_.push_back(pos.z());
  bvx_.push_back(vel.x()); bvy_.push_back(vel.y()); bvz_.push_back(vel.z());
  bwx_.push_back(omega.x()); bwy_.push_back(omega.y()); bwz_.push_back(omega.z());
  // L = R I R^T w
  const Mat3 R = q.toRotationMatrix();
  const Vec3 L = R * inertia.asDiagonal() * R.transpose() * omega;
  blx_.push_back(L.x()); bly_.push_back(L.y()); blz_.push_back(L.z());
  qw_.push_back(q.w()); qx_.push_back(q.x()); qy_.push_back(q.y()); qz_.push_back(q.z());
  for (auto* v : {&bfx_, &bfy_, &bfz_, &btx_, &bty_, &btz_}) v->push_back(0.0);
  mass_.push_back(m);
  inv_mass_.push_back(1.0 / m);
  ixx_.push_back(inertia.x()); iyy_.push_back(inertia.y()); izz_.push_back(inertia.z());
  inv_i_min_.push_back(1.0 / inertia.minCoeff());
  const bool iso = inertia.x() == inertia.y() && inertia.y() == inertia.z();
  const bool centred = t.members.size() == 1 && t.members[0].offset.isZero(0.0);
  bflags_.push_back(static_cast<uint8_t>((iso ? kIsotropic : 0) | (iso && centred ? kCentredSphere : 0)));
  bdiam_.push_back(d);
  shape_.push_back(static_cast<int>(t.shape));
  bfirst_.push_back(static_cast<uint32_t>(sr_.size()));
  bcount_.push_back(static_cast<uint32_t>(t.members.size()));
  for (const auto& mem : t.members) {
    const Vec3 o = mem.offset * d;
    const Vec3 w = pos + R * o;
    sx_.push_back(w.x()); sy_.push_back(w.y()); sz_.push_back(w.z());
    sox_.push_back(o.x()); soy_.push_back(o.y()); soz_.push_back(o.z());
    const double r = mem.radius * d;
    sr_.push_back(r);
    r_max_ = std::max(r_max_, r);
    r_min_ = std::min(r_min_, r);
    sbody_.push_back(static_cast<uint32_t>(b));
    for (int k = 0; k < 3 * kWallSlots; ++k) wall_hist_.push_back(0.0);
    wall_touch_.push_back(0);
  }
  list_valid_ = false;
  forces_valid_ = false;
  return b;
}

std::size_t System::add_sphere(double radius, const Vec3& position, const Vec3& velocity, const Vec3& omega) {
  static const ClumpTemplate sphere = make_clump_template(ParticleShape::kSphere);
  return add_body(sphere, 2.0 * radius, position, Quat::Identity(), velocity, omega);
}

void System::set_body_velocity(std::size_t b, const Vec3& v) {
  bvx_[b] = v.x(); bvy_[b] = v.y(); bvz_[b] = v.z();
}
void System::set_body_omega(std::size_t b, const Vec3& w) {
  const Mat3 R = rotation(qw_[b], qx_[b], qy_[b], qz_[b]);
  const Vec3 L = R * Vec3(ixx_[b], iyy_[b], izz_[b]).asDiagonal() * R.transpose() * w;
  blx_[b] = L.x(); bly_[b] = L.y(); blz_[b] = L.z();
  bwx_[b] = w.x(); bwy_[b] = w.y(); bwz_[b] = w.z();
}

void System::place_spheres(std::size_t b) {
  const uint32_t f = bfirst_[b], c = bcount_[b];
  if (c == 1 && sox_[f] == 0.0 && soy_[f] == 0.0 && soz_[f] == 0.0) {
    sx_[f] = bx_[b]; sy_[f] = by_[b]; sz_[f] = bz_[b];
    return;
  }
  const Mat3 R = rotation(qw_[b], qx_[b], qy_[b], qz_[b]);
  for (uint32_t s = f; s < f + c; ++s) {
    const Vec3 w = R * Vec3(sox_[s], soy_[s], soz_[s]);
    sx_[s] = bx_[b] + w.x(); sy_[s] = by_[b] + w.y(); sz_[s] = bz_[b] + w.z();
  }
}

void System::update_sphere_positions() {
  const std::ptrdiff_t nb = static_cast<std::ptrdiff_t>(n_bodies());
  for (std::ptrdiff_t b = 0; b < nb; ++b) place_spheres(static_cast<std::size_t>(b));
}

// Half kick of body b by h = dt/2: v += h F/m, then for an isotropic body (I_xx = I_yy = I_zz, all single
// spheres) w += h T/I (w = L/I in any orientation, so L is not kept; see kinetic_energy), else L += h T,
// w = R I^-1 R^T L. Inline: the isotropic case is the step's hot path.
#if defined(__GNUC__)
__attribute__((always_inline))
#endif
inline void System::kick_body(std::size_t b, double h) {
  const double im = h * inv_mass_[b];
  bvx_[b] += im * bfx_[b]; bvy_[b] += im * bfy_[b]; bvz_[b] += im * bfz_[b];
  if (bflags_[b] & kIsotropic) {
    const double ii = h * inv_i_min_[b];
    bwx_[b] += ii * btx_[b]; bwy_[b] += ii * bty_[b]; bwz_[b] += ii * btz_[b];
  } else {
    kick_rotation_anisotropic(b, h);
  }
}

void System::kick_rotation_anisotropic(std::size_t b, double h) {
  blx_[b] += h * btx_[b]; bly_[b] += h * bty_[b]; blz_[b] += h * btz_[b];
  const Mat3 R = rotation(qw_[b], qx_[b], qy_[b], qz_[b]);
  const Vec3 w = R * (R.transpose() * Vec3(blx_[b], bly_[b], blz_[b])).cwiseQuotient(
                         Vec3(ixx_[b], iyy_[b], izz_[b]));
  bwx_[b] = w.x(); bwy_[b] = w.y(); bwz_[b] = w.z();
}

// Drift of body b: x += v dt and the torque-free rotation over dt.
//  * Isotropic bodies (I_xx = I_yy = I_zz): w is constant, q <- exact rotation by w dt.
//  * Other clumps: the symmetric splitting of the free rigid body H = sum_k Lb_k^2 / (2 I_k) (Lb = body-frame
//    angular momentum) into rotations about the body axes, 3(dt/2) 2(dt/2) 1(dt) 2(dt/2) 3(dt/2) (Dullweber,
//    Leimkuhler & McLachlan, J. Chem. Phys. 107 (1997) 5840; the NO_SQUISH scheme of Miller et al., J. Chem.
//    Phys. 116 (2002) 8649, that LAMMPS fix rigid/nve uses, in quaternion form). Sub-step k turns the body about
//    its own axis k by phi_k and Lb the opposite way, so the world L is untouched; it is symplectic and
//    time-reversible, so the energy error stays bounded (O(dt^2)) instead of drifting as a rotation by the
//    start-of-step w does (0.4 % in 1e5 steps, test Clump.AsymmetricClumpInFreeRotation...). phi_k is the
//    rational (Cayley) angle 2 atan(theta_k / 2), theta_k = Lb_k h / I_k: still the exact flow of a function of
//    Lb_k alone (hence symplectic), without trigonometric calls; the angle differs by theta^3 / 12 (~1e-10 rad
//    per sub-step at the bed's theta ~ 1e-3).
void System::drift_body(std::size_t b, double dt) {
  bx_[b] += dt * bvx_[b]; by_[b] += dt * bvy_[b]; bz_[b] += dt * bvz_[b];
  // A single centred sphere's orientation does not enter any contact: it is not integrated.
  if (bflags_[b] & kCentredSphere) return;
  if (bflags_[b] & kIsotropic) {
    const double wx = bwx_[b], wy = bwy_[b], wz = bwz_[b];
    const double wn = std::sqrt(wx * wx + wy * wy + wz * wz);
    if (!(wn > 0.0)) return;
    const double ang = wn * dt;
    const double s = std::sin(0.5 * ang) / wn, c = std::cos(0.5 * ang);
    Quat q = Quat(c, s * wx, s * wy, s * wz) * Quat(qw_[b], qx_[b], qy_[b], qz_[b]);
    q.normalize();
    qw_[b] = q.w(); qx_[b] = q.x(); qy_[b] = q.y(); qz_[b] = q.z();
    return;
  }
  Quat q(qw_[b], qx_[b], qy_[b], qz_[b]);
  const Vec3 L(blx_[b], bly_[b], blz_[b]);
  Vec3 lb = q.toRotationMatrix().transpose() * L;
  const double inertia[3] = {ixx_[b], iyy_[b], izz_[b]};
  auto turn = [&](int k, double h) {
    const double tau = 0.5 * h * lb[k] / inertia[k];  // tan(phi_k / 2)
    Vec3 axis = Vec3::Zero();
    axis[k] = tau;
    q = q * Quat(1.0, axis.x(), axis.y(), axis.z());  // unnormalised (norm sqrt(1 + tau^2)); normalised below
    const double inv = 1.0 / (1.0 + tau * tau), c = (1.0 - tau * tau) * inv, s = 2.0 * tau * inv;
    const int i = (k + 1) % 3, j = (k + 2) % 3;
    const double li = lb[i], lj = lb[j];
    lb[i] = c * li + s * lj;  // Lb turns by -phi_k about axis k
    lb[j] = -s * li + c * lj;
  };
  const double h = 0.5 * dt;
  turn(2, h); turn(1, h); turn(0, dt); turn(1, h); turn(2, h);
  q.normalize();
  qw_[b] = q.w(); qx_[b] = q.x(); qy_[b] = q.y(); qz_[b] = q.z();
  // Angular velocity from the (unchanged) world angular momentum at the new orientation.
  const Mat3 R = q.toRotationMatrix();
  const Vec3 w = R * (R.transpose() * L).cwiseQuotient(Vec3(inertia[0], inertia[1], inertia[2]));
  bwx_[b] = w.x(); bwy_[b] = w.y(); bwz_[b] = w.z();
}

// First half of a velocity-Verlet step, fused into one parallel loop over bodies (each body's work is
// independent): half kick, drift, sphere placement, and the skin test of its spheres. Returns whether any
// sphere moved more than half the skin since the last neighbour rebuild.
bool System::advance_positions() {
  const double h = 0.5 * opt_.dt, dt = opt_.dt;
  const double lim = 0.25 * opt_.skin * opt_.skin;
  const std::ptrdiff_t nb = static_cast<std::ptrdiff_t>(n_bodies());
  const int nt = n_spheres() >= kParallelMin ? active_threads_ : 1;
  int moved = 0;
#pragma omp parallel for schedule(static) num_threads(nt) reduction(| : moved) if (nt > 1)
  for (std::ptrdiff_t bb = 0; bb < nb; ++bb) {
    const std::size_t b = static_cast<std::size_t>(bb);
    kick_body(b, h);
    if (bflags_[b] & kCentredSphere) {  // the common case, inline: move; the sphere is the body
      bx_[b] += dt * bvx_[b]; by_[b] += dt * bvy_[b]; bz_[b] += dt * bvz_[b];
      const uint32_t s = bfirst_[b];
      sx_[s] = bx_[b]; sy_[s] = by_[b]; sz_[s] = bz_[b];
    } else {
      drift_body(b, dt);
      place_spheres(b);
    }
    for (uint32_t s = bfirst_[b]; s < bfirst_[b] + bcount_[b]; ++s) {
      const double dx = sx_[s] - sx0_[s], dy = sy_[s] - sy0_[s], dz = sz_[s] - sz0_[s];
      if (dx * dx + dy * dy + dz * dz > lim) moved = 1;
    }
  }
  walls_.plate_z += dt * walls_.plate_vz;
  walls_.x_max_bottom_z += dt * walls_.x_max_bottom_vz;
  walls_.foot_origin.z() += dt * walls_.foot_vz;
  return moved != 0;
}

void System::rebuild_neighbours() {
  ++rebuilds_;
  const std::size_t ns = n_spheres();
  std::vector<uint32_t> old_start = std::move(nl_start_), old_j = std::move(nl_j_);
  std::vector<double> old_hist = std::move(nl_hist_);
  // Spheres added since the last rebuild are appended (add_body), so the old indices still name the same
  // spheres: the histories of the old ones are carried over.
  const std::size_t old_ns = old_start.empty() ? 0 : old_start.size() - 1;
  const bool have_old = !old_start.empty() && old_ns <= ns;
  nl_start_.assign(ns + 1, 0);
  nl_j_.clear();
  nl_hist_.clear();
  sx0_ = sx_; sy0_ = sy_; sz0_ = sz_;
  list_valid_ = true;
  if (ns == 0) return;
  // Bins of side >= 2 r_max + skin: any pair within cutoff lies in adjacent bins.
  Vec3 lo(sx_[0], sy_[0], sz_[0]), hi = lo;
  for (std::size_t s = 1; s < ns; ++s) {
    lo = lo.cwiseMin(Vec3(sx_[s], sy_[s], sz_[s]));
    hi = hi.cwiseMax(Vec3(sx_[s], sy_[s], sz_[s]));
  }
  double bin = 2.0 * r_max_ + opt_.skin;
  const Vec3 ext = hi - lo;
  // Keep the bin count bounded (sparse, tall insertion columns).
  while ((std::floor(ext.x() / bin) + 1) * (std::floor(ext.y() / bin) + 1) * (std::floor(ext.z() / bin) + 1) >
         8.0 * static_cast<double>(ns) + 64.0)
    bin *= 1.26;
  const int nx = static_cast<int>(ext.x() / bin) + 1, ny = static_cast<int>(ext.y() / bin) + 1,
            nz = static_cast<int>(ext.z() / bin) + 1;
  const std::size_t nbins = static_cast<std::size_t>(nx) * ny * nz;
  std::vector<uint32_t> sbin(ns), bstart(nbins + 1, 0), items(ns);
  for (std::size_t s = 0; s < ns; ++s) {
    const int ix = std::min(nx - 1, static_cast<int>((sx_[s] - lo.x()) / bin));
    const int iy = std::min(ny - 1, static_cast<int>((sy_[s] - lo.y()) / bin));
    const int iz = std::min(nz - 1, static_cast<int>((sz_[s] - lo.z()) / bin));
    sbin[s] = static_cast<uint32_t>((static_cast<std::size_t>(iz) * ny + iy) * nx + ix);
    ++bstart[sbin[s] + 1];
  }
  for (std::size_t b = 0; b < nbins; ++b) bstart[b + 1] += bstart[b];
  {
    std::vector<uint32_t> fill(bstart.begin(), bstart.end() - 1);
    for (std::size_t s = 0; s < ns; ++s) items[fill[sbin[s]]++] = static_cast<uint32_t>(s);
  }
  const double skin = opt_.skin;
  auto visit = [&](std::size_t i, auto&& emit) {
    const uint32_t bi = sbin[i];
    const int ix = static_cast<int>(bi % nx), iy = static_cast<int>((bi / nx) % ny),
              iz = static_cast<int>(bi / (static_cast<std::size_t>(nx) * ny));
    const double xi = sx_[i], yi = sy_[i], zi = sz_[i], ri = sr_[i];
    const uint32_t body = sbody_[i];
    for (int dz = -1; dz <= 1; ++dz) {
      const int jz = iz + dz;
      if (jz < 0 || jz >= nz) continue;
      for (int dy = -1; dy <= 1; ++dy) {
        const int jy = iy + dy;
        if (jy < 0 || jy >= ny) continue;
        for (int dx = -1; dx <= 1; ++dx) {
          const int jx = ix + dx;
          if (jx < 0 || jx >= nx) continue;
          const std::size_t jb = (static_cast<std::size_t>(jz) * ny + jy) * nx + jx;
          for (uint32_t k = bstart[jb]; k < bstart[jb + 1]; ++k) {
            const uint32_t j = items[k];
            if (j <= i || sbody_[j] == body) continue;
            const double ddx = xi - sx_[j], ddy = yi - sy_[j], ddz = zi - sz_[j];
            const double cut = ri + sr_[j] + skin;
            if (ddx * ddx + ddy * ddy + ddz * ddz < cut * cut) emit(j);
          }
        }
      }
    }
  };
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(ns);
  std::vector<uint32_t> count(ns, 0);
#pragma omp parallel for schedule(static) num_threads(active_threads_) if (ns >= kParallelMin && active_threads_ > 1)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    uint32_t c = 0;
    visit(static_cast<std::size_t>(i), [&](uint32_t) { ++c; });
    count[i] = c;
  }
  for (std::size_t i = 0; i < ns; ++i) nl_start_[i + 1] = nl_start_[i] + count[i];
  nl_j_.resize(nl_start_[ns]);
  nl_hist_.assign(3 * static_cast<std::size_t>(nl_start_[ns]), 0.0);
#pragma omp parallel for schedule(static) num_threads(active_threads_) if (ns >= kParallelMin && active_threads_ > 1)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    uint32_t k = nl_start_[i];
    visit(static_cast<std::size_t>(i), [&](uint32_t j) { nl_j_[k++] = j; });
    std::sort(nl_j_.begin() + nl_start_[i], nl_j_.begin() + nl_start_[i + 1]);
    if (have_old && static_cast<std::size_t>(i) < old_ns) {
      // Carry the tangential history of pairs that stay in the list.
      uint32_t o = old_start[i];
      const uint32_t oe = old_start[i + 1];
      for (uint32_t p = nl_start_[i]; p < nl_start_[i + 1]; ++p) {
        while (o < oe && old_j[o] < nl_j_[p]) ++o;
        if (o < oe && old_j[o] == nl_j_[p]) {
          nl_hist_[3 * p] = old_hist[3 * o];
          nl_hist_[3 * p + 1] = old_hist[3 * o + 1];
          nl_hist_[3 * p + 2] = old_hist[3 * o + 2];
        }
      }
    }
  }
}

std::vector<std::pair<std::size_t, std::size_t>> System::neighbour_pairs() const {
  std::vector<std::pair<std::size_t, std::size_t>> out;
  for (std::size_t i = 0; i + 1 < nl_start_.size(); ++i)
    for (uint32_t p = nl_start_[i]; p < nl_start_[i + 1]; ++p) out.emplace_back(i, nl_j_[p]);
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<std::pair<std::size_t, std::size_t>> System::brute_force_pairs() const {
  std::vector<std::pair<std::size_t, std::size_t>> out;
  for (std::size_t i = 0; i < n_spheres(); ++i)
    for (std::size_t j = i + 1; j < n_spheres(); ++j) {
      if (sbody_[i] == sbody_[j]) continue;
      const double dx = sx_[i] - sx_[j], dy = sy_[i] - sy_[j], dz = sz_[i] - sz_[j];
      const double cut = sr_[i] + sr_[j] + opt_.skin;
      if (dx * dx + dy * dy + dz * dz < cut * cut) out.emplace_back(i, j);
    }
  return out;
}

void System::compute_forces(bool kick) {
  const std::size_t nb = n_bodies(), ns = n_spheres();
  // Small systems run serially: thread start-up and barriers would cost more than they save.
  const int nt = ns >= kParallelMin ? opt_.threads : 1;
  if (thread_acc_.size() != static_cast<std::size_t>(nt)) thread_acc_.assign(nt, {});
  const ContactModels& models = opt_.models;
  const double dt = opt_.dt;
  const Walls w = walls_;
  const double foot_hx = 0.5 * w.foot.extent_x_m(), foot_hy = 0.5 * w.foot.extent_y_m();
  const bool edem_rolling = models.rolling == RollingModel::kEdemCdt;
  // Per thread: foot force (3), plate force z (1), foot torque about the foot's reference point (3).
  constexpr int kParts = 7;
  // Per body in each thread's accumulator: force (3), torque (3), summed edem-cdt rolling magnitude (1).
  constexpr std::size_t kAcc = 7;
  std::vector<double> foot_parts(kParts * nt, 0.0);
  if (split_nt_ != nt || split_list_ != rebuilds_ || split_.size() != static_cast<std::size_t>(nt) + 1) {
    // Cost model, in units of one list pair that is not in contact (measured on the reference intrusion: with
    // list pairs alone as the cost the bottom thread, whose spheres carry the bed's weight and touch the floor,
    // took 30 % longer than the top one; with a contact costing 10 the two force loops agree within 2 %).
    // Contacts are counted at the rebuild; they change little until the next.
    constexpr std::size_t kPairCost = 1, kContactCost = 10, kSphereCost = 2;
    std::vector<std::size_t> cum(ns + 1, 0);
    for (std::size_t i = 0; i < ns; ++i) {
      std::size_t c = kSphereCost + kPairCost * (nl_start_[i + 1] - nl_start_[i]);
      if (nt > 1) {
        const double xi = sx_[i], yi = sy_[i], zi = sz_[i], ri = sr_[i];
        for (uint32_t p = nl_start_[i]; p < nl_start_[i + 1]; ++p) {
          const uint32_t j = nl_j_[p];
          const double dx = xi - sx_[j], dy = yi - sy_[j], dz = zi - sz_[j], rs = ri + sr_[j];
          if (dx * dx + dy * dy + dz * dz < rs * rs) c += kContactCost;
        }
        if (w.floor && zi < ri) c += kContactCost;
        if (w.sides && (xi < ri || yi < ri || w.x_max - xi < ri || w.y_max - yi < ri)) c += kContactCost;
      }
      cum[i + 1] = cum[i] + c;
    }
    split_.assign(static_cast<std::size_t>(nt) + 1, ns);
    split_[0] = 0;
    std::size_t i = 0;
    for (int t = 1; t < nt; ++t) {
      const std::size_t target = cum[ns] * static_cast<std::size_t>(t) / static_cast<std::size_t>(nt);
      while (i < ns && cum[i] < target) ++i;
      split_[t] = i;
    }
    // Bodies each thread's accumulator can receive (spheres are ordered by body and a partner j > i): the
    // reduction reads thread k's accumulator only inside [acc_lo_[k], acc_hi_[k]].
    acc_lo_.assign(static_cast<std::size_t>(nt), 0);
    acc_hi_.assign(static_cast<std::size_t>(nt), 0);
    for (int t = 0; t < nt; ++t) {
      std::size_t lo = nb, hi = 0;
      for (std::size_t i = split_[t]; i < split_[t + 1]; ++i) {
        lo = std::min<std::size_t>(lo, sbody_[i]);
        hi = std::max<std::size_t>(hi, sbody_[i]);
        if (nl_start_[i + 1] > nl_start_[i])  // each sphere's partners are sorted: the last is the largest
          hi = std::max<std::size_t>(hi, sbody_[nl_j_[nl_start_[i + 1] - 1]]);
      }
      acc_lo_[t] = lo;
      acc_hi_[t] = hi;
    }
    split_nt_ = nt;
    split_list_ = rebuilds_;
  }

  // The work is cut into nt chunks fixed by the requested thread count (each with its own accumulator and
  // foot partials, summed in chunk order), and the na threads running now take chunks t = r, r + na, ...:
  // the sums, hence the trajectory, do not depend on how many threads run (see step()).
  const int na = std::max(1, std::min(nt, active_threads_));
#pragma omp parallel num_threads(na)
  {
   for (int t = omp_get_thread_num(); t < nt; t += na) {
    std::vector<double>& acc = thread_acc_[t];
    if (acc.size() != kAcc * nb) acc.assign(kAcc * nb, 0.0);  // zero here once; the reduction re-zeroes it
    double ffx = 0.0, ffy = 0.0, ffz = 0.0, fpz = 0.0, ftx = 0.0, fty = 0.0, ftz = 0.0;
    const bool cohesion = models.cohesion != CohesionModel::kNone;
    auto apply = [&](uint32_t b, const Vec3& c, const Vec3& f, const Vec3& tq) {
      const double ax = c.x() - bx_[b], ay = c.y() - by_[b], az = c.z() - bz_[b];
      double* a = &acc[kAcc * b];
      a[0] += f.x(); a[1] += f.y(); a[2] += f.z();
      a[3] += ay * f.z() - az * f.y() + tq.x();
      a[4] += az * f.x() - ax * f.z() + tq.y();
      a[5] += ax * f.y() - ay * f.x() + tq.z();
    };
    // R_i of EDEM's rolling torque: distance from body b's centre of mass to the contact point c [m].
    auto arm = [&](uint32_t b, const Vec3& c) -> double {
      const double ax = c.x() - bx_[b], ay = c.y() - by_[b], az = c.z() - bz_[b];
      return std::sqrt(ax * ax + ay * ay + az * az);
    };
    auto vel_at = [&](uint32_t b, const Vec3& c) -> Vec3 {
      const double ax = c.x() - bx_[b], ay = c.y() - by_[b], az = c.z() - bz_[b];
      const double wx = bwx_[b], wy = bwy_[b], wz = bwz_[b];
      return Vec3(bvx_[b] + wy * az - wz * ay, bvy_[b] + wz * ax - wx * az, bvz_[b] + wx * ay - wy * ax);
    };
    ContactOutput out;
    // Each thread takes a contiguous range of spheres holding an equal share of the work (list pairs plus
    // a constant per sphere for walls and foot), fixed per neighbour list: deterministic, and balanced where
    // an equal count of spheres is not (the free surface has fewer neighbours than the bulk).
    for (std::size_t i = split_[t]; i < split_[t + 1]; ++i) {
      const double xi = sx_[i], yi = sy_[i], zi = sz_[i], ri = sr_[i];
      const uint32_t bi = sbody_[i];
      // Sphere-sphere.
      for (uint32_t p = nl_start_[i]; p < nl_start_[i + 1]; ++p) {
        const uint32_t j = nl_j_[p];
        const double dx = xi - sx_[j], dy = yi - sy_[j], dz = zi - sz_[j];
        const double rs = ri + sr_[j];
        const double d2 = dx * dx + dy * dy + dz * dz;
        double* h = &nl_hist_[3 * p];
        if (d2 >= rs * rs) {
          if (h[0] != 0.0 || h[1] != 0.0 || h[2] != 0.0) h[0] = h[1] = h[2] = 0.0;  // no store when clean
          continue;
        }
        const double dist = std::sqrt(d2), inv_dist = 1.0 / dist;
        const uint32_t bj = sbody_[j];
        ContactInput in;
        in.overlap = rs - dist;
        in.n = Vec3(dx * inv_dist, dy * inv_dist, dz * inv_dist);
        in.r_eff = ri * sr_[j] / rs;
        in.m_eff = 1.0 / (inv_mass_[bi] + inv_mass_[bj]);
        in.inv_inertia_i = inv_i_min_[bi];
        in.inv_inertia_j = inv_i_min_[bj];
        in.dt = dt;
        if (models.cohesion != CohesionModel::kNone)  // a^2 of the lens, only SJKR needs it
          in.contact_radius_sq = lens_radius_sq(ri, sr_[j], d2);
        const Vec3 c = Vec3(xi, yi, zi) - in.n * (ri - 0.5 * in.overlap);
        if (edem_rolling) {
          in.arm_i = arm(bi, c);
          in.arm_j = arm(bj, c);
        }
        in.v_rel = vel_at(bi, c) - vel_at(bj, c);
        in.w_i = Vec3(bwx_[bi], bwy_[bi], bwz_[bi]);
        in.w_j = Vec3(bwx_[bj], bwy_[bj], bwz_[bj]);
        Vec3 hist(h[0], h[1], h[2]);
        contact_force(models, pc_pp_, in, hist, &out);
        h[0] = hist.x(); h[1] = hist.y(); h[2] = hist.z();
        apply(bi, c, out.force, out.torque);
        apply(bj, c, -out.force, out.torque_j);
        if (edem_rolling) {
          acc[kAcc * bi + 6] += out.roll_i;
          acc[kAcc * bj + 6] += out.roll_j;
        }
      }
      // Walls, plate and foot. A slot is evaluated only when the sphere overlaps it; a slot without overlap
      // has its history cleared (once: wall_touch_ records which slots may hold one).
      double* wh = &wall_hist_[3 * kWallSlots * i];
      uint8_t& touch = wall_touch_[i];
      // A sphere against a wall, the plate or the foot (which do not rotate: w_j = 0, no torque on them).
      // `a2` = squared radius of the surfaces' intersection circle (SJKR); `c_out` receives the contact point.
      auto wall_contact = [&](int slot, double overlap, const Vec3& nrm, const Vec3& wall_v, double r_eff, double a2,
                              const PairConstants& pc, Vec3* c_out) -> Vec3 {
        double* h = wh + 3 * slot;
        touch = static_cast<uint8_t>(touch | (1u << slot));
        ContactInput in;
        in.overlap = overlap;
        in.n = nrm;
        in.r_eff = r_eff;
        in.m_eff = mass_[bi];
        in.inv_inertia_i = inv_i_min_[bi];
        in.contact_radius_sq = a2;
        in.dt = dt;
        const Vec3 c = Vec3(xi, yi, zi) - nrm * (ri - 0.5 * overlap);
        if (edem_rolling) in.arm_i = arm(bi, c);
        in.v_rel = vel_at(bi, c) - wall_v;
        in.w_i = Vec3(bwx_[bi], bwy_[bi], bwz_[bi]);
        Vec3 hist(h[0], h[1], h[2]);
        contact_force(models, pc, in, hist, &out);
        h[0] = hist.x(); h[1] = hist.y(); h[2] = hist.z();
        apply(bi, c, out.force, out.torque);
        if (edem_rolling) acc[kAcc * bi + 6] += out.roll_i;
        if (c_out) *c_out = c;
        return out.force;
      };
      auto wall_free = [&](int slot) {
        if (touch & (1u << slot)) {
          double* h = wh + 3 * slot;
          h[0] = h[1] = h[2] = 0.0;
          touch = static_cast<uint8_t>(touch & ~(1u << slot));
        }
      };
      auto plane = [&](int slot, double overlap, const Vec3& nrm, const Vec3& wall_v) -> Vec3 {
        if (overlap > 0.0)
          return wall_contact(slot, overlap, nrm, wall_v, ri, cohesion ? plane_radius_sq(ri, overlap) : -1.0, pc_pw_,
                              nullptr);
        wall_free(slot);
        return Vec3::Zero();
      };
      const Vec3 zero = Vec3::Zero();
      // A finite floor is a sheet, not a half-space: a sphere whose centre is outside it or has sunk below half
      // its radius has gone past the edge and is not pushed back (a clump's member swinging back under the edge
      // would otherwise meet a deep overlap and be shot away).
      if (w.floor)
        plane(0, w.floor_at(xi, yi) && (w.floor_infinite() || zi > 0.5 * ri) ? ri - zi : -1.0, Vec3(0, 0, 1), zero);
      if (w.sides) {
        // An absent wall (or the part below a lifted x_max plate) is a negative overlap: its history is cleared.
        plane(1, w.wall_x0 ? ri - xi : -1.0, Vec3(1, 0, 0), zero);
        // Under a lifted plate a sphere that has passed it (centre beyond x_max) is not pushed back either.
        plane(2, w.wall_x1 && zi > w.x_max_bottom_z && (w.x_max_bottom_z <= 0.0 || xi < w.x_max) ? ri - (w.x_max - xi) : -1.0,
              Vec3(-1, 0, 0), zero);
        plane(3, w.wall_y0 ? ri - yi : -1.0, Vec3(0, 1, 0), zero);
        plane(4, w.wall_y1 ? ri - (w.y_max - yi) : -1.0, Vec3(0, -1, 0), zero);
      }
      if (w.plate) fpz -= plane(5, ri - (w.plate_z - zi), Vec3(0, 0, -1), Vec3(0, 0, w.plate_vz)).z();
      if (w.foot_on) {
        const Vec3 rel = Vec3(xi, yi, zi) - w.foot_origin;
        // Cheap reject: below the foot's lowest point by more than a radius, or outside its footprint box.
        const double ex = foot_hx + ri, ey = foot_hy + ri;
        bool hit = false;
        if (rel.z() > -ri && std::abs(rel.x()) < ex && std::abs(rel.y()) < ey) {
          const FootClosest fc = foot_closest_point(w.foot, rel);
          if (ri - fc.distance > 0.0) {
            hit = true;
            const double ov = ri - fc.distance;
            Vec3 c;
            const Vec3 f = wall_contact(6, ov, fc.normal, Vec3(0, 0, w.foot_vz), foot_r_eff(ri, fc.curvature_radius),
                                        cohesion ? foot_radius_sq(ri, fc.curvature_radius, ov) : -1.0, pc_pf_, &c);
            ffx -= f.x(); ffy -= f.y(); ffz -= f.z();
            // Torque on the foot about its reference point (the lowest point on its axis): (c - o) x (-f) [N m].
            const double ax = c.x() - w.foot_origin.x(), ay = c.y() - w.foot_origin.y(),
                         az = c.z() - w.foot_origin.z();
            ftx -= ay * f.z() - az * f.y();
            fty -= az * f.x() - ax * f.z();
            ftz -= ax * f.y() - ay * f.x();
          }
        }
        if (!hit) wall_free(6);
      }
    }
    double* parts = &foot_parts[kParts * t];
    parts[0] = ffx; parts[1] = ffy; parts[2] = ffz; parts[3] = fpz; parts[4] = ftx; parts[5] = fty; parts[6] = ftz;
   }
#pragma omp barrier  // the only synchronisation inside the region (plus its end)
    // Deterministic reduction: each body sums the thread accumulators in thread order.
    const double gx = opt_.gravity * std::sin(w.slope_deg * kPi / 180.0);
    const double gz = -opt_.gravity * std::cos(w.slope_deg * kPi / 180.0);
    const std::ptrdiff_t nbb = static_cast<std::ptrdiff_t>(nb);
#pragma omp for schedule(static) nowait
    for (std::ptrdiff_t b = 0; b < nbb; ++b) {
      double s[kAcc] = {0, 0, 0, 0, 0, 0, 0};
      for (int k = 0; k < nt; ++k) {
        const std::size_t ub = static_cast<std::size_t>(b);
        if (ub < acc_lo_[k] || ub > acc_hi_[k]) continue;  // never written by thread k: still zero
        double* a = &thread_acc_[k][kAcc * b];
        for (std::size_t c = 0; c < kAcc; ++c) {
          s[c] += a[c];
          a[c] = 0.0;  // ready for the next step (saves a separate pass over the accumulators)
        }
      }
      bfx_[b] = s[0] + mass_[b] * gx; bfy_[b] = s[1]; bfz_[b] = s[2] + mass_[b] * gz;
      btx_[b] = s[3]; bty_[b] = s[4]; btz_[b] = s[5];
      if (s[6] > 0.0) {
        // edem-cdt: the body's rolling torques all point along -w/|w|; their summed magnitude is capped so that
        // one step (two half kicks of dt/2) cannot reverse w: |T| dt / I_min <= |w|.
        const double wx = bwx_[b], wy = bwy_[b], wz = bwz_[b];
        const double wn = std::sqrt(wx * wx + wy * wy + wz * wz);
        if (wn > 0.0) {
          const double t = std::min(s[6], wn / (dt * inv_i_min_[b]));
          btx_[b] -= t / wn * wx; bty_[b] -= t / wn * wy; btz_[b] -= t / wn * wz;
        }
      }
      if (kick) kick_body(static_cast<std::size_t>(b), 0.5 * dt);  // second half kick, fused
    }
  }
  foot_force_.setZero();
  foot_torque_.setZero();
  plate_force_z_ = 0.0;
  for (int k = 0; k < nt; ++k) {
    const double* parts = &foot_parts[kParts * k];
    foot_force_ += Vec3(parts[0], parts[1], parts[2]);
    plate_force_z_ += parts[3];
    foot_torque_ += Vec3(parts[4], parts[5], parts[6]);
  }
  forces_valid_ = true;
}

void System::step() {
  if (!(opt_.dt > 0.0)) throw InputError("DEM time step must be positive");
  if (!list_valid_) {
    update_sphere_positions();
    rebuild_neighbours();
  }
  if (!forces_valid_) compute_forces(false);
  const bool adapt = adapt_ && opt_.threads > 1 && n_spheres() >= kParallelMin;
  // The count this step's loops run on (advance_positions, compute_forces); adapt_threads changes it after.
  const bool parallel = active_threads_ > 1 && n_spheres() >= kParallelMin;
  const auto t0 = adapt ? std::chrono::steady_clock::now() : std::chrono::steady_clock::time_point();
  // Two parallel regions per step: (kick, drift, place, skin test) and (forces, reduction, kick).
  const bool rebuilt = advance_positions();
  if (rebuilt) rebuild_neighbours();
  compute_forces(true);
  time_ += opt_.dt;
  ++steps_;
  if (parallel) ++parallel_steps_;
  if (adapt) adapt_threads(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), rebuilt);
}

// Thread count under contention: a step has about three synchronisations, and a thread that the kernel has
// descheduled for another process stalls every one of them, so two threads sharing two cores with a busy
// process ran at 0.55x one thread. Each period of kAdaptPeriod steps starts with two windows of kAdaptWindow
// steps, one on the current count and one on the other (1 <-> options().threads), timed on the wall clock
// without the steps that rebuilt the neighbour list; the faster count runs the rest of the period. The
// probe costs ~1 % of the steps at the slower count; the trajectory does not depend on it (compute_forces).
void System::adapt_threads(double seconds, bool rebuilt) {
  constexpr std::size_t kAdaptPeriod = 3000, kAdaptWindow = 24;
  const std::size_t phase = adapt_step_++ % kAdaptPeriod;
  if (phase >= 2 * kAdaptWindow) return;
  if (phase == 0) adapt_sum_[0] = adapt_sum_[1] = 0.0, adapt_n_[0] = adapt_n_[1] = 0;
  const int w = phase < kAdaptWindow ? 0 : 1;
  if (!rebuilt) {
    adapt_sum_[w] += seconds;
    ++adapt_n_[w];
  }
  const int other = active_threads_ > 1 ? 1 : opt_.threads;
  if (phase == kAdaptWindow - 1) {
    adapt_from_ = active_threads_;
    active_threads_ = other;  // the second window runs on the other count
  } else if (phase == 2 * kAdaptWindow - 1) {
    // Keep the second window's count only if it was faster per step (the first keeps it on a tie or no data).
    const bool faster = adapt_n_[0] > 0 && adapt_n_[1] > 0 &&
                        adapt_sum_[1] / static_cast<double>(adapt_n_[1]) < adapt_sum_[0] / static_cast<double>(adapt_n_[0]);
    if (!faster) active_threads_ = adapt_from_;
    ++adapt_decisions_[active_threads_ > 1 ? 1 : 0];
  }
}

void System::set_running_threads(int n) {
  active_threads_ = std::clamp(n, 1, opt_.threads);
  adapt_ = false;
}

double System::kinetic_energy() const {
  double e = 0.0;
  for (std::size_t b = 0; b < n_bodies(); ++b) {
    e += 0.5 * mass_[b] * (bvx_[b] * bvx_[b] + bvy_[b] * bvy_[b] + bvz_[b] * bvz_[b]);
    if (bflags_[b] & kIsotropic)  // L is not kept for isotropic bodies: 1/2 I w^2
      e += 0.5 * ixx_[b] * (bwx_[b] * bwx_[b] + bwy_[b] * bwy_[b] + bwz_[b] * bwz_[b]);
    else
      e += 0.5 * (bwx_[b] * blx_[b] + bwy_[b] * bly_[b] + bwz_[b] * blz_[b]);
  }
  return e;
}

Vec3 System::body_angular_momentum(std::size_t b) const {
  if (bflags_[b] & kIsotropic) return ixx_[b] * Vec3(bwx_[b], bwy_[b], bwz_[b]);  // L is not kept: I w
  return {blx_[b], bly_[b], blz_[b]};
}

double System::potential_energy() const {
  const double gx = opt_.gravity * std::sin(walls_.slope_deg * kPi / 180.0);
  const double gz = -opt_.gravity * std::cos(walls_.slope_deg * kPi / 180.0);
  double e = 0.0;
  for (std::size_t b = 0; b < n_bodies(); ++b) e -= mass_[b] * (gx * bx_[b] + gz * bz_[b]);
  return e;
}

double System::elastic_energy() const {
  double e = 0.0;
  for (std::size_t i = 0; i + 1 < nl_start_.size(); ++i) {
    for (uint32_t p = nl_start_[i]; p < nl_start_[i + 1]; ++p) {
      const uint32_t j = nl_j_[p];
      const double d = Vec3(sx_[i] - sx_[j], sy_[i] - sy_[j], sz_[i] - sz_[j]).norm();
      const double rs = sr_[i] + sr_[j];
      if (d < rs) e += hertz_energy(pc_pp_.e_star, sr_[i] * sr_[j] / rs, rs - d);
    }
  }
  for (std::size_t i = 0; i < n_spheres(); ++i) {
    const double r = sr_[i];
    auto add = [&](double ov) { if (ov > 0) e += hertz_energy(pc_pw_.e_star, r, ov); };
    if (walls_.floor && walls_.floor_at(sx_[i], sy_[i])) add(r - sz_[i]);
    if (walls_.sides) {
      if (walls_.wall_x0) add(r - sx_[i]);
      if (walls_.wall_x1 && sz_[i] > walls_.x_max_bottom_z) add(r - (walls_.x_max - sx_[i]));
      if (walls_.wall_y0) add(r - sy_[i]);
      if (walls_.wall_y1) add(r - (walls_.y_max - sy_[i]));
    }
  }
  return e;
}

std::size_t System::remove_bodies(const std::vector<char>& remove) {
  const std::size_t nb = n_bodies(), ns = n_spheres();
  if (remove.size() != nb) throw InputError("remove_bodies: one flag per body expected");
  std::size_t removed = 0;
  for (char r : remove) removed += r != 0;
  if (removed == 0) return 0;
  // New index of each kept body and sphere (order kept); kNone for removed ones.
  constexpr uint32_t kNone = std::numeric_limits<uint32_t>::max();
  std::vector<uint32_t> body_map(nb, kNone), sphere_map(ns, kNone);
  uint32_t nbk = 0, nsk = 0;
  for (std::size_t b = 0; b < nb; ++b) {
    if (remove[b]) continue;
    body_map[b] = nbk++;
    for (uint32_t s = bfirst_[b]; s < bfirst_[b] + bcount_[b]; ++s) sphere_map[s] = nsk++;
  }
  auto compact_bodies = [&](auto& v) {
    for (std::size_t b = 0; b < nb; ++b)
      if (body_map[b] != kNone) v[body_map[b]] = v[b];
    v.resize(nbk);
  };
  for (auto* v : {&bx_, &by_, &bz_, &bvx_, &bvy_, &bvz_, &bwx_, &bwy_, &bwz_, &blx_, &bly_, &blz_, &qw_, &qx_,
                  &qy_, &qz_, &bfx_, &bfy_, &bfz_, &btx_, &bty_, &btz_, &mass_, &ixx_, &iyy_, &izz_, &bdiam_,
                  &inv_i_min_, &inv_mass_})
    compact_bodies(*v);
  compact_bodies(shape_);
  compact_bodies(bflags_);
  compact_bodies(bcount_);
  {
    uint32_t f = 0;
    for (std::size_t b = 0; b < nbk; ++b) {
      bfirst_[b] = f;
      f += bcount_[b];
    }
    bfirst_.resize(nbk);
  }
  auto compact_spheres = [&](auto& v, std::size_t per) {
    if (v.size() != per * ns) return;  // e.g. sx0_ before the first rebuild
    for (std::size_t s = 0; s < ns; ++s)
      if (sphere_map[s] != kNone)
        for (std::size_t k = 0; k < per; ++k) v[per * sphere_map[s] + k] = v[per * s + k];
    v.resize(per * nsk);
  };
  for (auto* v : {&sx_, &sy_, &sz_, &sr_, &sox_, &soy_, &soz_, &sx0_, &sy0_, &sz0_}) compact_spheres(*v, 1);
  compact_spheres(sbody_, 1);
  for (auto& b : sbody_) b = body_map[b];
  compact_spheres(wall_hist_, 3 * kWallSlots);
  compact_spheres(wall_touch_, 1);
  // Neighbour list: drop the pairs of removed spheres, renumber the rest (j > i is kept by the monotone map).
  if (nl_start_.size() == ns + 1) {
    std::vector<uint32_t> start(nsk + 1, 0), js;
    std::vector<double> hist;
    js.reserve(nl_j_.size());
    hist.reserve(nl_hist_.size());
    for (std::size_t i = 0; i < ns; ++i) {
      if (sphere_map[i] == kNone) continue;
      for (uint32_t p = nl_start_[i]; p < nl_start_[i + 1]; ++p) {
        const uint32_t j = sphere_map[nl_j_[p]];
        if (j == kNone) continue;
        js.push_back(j);
        hist.insert(hist.end(), nl_hist_.begin() + 3 * p, nl_hist_.begin() + 3 * p + 3);
      }
      start[sphere_map[i] + 1] = static_cast<uint32_t>(js.size());
    }
    nl_start_ = std::move(start);
    nl_j_ = std::move(js);
    nl_hist_ = std::move(hist);
  } else {
    nl_start_.clear();
    list_valid_ = false;
  }
  r_max_ = 0.0;
  r_min_ = 1e300;
  for (double r : sr_) {
    r_max_ = std::max(r_max_, r);
    r_min_ = std::min(r_min_, r);
  }
  split_list_ = static_cast<std::size_t>(-1);  // thread ranges are recomputed
  forces_valid_ = false;
  return removed;
}

std::size_t System::remove_bodies_below(double z) {
  std::vector<char> remove(n_bodies(), 0);
  for (std::size_t b = 0; b < n_bodies(); ++b) remove[b] = bz_[b] < z;
  return remove_bodies(remove);
}

void System::sort_spatially() {
  const std::size_t nb = n_bodies();
  if (nb == 0) return;
  const double cell = 2.0 * r_max_ + opt_.skin;
  std::vector<std::size_t> order(nb);
  std::iota(order.begin(), order.end(), 0);
  std::vector<long long> key(nb);
  for (std::size_t b = 0; b < nb; ++b) {
    const long long iz = static_cast<long long>(std::floor(bz_[b] / cell));
    const long long iy = static_cast<long long>(std::floor(by_[b] / cell));
    const long long ix = static_cast<long long>(std::floor(bx_[b] / cell));
    key[b] = (iz * 100000 + iy) * 100000 + ix;
  }
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return key[a] < key[b]; });
  auto perm = [&](auto& v) {
    auto old = v;
    for (std::size_t k = 0; k < nb; ++k) v[k] = old[order[k]];
  };
  for (auto* v : {&bx_, &by_, &bz_, &bvx_, &bvy_, &bvz_, &bwx_, &bwy_, &bwz_, &blx_, &bly_, &blz_, &qw_, &qx_,
                  &qy_, &qz_, &bfx_, &bfy_, &bfz_, &btx_, &bty_, &btz_, &mass_, &ixx_, &iyy_, &izz_, &bdiam_,
                  &inv_i_min_, &inv_mass_})
    perm(*v);
  perm(shape_);
  perm(bflags_);
  // Spheres follow their bodies.
  std::vector<double> ox, oy, oz, rr;
  std::vector<uint32_t> sb, first(nb), cnt(nb);
  for (std::size_t k = 0; k < nb; ++k) {
    const std::size_t b = order[k];
    first[k] = static_cast<uint32_t>(rr.size());
    cnt[k] = bcount_[b];
    for (uint32_t s = bfirst_[b]; s < bfirst_[b] + bcount_[b]; ++s) {
      ox.push_back(sox_[s]); oy.push_back(soy_[s]); oz.push_back(soz_[s]); rr.push_back(sr_[s]);
      sb.push_back(static_cast<uint32_t>(k));
    }
  }
  sox_ = ox; soy_ = oy; soz_ = oz; sr_ = rr; sbody_ = sb; bfirst_ = first; bcount_ = cnt;
  std::fill(wall_hist_.begin(), wall_hist_.end(), 0.0);
  std::fill(wall_touch_.begin(), wall_touch_.end(), uint8_t{0});
  nl_start_.clear();
  list_valid_ = false;
  forces_valid_ = false;
  update_sphere_positions();
}

}  // namespace terrafit::dem
