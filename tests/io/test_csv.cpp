#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>

#include "terrafit/error.h"
#include "terrafit/io/csv.h"

using terrafit::InputError;
using terrafit::io::parse_curve_csv;

namespace {
// Expects parse to throw InputError whose message contains every fragment.
void expect_error(const std::string& text, std::initializer_list<std::string> fragments) {
  try {
    parse_curve_csv(text, "data.csv");
    FAIL() << "no error for:\n" << text;
  } catch (const InputError& e) {
    const std::string msg = e.what();
    for (const auto& f : fragments) EXPECT_NE(msg.find(f), std::string::npos) << "message: " << msg << "\nmissing: " << f;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << "error must be one line: " << msg;
  }
}
}  // namespace

TEST(CsvReader, ConvertsHeaderUnitsToSi) {
  auto rec = parse_curve_csv("depth_mm,force_kN,pressure_kPa\n1,0.5,10\n2,1.5,20\n3,2.5,30\n", "x.csv");
  ASSERT_EQ(rec.replicates.size(), 1u);
  const auto& c = rec.combined;
  ASSERT_EQ(c.size(), 3u);
  EXPECT_DOUBLE_EQ(c.depth_m[1], 0.002);
  EXPECT_DOUBLE_EQ(c.force_N[2], 2500.0);
  EXPECT_DOUBLE_EQ(c.pressure_Pa[0], 10000.0);
}

TEST(CsvReader, ReadsSemicolonExportsWithDecimalCommasAndTabSeparatedFiles) {
  // A spreadsheet in a locale whose decimal mark is the comma writes ';' between cells.
  auto semi = parse_curve_csv("# foot: circular\nDepth [mm];Force [N]\n1,5;0,25\n2;1\n3,0;2,5\n", "x.csv");
  ASSERT_EQ(semi.combined.size(), 3u);
  EXPECT_DOUBLE_EQ(semi.combined.depth_m[0], 0.0015);
  EXPECT_DOUBLE_EQ(semi.combined.force_N[0], 0.25);
  EXPECT_DOUBLE_EQ(semi.combined.force_N[2], 2.5);
  auto tab = parse_curve_csv("depth_mm\tforce_N\n1\t0.5\n2\t1.5\n3\t2.5\n", "x.csv");
  ASSERT_EQ(tab.combined.size(), 3u);
  EXPECT_DOUBLE_EQ(tab.combined.depth_m[2], 0.003);
  EXPECT_DOUBLE_EQ(tab.combined.force_N[1], 1.5);
  // A comma header keeps the comma as the delimiter: "1,5" is then two cells, not a number.
  EXPECT_THROW(parse_curve_csv("depth_mm,force_N,sd_N\n1,5\n2,6\n3,7\n", "x.csv"), InputError);
}

TEST(CsvReader, TensionPositiveCurvesAreReadCompressionPositiveWithAWarning) {
  auto rec = parse_curve_csv("depth_mm,force_N\n1,0.1\n2,-1\n3,-2\n4,-4\n", "x.csv");
  EXPECT_DOUBLE_EQ(rec.combined.force_N[0], -0.1);
  EXPECT_DOUBLE_EQ(rec.combined.force_N[3], 4.0);
  ASSERT_EQ(rec.warnings.size(), 1u);
  EXPECT_NE(rec.warnings[0].find("tension-positive"), std::string::npos) << rec.warnings[0];
  // Depths all <= 0 are a position along +z up, with the force of a DEM wall along +z: both turned.
  auto dem = parse_curve_csv("z_mm,force_N\n0,0\n-1,-1\n-2,-2\n-3,-4\n", "x.csv");
  EXPECT_DOUBLE_EQ(dem.combined.depth_m[3], 0.003);
  EXPECT_DOUBLE_EQ(dem.combined.force_N[3], 4.0);
  EXPECT_EQ(dem.warnings.size(), 2u);
  // A compression-positive curve with a negative reading near the surface (noise) is left as it is.
  auto pos = parse_curve_csv("depth_mm,force_N\n1,-0.1\n2,1\n3,2\n4,4\n", "x.csv");
  EXPECT_DOUBLE_EQ(pos.combined.force_N[0], -0.1);
  EXPECT_TRUE(pos.warnings.empty());
}

