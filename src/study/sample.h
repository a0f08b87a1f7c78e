// Sample moments shared by the study's statistics and its summaries (one definition each). Private to src/study.
#pragma once

#include <cmath>
#include <numeric>
#include <vector>

namespace terrafit::study::detail {

// Arithmetic mean [unit of the values]; the caller guarantees a non-empty sample.
inline double mean_of(const std::vector<double>& v) {
  return std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

// Sum of squared deviations from the mean [unit^2].
inline double ss_of(const std::vector<double>& v) {
  const double m = mean_of(v);
  double s = 0;
  for (double x : v) s += (x - m) * (x - m);
  return s;
}

// Sample standard deviation with Bessel's correction [unit]; 0 for fewer than 2 values.
inline double sd_of(const std::vector<double>& v) {
  return v.size() > 1 ? std::sqrt(ss_of(v) / static_cast<double>(v.size() - 1)) : 0.0;
}

}  // namespace terrafit::study::detail
