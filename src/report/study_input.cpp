// Reading and checking the study results the report shows (see include/terrafit/report/study.h): every field
// a page or a conclusion uses is checked here, once, so the sections read the documents without checks.
#include <cmath>
#include <filesystem>
#include <sstream>

#include "terrafit/error.h"
#include "terrafit/io/csv.h"
#include "terrafit/io/json_input.h"
#include "terrafit/io/number_format.h"
#include "terrafit/report/study.h"

namespace terrafit::report {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

enum class Want { kString, kNumber, kNumberOrNull, kCount, kArray, kObject };

const char* want_text(Want w) {
  switch (w) {
    case Want::kString:
      return "a string";
    case Want::kNumber:
      return "a number";
    case Want::kNumberOrNull:
      return "a number or null";
    case Want::kCount:
      return "a whole number >= 0";
    case Want::kArray:
      return "a non-empty array";
    case Want::kObject:
      return "an object";
  }
  return "";
}

bool is(const json& j, Want w) {
  switch (w) {
    case Want::kString:
      return j.is_string();
    case Want::kNumber:
      return j.is_number();
    case Want::kNumberOrNull:
      return j.is_number() || j.is_null();
    case Want::kCount:
      return j.is_number_unsigned() || (j.is_number_integer() && j.get<long long>() >= 0);
    case Want::kArray:
      return j.is_array() && !j.empty();
    case Want::kObject:
      return j.is_object();
  }
  return false;
}

// What a value is, for "found ...".
std::string found_text(const json& j) {
  if (j.is_string()) return "\"" + j.get<std::string>() + "\"";
  if (j.is_number()) return io::number::significant(j.get<double>(), 6);
  if (j.is_null()) return "null";
  if (j.is_boolean()) return j.get<bool>() ? "true" : "false";
  if (j.is_array()) return j.empty() ? "an empty array" : "an array";
  return "an object";
}

// Checks one document; every failure is one line "<file>: expected ..., found ...".
struct Checker {
  const std::string& file;