TEST(CsvReader, AMeanAndSdFileKeepsHowManyRunsItCombines) {
  // The writer's `# n_replicates:` of a combined curve is read back: the SD of the mean is sd / sqrt(n).
  auto rec = parse_curve_csv("# n_replicates: 5\ndepth_mm,force_N,sd_N\n1,1,0.1\n2,2,0.2\n3,3,0.3\n", "x.csv");
  EXPECT_EQ(rec.combined.n_replicates, 5);
  EXPECT_EQ(rec.combined.sd_N.size(), 3u);
  EXPECT_EQ(parse_curve_csv("# repeats: 3\ndepth_mm,force_N\n1,1\n2,2\n3,3\n", "x.csv").combined.n_replicates, 3);
  // With the runs themselves in the file, their number counts.
  auto runs = parse_curve_csv("# n_replicates: 9\nrun,depth_mm,force_N\na,1,1\na,2,2\na,3,3\nb,1,1\nb,2,2\nb,3,3\n",
                              "x.csv");
  EXPECT_EQ(runs.combined.n_replicates, 2);
  expect_error("# n_replicates: five\ndepth_mm,force_N\n1,1\n2,2\n3,3\n", {"data.csv:1", "n_replicates", "five"});
  expect_error("# n_replicates: 0\ndepth_mm,force_N\n1,1\n2,2\n3,3\n", {"data.csv:1", ">= 1"});
}

TEST(CsvReader, AcceptsBomCrlfAndMetadataComments) {
  const std::string text = "\xEF\xBB\xBF# foot: circular\r\n# medium: quartz-sand-2\r\n# speed_m_per_s: 0.002\r\n"
                           "# operator: ann\r\nsinkage_m,force_N,time_s\r\n0.001,1,0\r\n0.002,2,1\r\n0.003,3,2\r\n";
  auto rec = parse_curve_csv(text, "x.csv");
  EXPECT_EQ(rec.combined.meta.foot, "circular");
  EXPECT_EQ(rec.combined.meta.medium, "quartz-sand-2");
  EXPECT_DOUBLE_EQ(rec.combined.meta.speed_m_per_s, 0.002);
  EXPECT_EQ(rec.combined.meta.extra.at("operator"), "ann");
  EXPECT_EQ(rec.combined.size(), 3u);
}

TEST(CsvReader, ReadsTheContainerMetadataInMetresAndWritesItBack) {
  const std::string text = "# bed_depth_m: 0.0274\n# container_width_m: 0.04\n# bulk_density_kg_m3: 1594.5\n"
                           "depth_m,force_N\n0.001,1\n0.002,2\n0.003,3\n";
  const auto rec = parse_curve_csv(text, "x.csv");
  EXPECT_DOUBLE_EQ(rec.combined.meta.bed_depth_m, 0.0274);
  EXPECT_DOUBLE_EQ(rec.combined.meta.container_width_m, 0.04);
  EXPECT_DOUBLE_EQ(rec.combined.meta.bulk_density_kg_m3, 1594.5);
  EXPECT_TRUE(rec.combined.meta.extra.empty());
  namespace fs = std::filesystem;
  const fs::path path = fs::temp_directory_path() / "terrafit_io_container.csv";
  terrafit::io::write_curve_csv(path.string(), rec.combined);
  const auto back = terrafit::io::read_curve_csv(path.string());
  EXPECT_DOUBLE_EQ(back.combined.meta.bed_depth_m, 0.0274);
  EXPECT_DOUBLE_EQ(back.combined.meta.container_width_m, 0.04);
  EXPECT_DOUBLE_EQ(back.combined.meta.bulk_density_kg_m3, 1594.5);
  fs::remove(path);
}

