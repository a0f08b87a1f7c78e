// Contact laws; see include/terrafit/dem/contact.h and docs/dem.md for the equations and references.
#include "terrafit/dem/contact.h"

#include <cmath>

namespace terrafit::dem {

namespace {
constexpr double kPi = 3.14159265358979323846;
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
  c.damp_t_over_n = std::sqrt(4.0 * c.g_star / c.e_star);
  return c;
}

double hertz_energy(double e_star, double r_eff, double overlap) {
  if (overlap <= 0.0) return 0.0;
  return 8.0 / 15.0 * e_star * std::sqrt(r_eff) * std::pow(overlap, 2.5);
}

}  // namespace terrafit::dem
