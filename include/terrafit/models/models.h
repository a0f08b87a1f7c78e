// Terramechanics model equations, templated on the scalar so Ceres can differentiate them automatically.
// Every equation, its units and its source are listed in docs/models.md. SI units: Z [m], P [Pa], F [N].
#pragma once

#include <cmath>
#include <string_view>

namespace terrafit::models {

enum class ModelKind {
  kPressureSinkage,  // Bernstein-Goriatchkin  P = K * Z^n                     (Han 2020, Eq. 1, Table 4)
  kArea,             // cross-section law      A = a * Z^b,  Z <= Z_t          (Han 2020, Table 5)
  kRevised,          // revised force model    F = a K Z^(n+b) | K A_t Z^n     (Han 2020, Table 6)
  kBekker,           // Bekker                 p = (k_c / b + k_phi) * Z^n     (Bekker 1956/1969)
};
std::string_view to_string(ModelKind kind);      // "pressure-sinkage", "area", "revised", "bekker"
ModelKind model_kind_from_string(std::string_view name);  // throws InputError listing the accepted names

// P = K * Z^n.  K [Pa m^-n], n [-], Z [m] -> P [Pa]. Z <= 0 gives 0.
template <typename T, typename S>
T bernstein_pressure(const S& z, const T& K, const T& n) {
  using std::exp;
  using std::log;
  if (!(z > S(0))) return T(0);
  return K * exp(n * log(z));
}

// A = a * Z^b.  a [m^(2-b)], b [-], Z [m] -> A [m^2].
template <typename T, typename S>
T area_law(const S& z, const T& a, const T& b) {
  using std::exp;
  using std::log;
  if (!(z > S(0))) return T(0);
  return a * exp(b * log(z));
}

// Revised piecewise force model of Han et al. (Table 6), continuous at the transition depth Z_t:
//   F = a K Z^(n+b)            for Z <= Z_t   (variable cross-section, A = a Z^b)
//   F = a Z_t^b * K Z^n        for Z >  Z_t   (constant cross-section A_t = a Z_t^b)
// The paper writes K'' = K A with A the foot's full cross-section; using A_t = a Z_t^b makes the model
// continuous at Z_t, and the two differ only by the area fit's residual at Z_t (docs/models.md).
// K [Pa m^-n], n [-], a [m^(2-b)], b [-], Z_t [m] -> F [N].
template <typename T, typename S>
T revised_force(const S& z, const T& K, const T& n, const T& a, const T& b, const T& zt) {
  using std::exp;
  using std::log;
  if (!(z > S(0))) return T(0);
  const T lz = T(log(z));
  if (T(z) <= zt) return a * K * exp((n + b) * lz);
  return a * exp(b * log(zt)) * K * exp(n * lz);
}

// Constant cross-section form of Table 6: F = K A Z^n.  A [m^2] -> F [N].
template <typename T, typename S>
T constant_area_force(const S& z, const T& K, const T& n, double area_m2) {
  return T(area_m2) * bernstein_pressure(z, K, n);
}

// Bekker: p = (k_c / b + k_phi) Z^n.  k_c [N m^-(n+1)], k_phi [N m^-(n+2)], plate width b [m] (the smaller
// dimension; a circular plate's radius, following Bekker's convention, see docs/models.md) -> p [Pa].
template <typename T, typename S>
T bekker_pressure(const S& z, const T& k_c, const T& k_phi, const T& n, double b_m) {
  return (k_c / T(b_m) + k_phi) * bernstein_pressure(z, T(1), n);
}

}  // namespace terrafit::models