TEST(CsvReader, MetadataKeysCarryTheirUnitAndAreStoredInSi) {
  const std::string text = "# speed_mm_per_min: 120\n# bed_depth_mm: 120\n# container_width_cm: 30\n"
                           "depth_m,force_N\n0.001,1\n0.002,2\n0.003,3\n";
  const auto rec = parse_curve_csv(text, "x.csv");
  EXPECT_NEAR(rec.combined.meta.speed_m_per_s, 0.002, 1e-15);  // 120 mm/min, the paper's units
  EXPECT_NEAR(rec.combined.meta.bed_depth_m, 0.12, 1e-15);
  EXPECT_NEAR(rec.combined.meta.container_width_m, 0.30, 1e-15);
  const auto dense = parse_curve_csv("# bulk_density_g_cm3: 1.59\ndepth_m,force_N\n0.001,1\n0.002,2\n0.003,3\n", "x.csv");
  EXPECT_NEAR(dense.combined.meta.bulk_density_kg_m3, 1590.0, 1e-9);  // g/cm^3, a lab's usual unit
  expect_error("# bulk_density_lb_ft3: 99\ndepth_mm,force_N\n1,1\n2,2\n3,3\n", {"unknown unit 'lb_ft3'", "g_cm3, kg_m3"});
  expect_error("# bed_depth_in: 5\ndepth_mm,force_N\n1,1\n2,2\n3,3\n", {"data.csv:1", "unknown unit 'in'", "cm, m, mm"});
  expect_error("# speed_km_per_h: 1\ndepth_mm,force_N\n1,1\n2,2\n3,3\n", {"unknown unit 'km_per_h'", "mm_per_min"});
  const auto other = parse_curve_csv("# speed_profile: constant\ndepth_m,force_N\n0.001,1\n0.002,2\n0.003,3\n", "x.csv");
  EXPECT_EQ(other.combined.meta.extra.at("speed_profile"), "constant");  // not a speed: kept verbatim
}

TEST(CsvReader, LongFormReplicatesCombineToMeanAndSampleSd) {
  // Three replicates F = k z with k = 1, 2, 3 on the same grid: mean 2z, sample SD z.
  std::string text = "trial,depth_m,force_N\n";
  for (int r = 1; r <= 3; ++r)
    for (int i = 1; i <= 5; ++i) text += "t" + std::to_string(r) + "," + std::to_string(0.01 * i) + "," +
                                          std::to_string(r * 0.01 * i) + "\n";
  auto rec = parse_curve_csv(text, "x.csv");
  ASSERT_EQ(rec.replicates.size(), 3u);
  EXPECT_EQ(rec.replicates[2].replicate, "t3");
  const auto& c = rec.combined;
  EXPECT_EQ(c.n_replicates, 3);
  ASSERT_TRUE(c.has_sd());
  for (std::size_t i = 0; i < c.size(); ++i) {
    EXPECT_NEAR(c.force_N[i], 2.0 * c.depth_m[i], 1e-12);
    EXPECT_NEAR(c.sd_N[i], c.depth_m[i], 1e-12);
  }
}

TEST(CsvReader, LongFormReadsAForceColumnWhoseNameCarriesASuffix) {
  // Found by tools/fuzz: `force_N_mean` beside a trial column was dropped, leaving replicates without force.
  auto rec = parse_curve_csv("trial,depth_mm,force_N_mean\n1,1,1\n1,2,2\n1,3,3\n2,1,3\n2,2,4\n2,3,5\n", "x.csv");
  ASSERT_EQ(rec.replicates.size(), 2u);
  for (const auto& c : rec.replicates) {
    ASSERT_TRUE(c.has_force());
    EXPECT_NO_THROW(c.validate());
  }
  EXPECT_DOUBLE_EQ(rec.replicates[1].force_N[2], 5.0);
  ASSERT_TRUE(rec.combined.has_force());
  EXPECT_NEAR(rec.combined.force_N.back(), 4.0, 1e-12);
}

TEST(CsvReader, SeveralForceColumnsAreReplicates) {
  auto rec = parse_curve_csv("depth_mm,force_N_1,force_N_2\n1,1,3\n2,2,4\n3,3,5\n", "x.csv");
  ASSERT_EQ(rec.replicates.size(), 2u);
  EXPECT_NEAR(rec.combined.force_N[1], 3.0, 1e-12);
  EXPECT_NEAR(rec.combined.sd_N[1], std::sqrt(2.0), 1e-12);
}

TEST(CsvReader, UnloadingTailIsCutWithWarning) {
  auto rec = parse_curve_csv("depth_mm,force_N\n1,1\n2,2\n3,3\n2.5,1\n2,0\n", "x.csv");
  EXPECT_EQ(rec.combined.size(), 3u);
  ASSERT_EQ(rec.warnings.size(), 1u);
  EXPECT_NE(rec.warnings[0].find("unloading"), std::string::npos);
}

TEST(CsvReader, RepeatedDepthsAreAveraged) {
  auto rec = parse_curve_csv("depth_mm,force_N\n1,1\n2,2\n2,4\n2,6\n3,3\n", "x.csv");
  ASSERT_EQ(rec.combined.size(), 3u);
  EXPECT_DOUBLE_EQ(rec.combined.force_N[1], 4.0);
  EXPECT_FALSE(rec.warnings.empty());
}

