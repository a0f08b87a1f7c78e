// Study results in the comparison report (--study): the pages, the conclusions they turn from "not testable"
// into yes / no / partly, and the refusal of bad study files. Fixtures: tests/report/data/ (synthetic).
#include <gtest/gtest.h>

#include <filesystem>

#include "terrafit/error.h"
#include "terrafit/io/csv.h"
#include "terrafit/io/json_input.h"
#include "terrafit/report/report.h"

namespace rep = terrafit::report;
using nlohmann::json;

namespace {

const std::string kFixtures = std::string(TERRAFIT_SOURCE_DIR) + "/tests/report/data/";
const std::string kCurve = std::string(TERRAFIT_SOURCE_DIR) + "/test_data/han2020/circular_quartz-sand-2.csv";

json fixture(const std::string& file) { return terrafit::io::read_json_file(kFixtures + file); }

// A study document of the given kind and verdict, from the fixtures.
rep::StudyDocument study(const std::string& file, const std::string& verdict = {}) {
  json d = fixture(file);
  if (!verdict.empty()) d["conclusion"]["verdict"] = verdict;
  return rep::study_document(d, file);
}

// A bulk test of a sand with the given mean angle and density (3 beds, SD 0.5 deg and 5 kg/m^3).
rep::StudyDocument bulk(int sand, double angle, double density) {
  json d = fixture("bulk_sand1.json");
  d["sand"] = "quartz-sand-" + std::to_string(sand);
  for (auto [key, mean, half] :
       {std::tuple{"angle_deg", angle, 1.242}, std::tuple{"bulk_density_kg_m3", density, 12.42}}) {
    d[key]["mean"] = mean;
    d[key]["t95_lo"] = mean - half;
    d[key]["t95_hi"] = mean + half;
  }
  return rep::study_document(d, "bulk_sand" + std::to_string(sand) + ".json");
}

rep::Report report_with(std::vector<rep::StudyDocument> studies) {
  rep::ReportInput in;
  in.curves.push_back(terrafit::io::read_curve_csv(kCurve));
  in.studies = std::move(studies);
  return rep::build_comparison_report(in);
}

const json& conclusion(const rep::Report& r, const std::string& id) {
  for (const auto& c : r.json["conclusions"])
    if (c["id"] == id) return c;
  static const json none;
  ADD_FAILURE() << "no conclusion " << id;
  return none;
}

std::string verdict(const rep::Report& r, const std::string& id) {
  return conclusion(r, id)["verdict"].get<std::string>();
}

std::string evidence(const rep::Report& r, const std::string& id) {
  return conclusion(r, id)["evidence"].get<std::string>();
}

bool has(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// The one-line message of a bad document.
std::string refusal(const json& d, const std::string& name = "bad.json") {
  try {
    rep::study_document(d, name);
  } catch (const terrafit::InputError& e) {
    return e.what();
  }
  return "(accepted)";
}

}  // namespace

TEST(ReportStudies, WithoutStudiesTheStudyRowsStayNotTestable) {
  const rep::Report r = report_with({});
  EXPECT_EQ(verdict(r, "finer-sand-denser"), "not testable");
  EXPECT_EQ(verdict(r, "shape-and-compaction"), "not testable");
  EXPECT_FALSE(r.json.contains("studies"));
}

TEST(ReportStudies, ShapeAndCompactionRowCombinesTheTwoStudiesVerdicts) {
  EXPECT_EQ(verdict(report_with({study("study_shape/study.json", "yes"),
                                 study("study_compaction/study.json", "yes")}),
                    "shape-and-compaction"),
            "yes");
  EXPECT_EQ(verdict(report_with(
                        {study("study_shape/study.json", "no"), study("study_compaction/study.json", "no")}),
                    "shape-and-compaction"),
            "no");
  const rep::Report r = report_with({study("study_shape/study.json"), study("study_compaction/study.json")});
  EXPECT_EQ(verdict(r, "shape-and-compaction"), "partly");  // shape yes, compaction partly (the fixtures)
  const json& n = conclusion(r, "shape-and-compaction")["numbers"];
  EXPECT_EQ(n["shape"]["verdict"], "yes");
  EXPECT_EQ(n["compaction"]["verdict"], "partly");
  EXPECT_TRUE(
      has(evidence(r, "shape-and-compaction"), "shape yes (study_shape/study.json: yes, synthetic fixture"));
}

TEST(ReportStudies, OneHalfGivenNamesTheTestedHalfAndKeepsTheOthersReason) {
  const rep::Report r = report_with({study("study_compaction/study.json")});
  EXPECT_EQ(verdict(r, "shape-and-compaction"), "partly");
  EXPECT_EQ(
      evidence(r, "shape-and-compaction"),
      "shape not tested: needs sphere-only DEM runs against irregular particles (`terrafit study shape`); "
      "compaction partly (study_compaction/study.json: partly, synthetic fixture: deep-third gap 1.0 N "
      "[0.6, 1.4] (p = 0.0009), its growth -0.3 N [-0.8, 0.2] (p = 0.93)).");
  const rep::Report s = report_with({study("study_shape/study.json", "no")});
  EXPECT_EQ(verdict(s, "shape-and-compaction"), "no");
  EXPECT_TRUE(has(evidence(s, "shape-and-compaction"), "compaction not tested: needs compacted-bed runs"));
}

TEST(ReportStudies, FinerSandDenserFollowsTheBulkTestsOfThreeSands) {
  // Table 2's direction: density falls, angle rises from sand 1 (finest) to sand 3.
  const rep::Report yes = report_with({bulk(1, 31.0, 1460), bulk(2, 32.0, 1400), bulk(3, 34.0, 1300)});
  EXPECT_EQ(verdict(yes, "finer-sand-denser"), "yes");
  const json& n = conclusion(yes, "finer-sand-denser")["numbers"];
  EXPECT_EQ(n["groups_tested"], 2);
  EXPECT_EQ(n["groups_holding"], 2);
  EXPECT_EQ(n["per_group"][0]["points"][2]["mean"].get<double>(), 1300.0);
  EXPECT_TRUE(
      has(evidence(yes, "finer-sand-denser"),
          "bulk density (drawing-plate, spheres, size scale 3.2): sand 1 / 2 / 3 = 1460 [1448, 1472] / "
          "1400 [1388, 1412] / 1300 [1288, 1312] kg/m^3, in the claimed order"));
  // Density rising with grain size between sands 2 and 3: the angle half holds, the density half does not.
  const rep::Report partly = report_with({bulk(1, 31.0, 1460), bulk(2, 32.0, 1400), bulk(3, 34.0, 1405)});
  EXPECT_EQ(verdict(partly, "finer-sand-denser"), "partly");
  EXPECT_TRUE(has(evidence(partly, "finer-sand-denser"),
                  "not in the claimed order (95 % intervals of sands 2-3 overlap)"));
  const rep::Report no = report_with({bulk(1, 34.0, 1300), bulk(3, 31.0, 1460)});
  EXPECT_EQ(verdict(no, "finer-sand-denser"), "no");
}

TEST(ReportStudies, BulkTestsThatDoNotPairUpLeaveTheRowNotTestableWithTheReason) {
  json funnel = fixture("bulk_sand2.json");
  funnel["method"] = "funnel";
  const rep::Report r = report_with({bulk(1, 31.0, 1460), rep::study_document(funnel, "funnel.json")});
  EXPECT_EQ(verdict(r, "finer-sand-denser"), "not testable");
  EXPECT_TRUE(has(evidence(r, "finer-sand-denser"),
                  "at least two sands by the same method, shape mix and size scale"));
}

TEST(ReportStudies, StudyPageShowsVerdictClaimMeansTestsRunsEngineAndChart) {
  const rep::Report r = report_with({rep::read_study_document(kFixtures + "study_speed/study.json")});
  const std::string html = r.page.render();
  const auto start = html.find("<h2>Study: intrusion speed");
  ASSERT_NE(start, std::string::npos);
  const std::string page = html.substr(start);
  EXPECT_TRUE(has(page, "<span class=\"badge good\">yes</span>The intrusion velocity does not affect"));
  EXPECT_TRUE(
      has(page, "no significant difference (F(2, 6) = 0.25, p = 0.79, omega^2 = 0); synthetic fixture"));
  EXPECT_TRUE(
      has(page, "Figure 5 (circular foot, quartz sand 1): speeds of 40, 80, 120, 160 and 200 mm/min"));
  EXPECT_TRUE(has(page, "This study&#39;s speeds are 3000, 6000, 12000 mm/min."));
  EXPECT_TRUE(has(page, "<td class=\"num\">1.100 [0.8516, 1.348]</td>"));  // v0.05: 1.0, 1.2, 1.1 N
  EXPECT_TRUE(has(page, "<td class=\"num\">0.79</td>"));  // p, 2 digits as the study writes it
  EXPECT_TRUE(has(page, "omega^2 = 0</td><td class=\"num\">n/a</td>"));
  EXPECT_TRUE(has(page, "runs: 9 runs (3 levels; 0 made by the last command, 9 from the study folder"));
  EXPECT_TRUE(has(page, "engine: terrafit thin DEM (terrafit-dem 0.1.0)"));
  EXPECT_TRUE(
      has(page,
          "resolution: circular foot at 0.25 scale, quartz-sand-2, spheres, size scale 2, box 50 x 50 "
          "mm, bed 30 mm, stroke 10 mm in 0.25 mm steps, 1234 bodies"));
  EXPECT_EQ(std::count(page.begin(), page.end(), '\n') > 0, true);
  EXPECT_TRUE(has(page, "<svg"));
  EXPECT_TRUE(has(page, ">v0.2</text>"));  // the curves' legend, from curves.csv
  const json& s = r.json["studies"][0];
  EXPECT_EQ(s["kind"], "speed");
  EXPECT_EQ(s["verdict"], "yes");
  EXPECT_EQ(s["study"]["levels"].size(), 3u);
}

TEST(ReportStudies, BulkTestPageShowsTheMeasuredValuesBesideTable2) {
  const rep::Report r = report_with({rep::read_study_document(kFixtures + "bulk_sand1.json")});
  const std::string html = r.page.render();
  const auto start = html.find("<h2>Bulk test: drawing-plate, quartz-sand-1");
  ASSERT_NE(start, std::string::npos);
  const std::string page = html.substr(start);
  EXPECT_TRUE(has(
      page, "bulk density 1464.44 / 1394.9 / 1294.59 kg/m^3, angle of stability 31.37 / 32.35 / 33.82 deg"));
  EXPECT_TRUE(has(page, "<td class=\"num\">29.00 +/- 0.500</td>"));
  EXPECT_TRUE(has(page, "<td class=\"num\">30.93 +/- 0.45</td>"));  // Table 2 as printed
  EXPECT_TRUE(has(page, ">135.6</td>"));                            // 1600 - 1464.44 kg/m^3
  EXPECT_TRUE(has(page, "engine: terrafit thin DEM"));
  EXPECT_TRUE(has(page, "resolution: spheres, size scale 3.2, 3 beds"));
}

TEST(ReportStudies, BadStudyFilesAreRefusedWithOneLineNamingWhatWasExpected) {
  json unknown = fixture("study_speed/study.json");
  unknown["study"] = "velocity";
  EXPECT_EQ(refusal(unknown),
            "bad.json: key 'study': expected speed, size, compaction or shape, found \"velocity\"");
  json missing = fixture("study_speed/study.json");
  missing["levels"][1].erase("mean_N");
  EXPECT_EQ(refusal(missing), "bad.json: key 'levels[1].mean_N': expected a number, found none");
  json verdict = fixture("study_compaction/study.json");
  verdict["conclusion"]["verdict"] = "maybe";
  EXPECT_EQ(refusal(verdict),
            "bad.json: key 'conclusion.verdict': expected yes, no or partly, found \"maybe\"");
  json typed = fixture("study_shape/study.json");
  typed["tests"][0]["p_value"] = "0.01";
  EXPECT_EQ(refusal(typed), "bad.json: key 'tests[0].p_value': expected a number, found \"0.01\"");
  json method = fixture("bulk_sand1.json");
  method["method"] = "cone";
  EXPECT_EQ(refusal(method),
            "bad.json: key 'method': expected drawing-plate, funnel or density, found \"cone\"");
  json unmeasured = fixture("bulk_sand1.json");
  unmeasured["angle_deg"]["n"] = 0;
  unmeasured["angle_deg"]["mean"] = nullptr;
  EXPECT_EQ(refusal(unmeasured), "bad.json: key 'angle_deg.n': expected >= 1 (the method measures it), found 0");
  EXPECT_EQ(refusal(json{{"fits", json::array()}}),
            "bad.json: expected a study.json of `terrafit study` (a \"study\" field) or a bulk_test.json of "
            "`terrafit bulk-test` (\"format\": \"terrafit-bulk-test\"), found neither");
  EXPECT_EQ(refusal(json::array()), "bad.json: expected a JSON object, found an empty array");
}

TEST(ReportStudies, ABadCurvesFileBesideAStudyIsRefusedWithItsLine) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / "terrafit-study-curves-test";
  fs::remove_all(dir);
  fs::create_directories(dir);
  fs::copy_file(kFixtures + "study_speed/study.json", dir / "study.json");
  terrafit::io::write_file_atomic((dir / "curves.csv").string(),
                                  "level,depth_m,mean_force_N,sd_force_N\nv0.05,0.001,abc,0.1\n");
  try {
    rep::read_study_document((dir / "study.json").string());
    ADD_FAILURE() << "accepted";
  } catch (const terrafit::InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              (dir / "curves.csv").string() + ":2: column 'mean_force_N': expected a number, found 'abc'");
  }
  fs::remove_all(dir);
}
