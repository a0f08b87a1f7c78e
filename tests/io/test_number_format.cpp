// The one number formatter (include/terrafit/io/number_format.h): exact strings for each behaviour, including
// NaN (both signs), infinities, 0, -0 and very large and very small values.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <sstream>
#include <string>

#include "terrafit/io/number_format.h"

namespace num = terrafit::io::number;

namespace {

const double kNaN = std::numeric_limits<double>::quiet_NaN();
const double kNegNaN = std::copysign(kNaN, -1.0);  // what x86 makes for 0/0
const double kInf = std::numeric_limits<double>::infinity();

TEST(NumberFormat, SignificantIsPrintfG) {
  EXPECT_EQ(num::significant(0.1234567, 3), "0.123");
  EXPECT_EQ(num::significant(1234567.0, 3), "1.23e+06");
  EXPECT_EQ(num::significant(2.5, 6), "2.5");
  EXPECT_EQ(num::significant(100.0, 3), "100");
  EXPECT_EQ(num::significant(1000.0, 3), "1e+03");
  EXPECT_EQ(num::significant(0.0001, 3), "0.0001");
  EXPECT_EQ(num::significant(0.00001234, 3), "1.23e-05");
  EXPECT_EQ(num::significant(0.1, 17), "0.10000000000000001");
  EXPECT_EQ(num::significant(1.0 / 3.0, 10), "0.3333333333");
  EXPECT_EQ(num::significant(0.0, 6), "0");
  EXPECT_EQ(num::significant(-0.0, 6), "-0");
  EXPECT_EQ(num::significant(1e300, 6), "1e+300");
  EXPECT_EQ(num::significant(-1.7976931348623157e308, 17), "-1.7976931348623157e+308");
  EXPECT_EQ(num::significant(5e-324, 3), "4.94e-324");
  EXPECT_EQ(num::significant(kInf, 3), "inf");
  EXPECT_EQ(num::significant(-kInf, 3), "-inf");
  EXPECT_EQ(num::significant(kNaN, 3), "nan");
  EXPECT_EQ(num::significant(kNegNaN, 3), "-nan");
}

// The diagnosis's sentences and the DEM metadata were written with an ostream's precision(); significant()
// replaced them, so it must agree with the stream on every kind of value.
TEST(NumberFormat, SignificantMatchesStreamPrecision) {
  for (double v : {0.0, -0.0, 1.0, -2.5, 0.1, 1.0 / 3.0, 123456.789, 1e-7, 9.96, 1e21, 5e-324, kInf, -kInf,
                   kNaN, kNegNaN})
    for (int p : {0, 1, 2, 3, 6, 7, 10, 17}) {
      std::ostringstream os;
      os.precision(p);
      os << v;
      EXPECT_EQ(num::significant(v, p), os.str()) << v << " at precision " << p;
    }
}

TEST(NumberFormat, SignificantUnsignedNanSpellsEveryNanAlike) {
  EXPECT_EQ(num::significant_unsigned_nan(kNaN, 6), "nan");
  EXPECT_EQ(num::significant_unsigned_nan(kNegNaN, 6), "nan");
  EXPECT_EQ(num::significant_unsigned_nan(-kInf, 6), "-inf");
  EXPECT_EQ(num::significant_unsigned_nan(-0.0, 6), "-0");
  EXPECT_EQ(num::significant_unsigned_nan(1.0 / 3.0, 6), "0.333333");
  EXPECT_EQ(num::significant_unsigned_nan(6.02214076e23, 7), "6.022141e+23");
}

TEST(NumberFormat, FixedIsPrintfF) {
  EXPECT_EQ(num::fixed(2.5, 3), "2.500");
  EXPECT_EQ(num::fixed(0.25, 1), "0.2");
  EXPECT_EQ(num::fixed(0.35, 1), "0.3");  // 0.35 is 0.34999... in binary
  EXPECT_EQ(num::fixed(12.345, 0), "12");
  EXPECT_EQ(num::fixed(0.0, 1), "0.0");
  EXPECT_EQ(num::fixed(-0.0, 1), "-0.0");
  EXPECT_EQ(num::fixed(-0.0004, 3), "-0.000");
  EXPECT_EQ(num::fixed(1e-300, 3), "0.000");
  EXPECT_EQ(num::fixed(kInf, 3), "inf");
  EXPECT_EQ(num::fixed(kNegNaN, 3), "-nan");
  // Never truncated: 1e300 has 301 digits before the point.
  const std::string big = num::fixed(1e300, 2);
  EXPECT_EQ(big.size(), 304u);
  EXPECT_EQ(big.substr(0, 5), "10000");
  EXPECT_EQ(big.substr(big.size() - 3), ".00");
}

TEST(NumberFormat, FixedSignedAlwaysWritesASign) {
  EXPECT_EQ(num::fixed_signed(0.5, 4), "+0.5000");
  EXPECT_EQ(num::fixed_signed(-0.25, 4), "-0.2500");
  EXPECT_EQ(num::fixed_signed(0.0, 4), "+0.0000");
  EXPECT_EQ(num::fixed_signed(-0.0, 4), "-0.0000");
  EXPECT_EQ(num::fixed_signed(kInf, 4), "+inf");
  EXPECT_EQ(num::fixed_signed(kNaN, 4), "+nan");
}

TEST(NumberFormat, FixedTrimmedDropsTrailingZerosAndNegativeZero) {
  EXPECT_EQ(num::fixed_trimmed(12.5, 2), "12.5");
  EXPECT_EQ(num::fixed_trimmed(3.0, 2), "3");
  EXPECT_EQ(num::fixed_trimmed(-0.25, 2), "-0.25");
  EXPECT_EQ(num::fixed_trimmed(100.0, 2), "100");
  EXPECT_EQ(num::fixed_trimmed(0.005, 2), "0.01");  // 0.005 is 0.005000000000000000104 in binary
  EXPECT_EQ(num::fixed_trimmed(0.0, 2), "0");
  EXPECT_EQ(num::fixed_trimmed(-0.0, 2), "0");
  EXPECT_EQ(num::fixed_trimmed(-0.001, 2), "0");
  EXPECT_EQ(num::fixed_trimmed(1e6, 2), "1000000");
  EXPECT_EQ(num::fixed_trimmed(kInf, 2), "inf");
  EXPECT_EQ(num::fixed_trimmed(kNaN, 2), "nan");
}

TEST(NumberFormat, ReadableSwitchesToExponentOutsideMilliToMillion) {
  EXPECT_EQ(num::readable(1234.5678, 4), "1235");
  EXPECT_EQ(num::readable(0.5, 4), "0.5000");
  EXPECT_EQ(num::readable(999999.0, 4), "999999");
  EXPECT_EQ(num::readable(0.001, 3), "0.00100");
  EXPECT_EQ(num::readable(9.9996, 4), "10.000");  // digits from the unrounded magnitude
  EXPECT_EQ(num::readable(1.5e-4, 3), "1.50e-04");
  EXPECT_EQ(num::readable(2e6, 4), "2.000e+06");
  EXPECT_EQ(num::readable(-1e300, 4), "-1.000e+300");
  EXPECT_EQ(num::readable(5e-324, 2), "4.9e-324");
  EXPECT_EQ(num::readable(0.0, 4), "0");
  EXPECT_EQ(num::readable(-0.0, 4), "0");
  EXPECT_EQ(num::readable(kNaN, 4), "n/a");
  EXPECT_EQ(num::readable(kNegNaN, 4), "n/a");
  EXPECT_EQ(num::readable(kInf, 4), "inf");
  EXPECT_EQ(num::readable(-kInf, 4), "-inf");
  // Digits are clamped to 1..12.
  EXPECT_EQ(num::readable(2.5, 0), "2");
  EXPECT_EQ(num::readable(1.0 / 3.0, 20), "0.333333333333");
}

TEST(NumberFormat, ReadableTrimmedDropsZerosOnlyInFixedNotation) {
  EXPECT_EQ(num::readable_trimmed(10.0, 3), "10");
  EXPECT_EQ(num::readable_trimmed(2.5, 3), "2.5");
  EXPECT_EQ(num::readable_trimmed(0.125, 3), "0.125");
  EXPECT_EQ(num::readable_trimmed(2e6, 3), "2.00e+06");
  EXPECT_EQ(num::readable_trimmed(1e-4, 3), "1.00e-04");
  EXPECT_EQ(num::readable_trimmed(-0.0, 3), "0");
  EXPECT_EQ(num::readable_trimmed(kNaN, 3), "n/a");
  EXPECT_EQ(num::readable_trimmed(-kInf, 3), "-inf");
}

TEST(NumberFormat, ReadableIntervalNeedsBothBoundsFinite) {
  EXPECT_EQ(num::readable_interval(2.0, 1.0, 3.0, 3), "2.00 [1.00, 3.00]");
  EXPECT_EQ(num::readable_interval(1234.56, -0.0, 2e6, 4), "1235 [0, 2.000e+06]");
  EXPECT_EQ(num::readable_interval(2.0, kNaN, 3.0, 3), "2.00");
  EXPECT_EQ(num::readable_interval(2.0, 1.0, kInf, 3), "2.00");
  EXPECT_EQ(num::readable_interval(kNaN, 1.0, 3.0, 3), "n/a [1.00, 3.00]");
}

TEST(NumberFormat, AxisTickHasTheDecimalsOfTheStep) {
  EXPECT_EQ(num::axis_tick(2.5, 2.5), "2.5");
  EXPECT_EQ(num::axis_tick(40.0, 20.0), "40");
  EXPECT_EQ(num::axis_tick(0.1 * 3.0, 0.1), "0.3");
  EXPECT_EQ(num::axis_tick(0.25, 0.05), "0.25");
  EXPECT_EQ(num::axis_tick(1.0, 0.25), "1.00");
  EXPECT_EQ(num::axis_tick(0.0, 0.5), "0");
  EXPECT_EQ(num::axis_tick(-0.0, 0.5), "0");
  EXPECT_EQ(num::axis_tick(-0.0, 1.0), "0");
  EXPECT_EQ(num::axis_tick(-0.01, 0.1), "0");  // rounds to "-0.0": all zeros
  EXPECT_EQ(num::axis_tick(2e6, 1e6), "2e+06");
  EXPECT_EQ(num::axis_tick(3e-5, 1e-5), "3e-05");
  EXPECT_EQ(num::axis_tick(0.0, 1e-5), "0");  // "0.00000": all zeros
  EXPECT_EQ(num::axis_tick(7.0, 0.0), "7");   // step not positive: |value|
  EXPECT_EQ(num::axis_tick(0.0, -1.0), "0");  // ... 1 for 0
  EXPECT_EQ(num::axis_tick(1.5, kNaN), "1.5");
  EXPECT_EQ(num::axis_tick(kNaN, 1.0), "");
  EXPECT_EQ(num::axis_tick(kInf, 1.0), "");
}

}  // namespace