TEST(CsvReader, ConstantExtraColumnsBecomeMetadata) {
  auto rec = parse_curve_csv("trial,plate_diameter_m,sinkage_m,force_N\na,0.06,0.001,1\na,0.06,0.002,2\na,0.06,0.003,3\n"
                             "b,0.1,0.001,1\nb,0.1,0.002,2\nb,0.1,0.003,3\n", "x.csv");
  ASSERT_EQ(rec.replicates.size(), 2u);
  EXPECT_EQ(rec.replicates[0].meta.extra.at("plate_diameter_m"), "0.06");
  EXPECT_EQ(rec.replicates[1].meta.extra.at("plate_diameter_m"), "0.1");
}

TEST(CsvReaderErrors, NameFileLineColumnExpectedAndFound) {
  expect_error("depth_mm,force_N\n1,1\n2,abc\n3,3\n", {"data.csv:3", "force_N", "expected a number", "abc"});
  expect_error("depth_mm,force_N\n1,1\n2,nan\n3,3\n", {"data.csv:3", "finite"});
  expect_error("depth_mm,force_N\n1,1\n2,inf\n3,3\n", {"data.csv:3", "finite"});
  // A negative depth among positive ones, 2 mm above the surface with the force rising: not pre-contact,
  // not jitter (the cells' 0.1 mm resolution makes the tolerance 0.3 mm), not an unloading.
  expect_error("depth_mm,force_N\n1.0,1\n-2.0,2\n3.0,3\n",
               {"data.csv:3", "depth_mm", "falls to -0.002 m after 0.001 m", "force does not fall"});
  expect_error("depth_in,force_N\n1,1\n", {"data.csv:1", "depth_in", "unknown unit 'in'", "mm"});
  expect_error("depth_mm,force_lbf\n1,1\n", {"unknown unit 'lbf'"});
  expect_error("1,2\n3,4\n", {"missing header"});
  expect_error("time_s,force_N\n1,2\n", {"no depth column"});
  expect_error("depth_mm,time_s\n1,2\n", {"no force or pressure column"});
  expect_error("", {"empty file"});
  expect_error("# foot: x\n", {"empty file"});
  expect_error("depth_mm,force_N\n", {"no data rows"});
  expect_error("depth_mm,force_N\n1,1\n2,2\n", {"at least 3 points", "found 2"});
  expect_error("depth_mm,force_N\n1.0,1\n3.0,2\n2.0,2\n4.0,4\n",
               {"data.csv:4", "falls to 0.002 m after 0.003 m", "tolerance 0.0003 m"});
  expect_error("depth_mm,force_N\n1\n", {"data.csv:2", "expected 2 cells"});
  expect_error("# foot: x\n# bed_depth_m: deep\ndepth_mm,force_N\n1,1\n2,2\n3,3\n",
               {"data.csv:2", "bed_depth_m", "non-negative bed depth in m", "deep"});
  expect_error("# container_width_m: -0.05\ndepth_mm,force_N\n1,1\n2,2\n3,3\n", {"data.csv:1", "container_width_m", "-0.05"});
}

TEST(CsvReaderErrors, RandomBytesNeverCrash) {
  std::mt19937 rng(42);
  const std::string valid = "# foot: circular\ntrial,depth_mm,force_N,sd_N\na,1,1,0.1\na,2,2,0.1\na,3,3,0.1\nb,1,2,0.2\nb,2,3,0.1\nb,3,4,0.3\n";
  int parsed = 0, rejected = 0;
  for (int iter = 0; iter < 3000; ++iter) {
    std::string s = valid;
    const int edits = 1 + static_cast<int>(rng() % 6);
    for (int e = 0; e < edits; ++e) {
      const std::size_t pos = rng() % (s.size() + 1);
      switch (rng() % 3) {
        case 0: s.insert(s.begin() + static_cast<long>(pos), static_cast<char>(rng() % 256)); break;
        case 1: if (pos < s.size()) s.erase(pos, 1); break;
        default: if (pos < s.size()) s[pos] = static_cast<char>(rng() % 256); break;
      }
    }
    if (iter % 10 == 0) { s.resize(rng() % 64); for (char& c : s) c = static_cast<char>(rng() % 256); }
    try {
      auto rec = parse_curve_csv(s, "fuzz.csv");
      rec.combined.validate();
      ++parsed;
    } catch (const InputError&) {
      ++rejected;
    }
  }
  EXPECT_GT(parsed, 0);
  EXPECT_GT(rejected, 0);
}

