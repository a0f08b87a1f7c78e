// Validation on measured plate-sinkage curves (../shared/data/pavlov-2022, CMU, MIT licence), read in place and
// never copied into the project. Skipped when the folder is absent. Bernstein-Goriatchkin per trial, Bekker
// across the three plate sizes; the results must be finite, converged and carry uncertainties, and an odd sign
// (negative k_c) must be reported, not hidden.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <iostream>
#include <map>
#include <sstream>

#include "terrafit/calibration/fit.h"
#include "terrafit/io/csv.h"

namespace tc = terrafit::calibration;

namespace {

std::string pavlov_dir() { return std::string(TERRAFIT_SHARED_DIR) + "/data/pavlov-2022"; }

// trial -> plate_diameter_m, read from the raw CSV (the curve reader ignores extra columns).
std::map<std::string, double> plate_diameters(const std::string& path) {
  std::istringstream in(terrafit::io::read_file(path));
  std::string line;
  std::getline(in, line);
  std::vector<std::string> head;
  std::stringstream hs(line);
  for (std::string c; std::getline(hs, c, ',');) head.push_back(c);
  const auto col = [&](const std::string& n) {
    return static_cast<std::size_t>(std::find(head.begin(), head.end(), n) - head.begin());
  };
  const std::size_t it = col("trial"), id = col("plate_diameter_m");
  std::map<std::string, double> out;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream ls(line);
    for (std::string c; std::getline(ls, c, ',');) cells.push_back(c);
    if (cells.size() > std::max(it, id)) out[cells[it]] = std::stod(cells[id]);
  }
  return out;
}

}  // namespace

TEST(CalibrationValidation, PavlovPlateSinkageBernsteinPerTrialAndBekkerAcrossPlates) {
  if (!std::filesystem::exists(pavlov_dir())) GTEST_SKIP() << pavlov_dir() << " absent";
  for (const char* box : {"large", "small"}) {
    const std::string path = pavlov_dir() + "/pavlov_cmu_plate_sinkage_" + box + "_box.csv";
    const auto rec = terrafit::io::read_curve_csv(path);
    const auto diam = plate_diameters(path);
    ASSERT_EQ(rec.replicates.size(), 9u);
    std::vector<double> widths;
    for (const auto& c : rec.replicates) {
      ASSERT_TRUE(diam.count(c.replicate)) << c.replicate;
      terrafit::geometry::Foot plate;
      plate.shape = terrafit::geometry::FootShape::kCircular;
      plate.radius_m = diam.at(c.replicate) / 2;
      plate.thickness_m = 0.01;
      widths.push_back(plate.radius_m);  // Bekker's b of a circular plate: its radius
      const tc::FitResult f = tc::fit_pressure_sinkage(c, plate);
      SCOPED_TRACE(std::string(box) + " " + c.replicate);
      EXPECT_TRUE(f.statistics.converged) << f.full_report();
      EXPECT_TRUE(f.usable()) << f.full_report();
      for (const auto& p : f.parameters) {
        EXPECT_TRUE(std::isfinite(p.value));
        EXPECT_TRUE(std::isfinite(p.stderr_) && p.stderr_ > 0);
      }
      EXPECT_GT(f.value("n"), 0.8);  // the source reports n ~ 1.46 for this sand
      EXPECT_LT(f.value("n"), 2.2);
      std::cout << "[pavlov " << box << "] " << f.brief_report();
    }
    const tc::FitResult b = tc::fit_bekker(rec.replicates, widths);
    std::cout << "[pavlov " << box << " Bekker]\n" << b.full_report();
    EXPECT_TRUE(b.statistics.converged) << b.full_report();
    for (const auto& p : b.parameters) {
      EXPECT_TRUE(std::isfinite(p.value)) << p.name;
      EXPECT_TRUE(std::isfinite(p.stderr_)) << p.name;
    }
    const bool warned = std::any_of(b.warnings.begin(), b.warnings.end(), [](const std::string& w) {
      return w.find("k_c") != std::string::npos && w.find("negative") != std::string::npos;
    });
    EXPECT_EQ(warned, b.value("k_c") < 0) << "a negative k_c must be reported";
    EXPECT_EQ(b.group_names.size(), 9u);
  }
}
