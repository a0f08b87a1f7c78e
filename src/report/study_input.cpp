// Reading and checking the study results the report shows (see include/terrafit/report/study.h): every field
// a page or a conclusion uses is checked here, once, so the sections read the documents without checks.
#include <cmath>
#include <filesystem>
#include <sstream>

#include "terrafit/error.h"
#include "terrafit/io/csv.h"
#include "terrafit/io/json_input.h"
#include "terrafit/report/study.h"

namespace terrafit::report {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

using Want = io::JsonFields::Want;

void check_study(const io::JsonFields& d) {
  d.one_of("study", {"speed", "size", "compaction", "shape"});
  d.need("response", Want::kString);
  const std::size_t levels = d.need("levels", Want::kNonEmptyArray).size();
  for (std::size_t k = 0; k < levels; ++k) {
    const io::JsonFields l = d.element("levels", k);
    l.need("label", Want::kString);
    l.need("value", Want::kNumber);
    l.need("unit", Want::kString);
    l.numbers("response_N", 0);
    l.need("mean_N", Want::kNumber);
    l.need("sd_N", Want::kNumber);
    l.numbers("ci95_N", 2);
  }
  const std::size_t tests = d.need("tests", Want::kNonEmptyArray).size();
  for (std::size_t k = 0; k < tests; ++k) {
    const io::JsonFields t = d.element("tests", k);
    t.need("name", Want::kString);
    t.need("statistic", Want::kNumberOrNull);
    t.numbers("dof", 2);
    t.need("p_value", Want::kNumber);
    t.need("effect", Want::kNumber);
    t.need("effect_name", Want::kString);
    t.numbers("effect_ci95", 2);
  }
  const io::JsonFields concl = d.object("conclusion");
  for (const char* k : {"id", "statement", "evidence"}) concl.need(k, Want::kString);
  concl.one_of("verdict", {"yes", "no", "partly"});
  const io::JsonFields runs = d.object("runs");
  runs.need("made", Want::kCount);
  runs.need("cached", Want::kCount);
  runs.need("cpu_seconds", Want::kNumber);
}

// A bulk test's summary of one quantity ("angle_deg", "bulk_density_kg_m3"): n, and mean, SD, interval (null
// when not measured). `measured`: the method measures it, so it needs n >= 1.
void check_bulk_stats(const io::JsonFields& d, const std::string& key, bool measured) {
  const io::JsonFields s = d.object(key);
  const json& n = s.need("n", Want::kCount);
  for (const char* k : {"sd", "t95_lo", "t95_hi"}) s.need(k, Want::kNumberOrNull);
  s.need("mean", n.get<long long>() > 0 ? Want::kNumber : Want::kNumberOrNull);
  if (measured && n.get<long long>() == 0) s.fail("n", ">= 1 (the method measures it)", n);
}

void check_bulk(const io::JsonFields& d) {
  const json& v = d.need("version", Want::kCount);
  if (v != 1) d.fail("version", "1 (the bulk-test format this report reads)", v);
  const std::string method = d.one_of("method", {"drawing-plate", "funnel", "density"}).get<std::string>();
  d.need("sand", Want::kString);
  d.need("shape_mix", Want::kString);
  d.need("size_scale", Want::kNumber);
  check_bulk_stats(d, "angle_deg", method != "density");
  check_bulk_stats(d, "bulk_density_kg_m3", method != "funnel");
  if (d.doc().contains("table2")) {
    const io::JsonFields t = d.object("table2");
    for (const char* k : {"angle_deg", "angle_sd", "bulk_density_kg_m3", "bulk_density_sd"}) t.need(k, Want::kNumber);
  }
}

// DIR/curves.csv of a study: "level,depth_m,mean_force_N,sd_force_N" after '#' comment lines.
std::vector<StudyCurve> read_study_curves(const std::string& path) {
  std::istringstream in(io::read_file(path));
  std::vector<StudyCurve> curves;
  long line_no = 0;
  bool header = false;
  for (std::string line; std::getline(in, line);) {
    ++line_no;
    if (line.empty() || line[0] == '#') continue;
    if (!header) {
      if (line != "level,depth_m,mean_force_N,sd_force_N")
        throw InputError(path, line_no, "",
                         "expected the header level,depth_m,mean_force_N,sd_force_N, found '" + line + "'");
      header = true;
      continue;
    }
    std::istringstream row(line);
    std::string level, z, f, s;
    double v[3];
    std::getline(row, level, ',');
    std::getline(row, z, ',');
    std::getline(row, f, ',');
    std::getline(row, s);
    const std::string* cells[3] = {&z, &f, &s};
    const char* names[3] = {"depth_m", "mean_force_N", "sd_force_N"};
    for (int k = 0; k < 3; ++k) {
      char* end = nullptr;
      v[k] = std::strtod(cells[k]->c_str(), &end);
      if (cells[k]->empty() || *end != '\0' || !std::isfinite(v[k]))
        throw InputError(path, line_no, names[k], "expected a number, found '" + *cells[k] + "'");
    }
    if (curves.empty() || curves.back().level != level) curves.push_back({level, {}, {}, {}});
    curves.back().depth_m.push_back(v[0]);
    curves.back().mean_force_N.push_back(v[1]);
    curves.back().sd_force_N.push_back(v[2]);
  }
  return curves;
}

}  // namespace

StudyDocument study_document(json doc, const std::string& name) {
  const io::JsonFields d(doc, name);  // not an object: "expected a JSON object, found ..."
  StudyDocument s;
  s.name = name;
  if (doc.contains("study")) {
    check_study(d);
    s.kind = doc["study"].get<std::string>();
  } else if (doc.contains("format")) {
    const json& f = d.need("format", Want::kString);
    if (f != "terrafit-bulk-test") d.fail("format", "\"terrafit-bulk-test\"", f);
    check_bulk(d);
    s.kind = "bulk-test";
  } else {
    d.fail("",
           "expected a study.json of `terrafit study` (a \"study\" field) or a bulk_test.json of `terrafit "
           "bulk-test` (\"format\": \"terrafit-bulk-test\"), found neither");
  }
  s.doc = std::move(doc);
  return s;
}

StudyDocument read_study_document(const std::string& path) {
  StudyDocument s = study_document(io::read_json_file(path), path);
  if (s.bulk_test()) return s;
  const fs::path dir = fs::path(path).parent_path();
  const fs::path scenario =
      dir / "runs" / (s.doc["levels"][0]["label"].get<std::string>() + "_r1.scenario.json");
  std::error_code ec;
  if (fs::is_regular_file(scenario, ec)) s.scenario = io::read_json_file(scenario.string());
  if (fs::is_regular_file(dir / "curves.csv", ec))
    s.curves = read_study_curves((dir / "curves.csv").string());
  return s;
}

}  // namespace terrafit::report
