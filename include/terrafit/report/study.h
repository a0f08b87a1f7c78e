// Study results as inputs of the comparison report (`terrafit report --study FILE`, docs/report.md "Study
// pages"): the study.json of `terrafit study speed|size|compaction|shape` (docs/studies.md) and the
// bulk_test.json of `terrafit bulk-test` (docs/dem-bulk-tests.md). Each becomes a page of the report beside
// the paper's claim, and they turn the conclusions that force-depth curves cannot test into yes / no /
// partly.
//
// Only the JSON (and the study folder's runs/ and curves.csv beside it) is read: the report module does not
// link the study or DEM modules.
//
//   terrafit::report::ReportInput in;
//   in.studies.push_back(terrafit::report::read_study_document("study_speed/study.json"));
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace terrafit::report {

// One level's mean curve and replicate SD from a study folder's curves.csv.
struct StudyCurve {
  std::string level;  // the level's label, as in study.json
  std::vector<double> depth_m, mean_force_N, sd_force_N;
};

struct StudyDocument {
  std::string name;  // the file's name as given (titles and messages)
  // "speed", "size", "compaction", "shape" (a study.json) or "bulk-test" (a bulk_test.json).
  std::string kind;
  nlohmann::json doc;  // the document, validated
  // A study's first run's scenario (DIR/runs/<first level>_r1.scenario.json beside DIR/study.json): the
  // engine and resolution the study ran at. Null when the file is not there.
  nlohmann::json scenario;
  std::vector<StudyCurve> curves;  // DIR/curves.csv of a study; empty when absent

  bool bulk_test() const { return kind == "bulk-test"; }
};

// Checks a study.json or bulk_test.json document (every field the report uses, of the right type; a study's
// kind one of the four and its verdict yes, no or partly; a bulk test's method drawing-plate, funnel or
// density) and returns it with its kind. Throws InputError "<name>: expected <what>, found <what>".
StudyDocument study_document(nlohmann::json doc, const std::string& name);

// Reads and checks the file (study_document), then, for a study.json, the scenario of its first run and its
// curves.csv from the same folder when they are there. Throws InputError naming the file.
StudyDocument read_study_document(const std::string& path);

}  // namespace terrafit::report
