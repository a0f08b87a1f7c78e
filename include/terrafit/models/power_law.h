// y = c Z^e, the power law every model here is built on (pressure-sinkage, area, Bekker, revised pieces).
#pragma once

#include <cmath>

namespace terrafit::models {

// y = c * Z^e for Z > 0, 0 for Z <= 0 (where ln Z, and so d/de, is not finite). Templated on the scalar so
// Ceres can differentiate it automatically.
template <typename T, typename S>
T power_law(const S& z, const T& c, const T& e) {
  using std::exp;
  using std::log;
  if (!(z > S(0))) return T(0);
  return c * exp(e * log(z));
}

}  // namespace terrafit::models
