// Number formatting of the diagnosis's sentences and notes (private to src/diagnosis).
#pragma once

#include <cmath>
#include <string>

#include "terrafit/calibration/fit.h"
#include "terrafit/io/number_format.h"

namespace terrafit::diagnosis::text {

inline std::string fmt(double v, int prec = 3) { return io::number::significant(v, prec); }

// A percentage for a sentence: whole numbers from 10 % up ("104", not "1e+02"), `prec` significant digits below.
inline std::string pct(double v, int prec = 2) {
  // From 9.5 on (9.7 at one digit would print "1e+01").
  if (std::fabs(v) >= 9.5 && std::isfinite(v)) return std::to_string(std::lround(v));
  return fmt(v, prec);
}

// A depth in mm: one decimal below 10 mm, none from there.
inline std::string mm(double m) { return io::number::fixed(m * 1e3, std::fabs(m) < 0.01 ? 1 : 0); }

// "value ± stderr unit", the value scaled by `factor` into the unit.
inline std::string pm(const calibration::Parameter& p, double factor, const std::string& unit, int prec = 2) {
  std::string s = fmt(p.value * factor, prec + 1);
  if (std::isfinite(p.stderr_)) s += " ± " + fmt(p.stderr_ * std::fabs(factor), prec);
  return s + (unit.empty() ? "" : " " + unit);
}

}  // namespace terrafit::diagnosis::text