TEST(CsvWriter, RoundTripsAndWritesAtomically) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / "terrafit_io_test";
  fs::create_directories(dir);
  terrafit::Curve c;
  c.depth_m = {0.001, 0.002, 0.003};
  c.force_N = {1.25, 2.5, 3.75};
  c.sd_N = {0.1, 0.2, 0.3};
  c.meta.foot = "circular";
  c.meta.extra["seed"] = "7";
  c.n_replicates = 5;  // a mean of five runs: written as `# n_replicates: 5` and read back
  const std::string path = (dir / "c.csv").string();
  terrafit::io::write_curve_csv(path, c);
  auto rec = terrafit::io::read_curve_csv(path);
  EXPECT_EQ(rec.combined.n_replicates, 5);
  EXPECT_EQ(rec.combined.meta.extra.count("n_replicates"), 0u);
  EXPECT_EQ(rec.combined.depth_m, c.depth_m);
  EXPECT_EQ(rec.combined.force_N, c.force_N);
  EXPECT_EQ(rec.combined.sd_N, c.sd_N);
  EXPECT_EQ(rec.combined.meta.foot, "circular");
  EXPECT_EQ(rec.combined.meta.extra.at("seed"), "7");
  for (const auto& entry : fs::directory_iterator(dir))
    EXPECT_EQ(entry.path().filename().string().find(".tmp"), std::string::npos);
  EXPECT_THROW(terrafit::io::write_curve_csv((dir / "missing" / "c.csv").string(), c), InputError);
  EXPECT_FALSE(fs::exists(dir / "missing"));
  terrafit::Curve bad = c;
  bad.depth_m[1] = 0.0005;
  const std::string bad_path = (dir / "bad.csv").string();
  EXPECT_THROW(terrafit::io::write_curve_csv(bad_path, bad), InputError);
  EXPECT_FALSE(fs::exists(bad_path));
}

TEST(CsvReader, ReadsBundledPaperCurves) {
  auto rec = terrafit::io::read_curve_csv(std::string(TERRAFIT_SOURCE_DIR) + "/test_data/han2020/circular_quartz-sand-2.csv");
  EXPECT_EQ(rec.replicates.size(), 5u);
  EXPECT_EQ(rec.combined.meta.foot, "circular");
  EXPECT_GT(rec.combined.size(), 200u);
  EXPECT_NEAR(rec.combined.depth_m.back(), 0.06, 0.0003);
}

TEST(CsvReaderErrors, ReplicatesTooLargeToCombineAreRefusedNotReturnedWithAnInfiniteSd) {
  // Found by fuzz_curve_csv: a force of 9.4e307 N beside 0.94 N overflowed the squared deviation, and the
  // combined curve carried an infinite SD. Scaled sums now give the finite SD; beyond the largest double the
  // reader refuses the file with a one-line error.
  std::string text = "replicate,depth_m,force_N\n";
  for (int r = 1; r <= 2; ++r)
    for (int i = 1; i <= 4; ++i)
      text += std::to_string(r) + "," + std::to_string(0.001 * i) + "," +
              (r == 2 && i == 1 ? std::string("0.94322865951e308") : std::to_string(0.9 * i)) + "\n";
  const auto rec = terrafit::io::parse_curve_csv(text, "big.csv");
  ASSERT_EQ(rec.replicates.size(), 2u);
  EXPECT_TRUE(std::isfinite(rec.combined.sd_N.front()));
  EXPECT_NEAR(rec.combined.sd_N.front() / 0.94322865951e308, std::sqrt(0.5), 1e-9);
  EXPECT_NO_THROW(rec.combined.validate("big.csv"));
  // +-1.7e308 (one replicate each way): the SD, 2.4e308, exceeds the largest double: refused, one line. (The
  // reader turns an all-negative recording positive, so this is combine_replicates' own guard.)
  terrafit::Curve up, down;
  for (int i = 1; i <= 3; ++i) {
    up.depth_m.push_back(0.001 * i);
    up.force_N.push_back(1.7e308);
    down.depth_m.push_back(0.001 * i);
    down.force_N.push_back(-1.7e308);
  }
  try {
    terrafit::combine_replicates({up, down});
    FAIL() << "expected an InputError";
  } catch (const terrafit::InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("too large to combine"), std::string::npos) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  }
}
