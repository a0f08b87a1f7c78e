// Contact laws; see include/terrafit/dem/contact.h and docs/dem.md for the equations and references.
#include "terrafit/dem/contact.h"

#include <cmath>

namespace terrafit::dem {

namespace {
constexpr double kPi = 3.14159265358979323846;
const double kSqrt56 = std::sqrt(5.0 / 6.0);
}  // namespace

double damping_beta(double e) {
  if (!(e < 1.0)) return 0.0;
  const double l = std::log(e);
  return l / std::sqrt(l * l + kPi * kPi);
}

double rayleigh_time(double r, const Material& m) {
  return kPi * r * std::sqrt(m.density_kg_m3 / m.shear_modulus_Pa) / (0.1631 * m.poisson + 0.8766);
}

PairConstants make_pair_constants(const Material& a, const Material& b, const PairParameters& p) {
  const double ea = youngs_modulus(a), eb = youngs_modulus(b);
  PairConstants c;
  c.e_star = 1.0 / ((1.0 - a.poisson * a.poisson) / ea + (1.0 - b.poisson * b.poisson) / eb);
  c.g_star = 1.0 / (2.0 * (2.0 - a.poisson) * (1.0 + a.poisson) / ea + 2.0 * (2.0 - b.poisson) * (1.0 + b.poisson) / eb);
  c.beta = damping_beta(p.restitution);
  c.mu = p.friction;
  c.mu_r = p.rolling_friction;
  c.k_coh = p.cohesion_energy_density_J_m3;
  return c;
}

double hertz_energy(double e_star, double r_eff, double overlap) {
  if (overlap <= 0.0) return 0.0;
  return 8.0 / 15.0 * e_star * std::sqrt(r_eff) * std::pow(overlap, 2.5);
}

void contact_force(const ContactModels& models, const PairConstants& pc, const ContactInput& in, Vec3& shear,
                   ContactOutput* out) {
  out->force.setZero();
  out->torque.setZero();
  out->normal_force = 0.0;
  const double delta = in.overlap;
  if (delta <= 0.0) {
    shear.setZero();
    return;
  }
  const Vec3& n = in.n;
  const double vn = in.v_rel.dot(n);      // < 0 approaching
  const Vec3 vt = in.v_rel - vn * n;
  const double sqrt_rd = std::sqrt(in.r_eff * delta);

  // Normal: Hertz elastic + restitution damping. The sum is not clipped at zero (as in LIGGGHTS): with the
  // clip the rebound would be more elastic than the set restitution (e.g. 0.40 instead of 0.30).
  double fn_el = 0.0, fn = 0.0, sn = 0.0;
  if (models.normal == NormalModel::kHertz) {
    sn = 2.0 * pc.e_star * sqrt_rd;
    fn_el = 2.0 / 3.0 * sn * delta;  // = 4/3 E* sqrt(R*) delta^1.5
    fn = fn_el;
    if (models.damping == DampingModel::kRestitution && pc.beta < 0.0) {
      const double gn = -2.0 * kSqrt56 * pc.beta * std::sqrt(sn * in.m_eff);
      fn -= gn * vn;
    }
  }
  // Cohesion (SJKR): attractive k * overlap area.
  double fc = 0.0;
  if (models.cohesion == CohesionModel::kSjkr && pc.k_coh > 0.0) {
    const double a2 = in.contact_radius_sq >= 0.0 ? in.contact_radius_sq : in.r_eff * delta;
    fc = pc.k_coh * kPi * a2;
  }
  Vec3 f = (fn - fc) * n;

  // Tangential: Mindlin spring with history, damping, Coulomb cap on the repulsive normal force.
  if (models.tangential == TangentialModel::kMindlin && sn > 0.0) {
    // Keep the history in the current tangent plane at its magnitude (rotation of the contact frame).
    const double s_n = shear.dot(n);
    if (s_n != 0.0) {
      const double mag = shear.norm();
      shear -= s_n * n;
      const double mag2 = shear.norm();
      if (mag2 > 0.0) shear *= mag / mag2;
    }
    shear += vt * in.dt;
    const double st = 8.0 * pc.g_star * sqrt_rd;
    Vec3 ft = -st * shear;
    double gt = 0.0;
    if (models.damping == DampingModel::kRestitution && pc.beta < 0.0)
      gt = -2.0 * kSqrt56 * pc.beta * std::sqrt(st * in.m_eff);
    ft -= gt * vt;
    const double cap = pc.mu * fn_el;
    const double ftn = ft.norm();
    if (ftn > cap) {
      if (ftn > 0.0) {
        ft *= cap / ftn;
        shear = -(ft + gt * vt) / st;
      } else {
        shear.setZero();
      }
    }
    f += ft;
  } else {
    shear.setZero();
  }
  out->force = f;
  out->normal_force = fn - fc;

  // Rolling resistance: constant directional torque against the relative rotation.
  if (models.rolling == RollingModel::kConstantTorque && pc.mu_r > 0.0 && fn_el > 0.0) {
    // Only the rolling part (perpendicular to n) is resisted.
    Vec3 w = in.w_rel - in.w_rel.dot(n) * n;
    const double wn = w.norm();
    if (wn > 0.0) {
      double t = pc.mu_r * in.r_eff * fn_el;
      if (in.inv_inertia_sum > 0.0 && in.dt > 0.0) t = std::min(t, wn / (in.dt * in.inv_inertia_sum));
      out->torque = -t / wn * w;
    }
  }
}

}  // namespace terrafit::dem
