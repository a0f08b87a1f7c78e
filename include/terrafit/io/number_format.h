// The one place numbers become text (issue 20): files, messages, reports, SVG axes and the CLI call these.
// Each function is one distinct behaviour; two that differ in any output (even only for a NaN with its sign
// bit set, which x86 makes for 0/0) stay two functions. printf conversions in the "C" locale, so "." is the
// decimal point; no result is ever truncated.
#pragma once

#include <string>

namespace terrafit::io::number {

// printf "%.*g": `digits` significant digits, trailing zeros dropped, an exponent below 1e-4 or from
// 10^digits on. NaN, inf and -0 as printf writes them. Files, messages and the diagnosis's sentences.
//   significant(0.1234567, 3) == "0.123"     significant(1234567, 3) == "1.23e+06"
//   significant(2.5, 6) == "2.5"             significant(-0.0, 3) == "-0"
//   significant(-inf, 3) == "-inf"           significant(NaN, 3) == "nan" ("-nan" for a NaN with sign bit)
std::string significant(double v, int digits);

// significant(), but every NaN is "nan" (never "-nan"). The fit reports' numbers.
//   significant_unsigned_nan(-NaN, 6) == "nan"   significant_unsigned_nan(1.0 / 3, 6) == "0.333333"
std::string significant_unsigned_nan(double v, int digits);

// printf "%.*f": exactly `decimals` digits after the point. NaN, inf and -0 as printf writes them.
//   fixed(2.5, 3) == "2.500"   fixed(-0.0, 1) == "-0.0"
//   fixed(0.25, 1) == "0.2"    (an exact tie goes to the even digit)
std::string fixed(double v, int decimals);

// printf "%+.*f": fixed() with a sign always written.
//   fixed_signed(0.5, 4) == "+0.5000"   fixed_signed(-0.25, 4) == "-0.2500"
std::string fixed_signed(double v, int decimals);

// fixed(), then trailing zeros and a bare point dropped, and "-0" written "0". Non-finite values as printf
// writes them. SVG coordinates.
//   fixed_trimmed(12.5, 2) == "12.5"   fixed_trimmed(3.0, 2) == "3"   fixed_trimmed(-0.001, 2) == "0"
std::string fixed_trimmed(double v, int decimals);

// The reports' number: `digits` (clamped to 1..12) significant digits in fixed notation for
// 1e-3 <= |v| < 1e6 and for 0 (zeros kept, so a column has one precision), "%.*e" otherwise; a result that
// is all zeros is "0" (no "-0", no "0.000"); "n/a" for NaN, "inf" / "-inf" for infinities.
//   readable(1234.5678, 4) == "1235"   readable(0.5, 4) == "0.5000"   readable(1.5e-4, 3) == "1.50e-04"
//   readable(2e6, 4) == "2.000e+06"    readable(-0.0, 4) == "0"
std::string readable(double v, int digits);

// readable(), with trailing zeros and a bare point dropped in fixed notation (the exponent form is kept).
//   readable_trimmed(10, 3) == "10"   readable_trimmed(0.125, 3) == "0.125"
//   readable_trimmed(2e6, 3) == "2.00e+06"
std::string readable_trimmed(double v, int digits);

// "value [low, high]" with readable(); only "value" unless both bounds are finite.
//   readable_interval(2, 1, 3, 3) == "2.00 [1.00, 3.00]"   readable_interval(2, NaN, 3, 3) == "2.00"
std::string readable_interval(double value, double low, double high, int digits);

// An axis tick label: the fewest decimals (at most 8) that write `step` exactly, an all-zero result "0";
// "%.3g" from 1e6 on, or for a nonzero value when step < 1e-4; "" for a non-finite value. A step that is not
// finite and positive is taken as |value| (1 for 0).
//   axis_tick(2.5, 2.5) == "2.5"   axis_tick(40, 20) == "40"   axis_tick(1, 0.25) == "1.00"
//   axis_tick(-0.0, 0.1) == "0"    axis_tick(2e6, 1e6) == "2e+06"
std::string axis_tick(double value, double step);

}  // namespace terrafit::io::number
