#include "terrafit/io/number_format.h"

#include <cmath>
#include <cstdio>

namespace terrafit::io::number {
namespace {

enum class Conversion { kGeneral, kFixed, kFixedSigned, kExponent };

int print(char* buf, std::size_t size, Conversion c, int precision, double v) {
  switch (c) {
    case Conversion::kGeneral:
      return std::snprintf(buf, size, "%.*g", precision, v);
    case Conversion::kFixed:
      return std::snprintf(buf, size, "%.*f", precision, v);
    case Conversion::kFixedSigned:
      return std::snprintf(buf, size, "%+.*f", precision, v);
    case Conversion::kExponent:
      return std::snprintf(buf, size, "%.*e", precision, v);
  }
  return -1;
}

// The whole printf result, however long ("%.2f" of 1e300 has over 300 characters).
std::string printed(Conversion c, int precision, double v) {
  char buf[64];
  const int n = print(buf, sizeof buf, c, precision, v);
  if (n < 0) return {};
  if (static_cast<std::size_t>(n) < sizeof buf) return std::string(buf, static_cast<std::size_t>(n));
  std::string s(static_cast<std::size_t>(n) + 1, '\0');
  print(s.data(), s.size(), c, precision, v);
  s.pop_back();
  return s;
}

// Drops trailing zeros after a decimal point, then a bare point ("2.50" -> "2.5", "3.00" -> "3").
void trim_fraction(std::string& s) {
  if (s.find('.') == std::string::npos) return;
  while (!s.empty() && s.back() == '0') s.pop_back();
  if (!s.empty() && s.back() == '.') s.pop_back();
}

bool all_zero(const std::string& s) { return s.find_first_not_of("-0.") == std::string::npos; }

}  // namespace

std::string significant(double v, int digits) { return printed(Conversion::kGeneral, digits, v); }

std::string significant_unsigned_nan(double v, int digits) {
  return std::isnan(v) ? "nan" : significant(v, digits);
}

std::string fixed(double v, int decimals) { return printed(Conversion::kFixed, decimals, v); }

std::string fixed_signed(double v, int decimals) { return printed(Conversion::kFixedSigned, decimals, v); }

std::string fixed_trimmed(double v, int decimals) {
  std::string s = fixed(v, decimals);
  trim_fraction(s);
  if (s == "-0") s = "0";
  return s;
}

std::string readable(double v, int digits) {
  if (std::isnan(v)) return "n/a";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  if (digits < 1) digits = 1;
  if (digits > 12) digits = 12;
  const double a = std::fabs(v);
  if (a != 0.0 && (a < 1e-3 || a >= 1e6)) return printed(Conversion::kExponent, digits - 1, v);
  // Fixed notation with `digits` significant digits.
  int decimals = digits - 1 - (a == 0.0 ? 0 : static_cast<int>(std::floor(std::log10(a))));
  if (decimals < 0) decimals = 0;
  std::string s = fixed(v, decimals);
  if (all_zero(s)) s = "0";
  return s;
}

std::string readable_trimmed(double v, int digits) {
  std::string s = readable(v, digits);
  if (s.find('e') == std::string::npos) trim_fraction(s);
  return s;
}

std::string readable_interval(double value, double low, double high, int digits) {
  std::string s = readable(value, digits);
  if (std::isfinite(low) && std::isfinite(high))
    s += " [" + readable(low, digits) + ", " + readable(high, digits) + "]";
  return s;
}

std::string axis_tick(double value, double step) {
  if (!std::isfinite(value)) return "";
  if (!(step > 0.0) || !std::isfinite(step)) step = std::fabs(value) > 0 ? std::fabs(value) : 1.0;
  const double a = std::fabs(value);
  if (a >= 1e6 || (step < 1e-4 && a != 0.0)) return significant(value, 3);
  int decimals = 0;
  for (double s = step; decimals < 8; ++decimals, s *= 10.0)
    if (std::fabs(s - std::round(s)) <= 1e-6 * s) break;
  std::string s = fixed(value, decimals);
  if (all_zero(s)) s = "0";
  return s;
}

}  // namespace terrafit::io::number