  [[noreturn]] void fail(const std::string& expected, const std::string& found) const {
    throw InputError(file + ": expected " + expected + ", found " + found);
  }
  const json& need(const json& parent, const std::string& where, const std::string& key, Want w) const {
    const std::string path = where.empty() ? key : where + "." + key;
    if (!parent.contains(key)) fail("a field \"" + path + "\" (" + want_text(w) + ")", "none");
    const json& v = parent[key];
    if (!is(v, w)) fail("\"" + path + "\" to be " + want_text(w), found_text(v));
    return v;
  }
  void one_of(const json& v, const std::string& path, const std::vector<std::string>& allowed) const {
    for (const std::string& a : allowed)
      if (v == a) return;
    std::string list;
    for (std::size_t k = 0; k < allowed.size(); ++k)
      list += (k == 0 ? "" : (k + 1 == allowed.size() ? " or " : ", ")) + allowed[k];
    fail("\"" + path + "\" to be " + list, found_text(v));
  }
  void numbers(const json& parent, const std::string& where, const std::string& key, std::size_t size) const {
    const json& a = need(parent, where, key, Want::kArray);
    const std::string path = (where.empty() ? "" : where + ".") + key;
    if (size && a.size() != size)
      fail("\"" + path + "\" to hold " + std::to_string(size) + " numbers",
           found_text(a) + " of " + std::to_string(a.size()));
    for (const json& x : a)
      if (!x.is_number()) fail("\"" + path + "\" to hold numbers only", found_text(x));
  }
};

std::string at(const std::string& array, std::size_t k) { return array + "[" + std::to_string(k) + "]"; }

void check_study(const Checker& c, const json& d) {
  c.one_of(c.need(d, "", "study", Want::kString), "study", {"speed", "size", "compaction", "shape"});
  c.need(d, "", "response", Want::kString);
  const json& levels = c.need(d, "", "levels", Want::kArray);
  for (std::size_t k = 0; k < levels.size(); ++k) {
    const std::string w = at("levels", k);
    if (!levels[k].is_object()) c.fail("\"" + w + "\" to be an object", found_text(levels[k]));
    c.need(levels[k], w, "label", Want::kString);
    c.need(levels[k], w, "value", Want::kNumber);
    c.need(levels[k], w, "unit", Want::kString);
    c.numbers(levels[k], w, "response_N", 0);
    c.need(levels[k], w, "mean_N", Want::kNumber);
    c.need(levels[k], w, "sd_N", Want::kNumber);
    c.numbers(levels[k], w, "ci95_N", 2);
  }
  const json& tests = c.need(d, "", "tests", Want::kArray);
  for (std::size_t k = 0; k < tests.size(); ++k) {
    const std::string w = at("tests", k);
    if (!tests[k].is_object()) c.fail("\"" + w + "\" to be an object", found_text(tests[k]));
    c.need(tests[k], w, "name", Want::kString);
    c.need(tests[k], w, "statistic", Want::kNumberOrNull);
    c.numbers(tests[k], w, "dof", 2);
    c.need(tests[k], w, "p_value", Want::kNumber);
    c.need(tests[k], w, "effect", Want::kNumber);
    c.need(tests[k], w, "effect_name", Want::kString);
    c.numbers(tests[k], w, "effect_ci95", 2);
  }
  const json& concl = c.need(d, "", "conclusion", Want::kObject);
  for (const char* k : {"id", "statement", "evidence"}) c.need(concl, "conclusion", k, Want::kString);
  c.one_of(c.need(concl, "conclusion", "verdict", Want::kString), "conclusion.verdict",
           {"yes", "no", "partly"});
  const json& runs = c.need(d, "", "runs", Want::kObject);
  c.need(runs, "runs", "made", Want::kCount);
  c.need(runs, "runs", "cached", Want::kCount);
  c.need(runs, "runs", "cpu_seconds", Want::kNumber);
}

// A bulk test's summary of one quantity ("angle_deg", "bulk_density_kg_m3"): n, and mean, SD, interval (null
// when not measured). `measured`: the method measures it, so it needs n >= 1.
void check_bulk_stats(const Checker& c, const json& d, const std::string& key, bool measured) {
  const json& s = c.need(d, "", key, Want::kObject);
  const json& n = c.need(s, key, "n", Want::kCount);
  for (const char* k : {"sd", "t95_lo", "t95_hi"}) c.need(s, key, k, Want::kNumberOrNull);
  c.need(s, key, "mean", n.get<long long>() > 0 ? Want::kNumber : Want::kNumberOrNull);
  if (measured && n.get<long long>() == 0) c.fail("\"" + key + ".n\" >= 1 (the method measures it)", "0");
}

void check_bulk(const Checker& c, const json& d) {
  const json& v = c.need(d, "", "version", Want::kCount);
  if (v != 1) c.fail("\"version\" 1 (the bulk-test format this report reads)", found_text(v));
  const json& method = c.need(d, "", "method", Want::kString);
  c.one_of(method, "method", {"drawing-plate", "funnel", "density"});
  c.need(d, "", "sand", Want::kString);
  c.need(d, "", "shape_mix", Want::kString);
  c.need(d, "", "size_scale", Want::kNumber);
  check_bulk_stats(c, d, "angle_deg", method != "density");
  check_bulk_stats(c, d, "bulk_density_kg_m3", method != "funnel");
  if (d.contains("table2")) {
    const json& t = c.need(d, "", "table2", Want::kObject);
    for (const char* k : {"angle_deg", "angle_sd", "bulk_density_kg_m3", "bulk_density_sd"})
      c.need(t, "table2", k, Want::kNumber);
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
  const Checker c{name};
  if (!doc.is_object()) c.fail("a JSON object", found_text(doc));
  StudyDocument s;
  s.name = name;
  if (doc.contains("study")) {
    check_study(c, doc);
    s.kind = doc["study"].get<std::string>();
  } else if (doc.contains("format")) {
    const json& f = c.need(doc, "", "format", Want::kString);
    if (f != "terrafit-bulk-test") c.fail("\"format\" to be \"terrafit-bulk-test\"", found_text(f));
    check_bulk(c, doc);
    s.kind = "bulk-test";
  } else {
    c.fail(
        "a study.json of `terrafit study` (a \"study\" field) or a bulk_test.json of `terrafit bulk-test` "
        "(\"format\": \"terrafit-bulk-test\")",
        "neither");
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
