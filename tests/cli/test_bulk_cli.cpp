// `terrafit bulk-test` refuses bad input before any run: exit 2, one line on stderr, nothing written.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "cli_run.h"

using terrafit::test::run_cli;
using terrafit::test::scratch;

namespace {
std::size_t lines(const std::string& s) { return static_cast<std::size_t>(std::count(s.begin(), s.end(), '\n')); }
}  // namespace

TEST(BulkTestCli, UnknownMethodExitsTwoWithOneLine) {
  const auto out = scratch("bulk", "unknown_method");
  const auto r = run_cli("bulk", "bulk-test --sand quartz-sand-3 --method pile --out " + out.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(lines(r.err), 1u) << r.err;
  EXPECT_NE(r.err.find("drawing-plate"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST(BulkTestCli, ZeroReplicatesExitsTwoWithOneLine) {
  const auto out = scratch("bulk", "zero_replicates");
  const auto r =
      run_cli("bulk", "bulk-test --sand quartz-sand-3 --method drawing-plate --replicates 0 --out " + out.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(lines(r.err), 1u) << r.err;
  EXPECT_NE(r.err.find("replicates"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST(BulkTestCli, UnknownSandExitsTwoWithOneLine) {
  const auto r = run_cli("bulk", "bulk-test --sand quartz-sand-9 --method funnel");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(lines(r.err), 1u) << r.err;
}

TEST(CalibrateDemCli, ARangeWithOneValueExitsTwoWithOneLineAndWritesNothing) {
  const auto out = scratch("bulk", "calibrate_range");
  const auto r = run_cli("bulk", "calibrate-dem --sand quartz-sand-3 --static-range 0.5 --out " + out.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(lines(r.err), 1u) << r.err;
  EXPECT_NE(r.err.find("LO,HI"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST(CalibrateDemCli, TheDensityMethodIsRefusedForItGivesNoAngle) {
  const auto out = scratch("bulk", "calibrate_density");
  const auto r = run_cli("bulk", "calibrate-dem --sand quartz-sand-3 --method density --out " + out.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(lines(r.err), 1u) << r.err;
  EXPECT_NE(r.err.find("no angle"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(out));
}
