// DEM contact laws: Hertz normal force, Mindlin tangential spring with history and Coulomb cap, viscous
// damping from the coefficient of restitution, constant-directional-torque rolling resistance and SJKR
// cohesion. Each is switched by ContactModels (scenario.h). SI units. Equations and references: docs/dem.md.
//
//   E_i = 2 G_i (1 + nu_i);  1/E* = (1-nu_1^2)/E_1 + (1-nu_2^2)/E_2;  1/G* = 2(2-nu_1)(1+nu_1)/E_1 + (same for 2)
//   Hertz:       F_n = 4/3 E* sqrt(R*) delta^(3/2)                (Johnson, Contact Mechanics, 1985)
//   stiffness:   S_n = 2 E* sqrt(R* delta),  S_t = 8 G* sqrt(R* delta)   (Mindlin & Deresiewicz 1953)
//   damping:     F_nd = -2 sqrt(5/6) beta sqrt(S_n m*) v_n,  F_td = -2 sqrt(5/6) beta sqrt(S_t m*) v_t,
//                beta = ln e / sqrt(ln^2 e + pi^2)               (Tsuji et al. 1992; EDEM / LIGGGHTS form)
//   tangential:  xi += v_t dt (xi kept in the tangent plane), F_t = -S_t xi + F_td, |F_t| <= mu F_n
//   rolling:     T_r = -mu_r R* F_n w/|w|, w = relative angular velocity (EDEM "CDT"; capped so that one
//                step cannot reverse w)
//   SJKR:        F_c = k A, A = pi a^2 the overlap circle (LIGGGHTS cohesion sjkr), k [J/m^3]
#pragma once

#include <Eigen/Core>

#include "terrafit/dem/scenario.h"

namespace terrafit::dem {

using Vec3 = Eigen::Vector3d;

inline double youngs_modulus(const Material& m) { return 2.0 * m.shear_modulus_Pa * (1.0 + m.poisson); }

// Pair constants of two materials and their interaction parameters.
struct PairConstants {
  double e_star = 0.0;   // effective Young's modulus E* [Pa]
  double g_star = 0.0;   // effective shear modulus G* [Pa]
  double beta = 0.0;     // damping ratio from restitution, <= 0 [-]
  double mu = 0.0;       // Coulomb friction [-]
  double mu_r = 0.0;     // rolling friction [-]
  double k_coh = 0.0;    // SJKR cohesion energy density [J/m^3]
};
PairConstants make_pair_constants(const Material& a, const Material& b, const PairParameters& p);
// beta(e) = ln e / sqrt(ln^2 e + pi^2); 0 for e >= 1.
double damping_beta(double restitution);
// Rayleigh time of a sphere: pi r sqrt(rho/G) / (0.1631 nu + 0.8766) [s].
double rayleigh_time(double radius_m, const Material& m);

// One contact, seen from body i. `n` points from j towards i (unit); `v_rel` = velocity of i minus that of j
// at the contact point; `w_rel` = angular velocity of i minus that of j.
struct ContactInput {
  double overlap = 0.0;      // delta > 0 [m]
  double r_eff = 0.0;        // R* [m]
  double m_eff = 0.0;        // m* [kg]
  double inv_inertia_sum = 0.0;  // 1/I_i + 1/I_j [1/(kg m^2)], for the rolling-torque cap
  double contact_radius_sq = -1.0;  // a^2 of the overlap circle for SJKR [m^2]; < 0 = use R* delta
  Vec3 n = Vec3::Zero();
  Vec3 v_rel = Vec3::Zero();
  Vec3 w_rel = Vec3::Zero();
  double dt = 0.0;           // [s]
};
struct ContactOutput {
  Vec3 force = Vec3::Zero();   // total force on i [N] (j receives -force)
  Vec3 torque = Vec3::Zero();  // rolling torque on i [N m] (j receives -torque); force torques are added by caller
  double normal_force = 0.0;   // signed normal magnitude (elastic + damping + cohesion, repulsive > 0) [N]
};

// Evaluates the enabled sub-models. `shear` is the tangential spring history (updated in place).
void contact_force(const ContactModels& models, const PairConstants& pc, const ContactInput& in, Vec3& shear,
                   ContactOutput* out);

// Elastic energy stored in a Hertz contact: 8/15 E* sqrt(R*) delta^(5/2) [J].
double hertz_energy(double e_star, double r_eff, double overlap);

}  // namespace terrafit::dem
