// Golden files of `terrafit report` on the bundled data (no input: test_data/han2020): the page must equal
// tests/report/golden/bundled_report.html byte for byte (it prints numbers rounded, to at most 10 significant
// digits), and the sidecar must equal bundled_report.json as JSON: the same keys in the same order, the same
// strings, booleans and nulls, and every number within 1e-9 relative of the golden one (the sidecar writes
// numbers to the last bit, so a harmless reordering of floating-point operations must not break it). A
// change of the report's output is thus always a change on purpose.
//
// Normalised before the comparison, and nothing else: the source folder's absolute path (the page's subtitle
// and the sidecar's input paths name the bundled curves by it), which becomes "@TERRAFIT_SOURCE_DIR@". The
// report writes no date, time, host or version.
//
// Regenerate after an intended change (then read the diff of the golden files before committing them):
//   TERRAFIT_UPDATE_GOLDEN=1 ctest --test-dir build -R ReportGolden
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace fs = std::filesystem;

namespace {

const std::string kCli = std::string(TERRAFIT_BINARY_DIR) + "/bin/terrafit";
const fs::path kGoldenDir = fs::path(TERRAFIT_SOURCE_DIR) / "tests" / "report" / "golden";
const std::string kSourceToken = "@TERRAFIT_SOURCE_DIR@";

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void spit(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
}

// Every occurrence of the source folder's absolute path replaced by the token.
std::string normalised(std::string text) {
  const std::string dir = TERRAFIT_SOURCE_DIR;
  for (auto p = text.find(dir); p != std::string::npos; p = text.find(dir, p + kSourceToken.size()))
    text.replace(p, dir.size(), kSourceToken);
  return text;
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  return lines;
}

// A line shortened around `column` so that a diff of a 100 kB SVG line stays readable.
std::string excerpt(const std::string& line, std::size_t column) {
  const std::size_t from = column > 80 ? column - 80 : 0;
  return (from > 0 ? "..." : "") + line.substr(from, 200) + (from + 200 < line.size() ? "..." : "");
}

// "" if equal, else where the two texts first differ: line, column, both lines around there, and the sizes.
std::string first_difference(const std::string& expected, const std::string& actual) {
  if (expected == actual) return {};
  const auto e = lines_of(expected), a = lines_of(actual);
  std::size_t i = 0;
  while (i < e.size() && i < a.size() && e[i] == a[i]) ++i;
  const std::string el = i < e.size() ? e[i] : "<end of file>", al = i < a.size() ? a[i] : "<end of file>";
  std::size_t col = 0;
  while (col < el.size() && col < al.size() && el[col] == al[col]) ++col;
  std::ostringstream m;
  m << "first difference at line " << i + 1 << ", column " << col + 1 << " (golden " << e.size()
    << " lines / " << expected.size() << " bytes, output " << a.size() << " lines / " << actual.size()
    << " bytes)\n  golden: " << excerpt(el, col) << "\n  output: " << excerpt(al, col);
  return m.str();
}

// Relative tolerance of the sidecar's numbers.
constexpr double kJsonRelTol = 1e-9;

// "" if the two JSON values agree (numbers within kJsonRelTol relative, all else exactly, keys in order),
// else the JSON pointer of the first disagreement and both values there.
std::string json_difference(const nlohmann::ordered_json& e, const nlohmann::ordered_json& a,
                            const std::string& where = "") {
  auto differ = [&](const std::string& why) {
    auto show = [](const nlohmann::ordered_json& v) {
      std::string s = v.dump();
      return s.size() > 200 ? s.substr(0, 200) + "..." : s;
    };
    return (where.empty() ? std::string("/") : where) + ": " + why + "\n  golden: " + show(e) + "\n  output: " + show(a);
  };
  if (e.is_number() && a.is_number()) {
    if (e.is_number_float() || a.is_number_float()) {
      const double x = e.get<double>(), y = a.get<double>();
      if (x == y || std::abs(x - y) <= kJsonRelTol * std::max(std::abs(x), std::abs(y))) return {};
      return differ("numbers differ by more than 1e-9 relative");
    }
    return e == a ? std::string() : differ("integers differ");
  }
  if (e.type() != a.type()) return differ("types differ");
  if (e.is_object()) {
    auto ie = e.begin();
    auto ia = a.begin();
    for (; ie != e.end() && ia != a.end(); ++ie, ++ia) {
      if (ie.key() != ia.key()) return differ("key '" + ie.key() + "' expected, '" + ia.key() + "' found");
      if (std::string d = json_difference(ie.value(), ia.value(), where + "/" + ie.key()); !d.empty()) return d;
    }
    if (ie != e.end() || ia != a.end()) return differ("objects differ in their number of keys");
    return {};
  }
  if (e.is_array()) {
    if (e.size() != a.size()) return differ("arrays differ in length");
    for (std::size_t i = 0; i < e.size(); ++i)
      if (std::string d = json_difference(e[i], a[i], where + "/" + std::to_string(i)); !d.empty()) return d;
    return {};
  }
  return e == a ? std::string() : differ("values differ");
}

// json_difference of two documents, or why one of them is not JSON.
std::string json_text_difference(const std::string& expected, const std::string& actual) {
  nlohmann::ordered_json e, a;
  try {
    e = nlohmann::ordered_json::parse(expected);
  } catch (const std::exception& x) {
    return std::string("the golden file is not JSON: ") + x.what();
  }
  try {
    a = nlohmann::ordered_json::parse(actual);
  } catch (const std::exception& x) {
    return std::string("the output is not JSON: ") + x.what();
  }
  return json_difference(e, a);
}

struct TempDir {
  fs::path path;
  TempDir() {
    std::string t = (fs::temp_directory_path() / "terrafit-golden-XXXXXX").string();
    if (::mkdtemp(t.data())) path = t;
  }
  ~TempDir() {
    std::error_code ec;
    if (!path.empty()) fs::remove_all(path, ec);
  }
};

// The bundled report as the CLI writes it, normalised; run once for all tests.
struct Output {
  bool ok = false;
  std::string why, html, json;
};

const Output& bundled_output() {
  static const Output o = [] {
    Output r;
    TempDir t;
    const fs::path html = t.path / "report.html", js = t.path / "report.json", log = t.path / "cli.txt";
    const std::string cmd =
        kCli + " report --out " + html.string() + " --json " + js.string() + " > " + log.string() + " 2>&1";
    const int status = std::system(cmd.c_str());
    r.ok = status != -1 && WIFEXITED(status) && WEXITSTATUS(status) == 0;
    r.why = cmd + "\n" + slurp(log);
    r.html = normalised(slurp(html));
    r.json = normalised(slurp(js));
    return r;
  }();
  return o;
}

bool updating() {
  const char* v = std::getenv("TERRAFIT_UPDATE_GOLDEN");
  return v && std::string(v) == "1";
}

// Compares (or, with TERRAFIT_UPDATE_GOLDEN=1, rewrites) one golden file: as JSON (json_text_difference)
// when `as_json`, else byte for byte.
void check_golden(const std::string& file, const std::string& actual, bool as_json = false) {
  const fs::path golden = kGoldenDir / file;
  if (updating()) {
    fs::create_directories(kGoldenDir);
    spit(golden, actual);
    std::cout << "[golden] rewrote " << golden.string() << " (" << actual.size() << " bytes)\n";
    return;
  }
  ASSERT_TRUE(fs::exists(golden)) << golden << " is missing; make it with TERRAFIT_UPDATE_GOLDEN=1";
  const std::string diff =
      as_json ? json_text_difference(slurp(golden), actual) : first_difference(slurp(golden), actual);
  EXPECT_TRUE(diff.empty()) << golden.string() << " differs from `terrafit report` on the bundled data: "
                            << diff
                            << "\nIf the change is intended: TERRAFIT_UPDATE_GOLDEN=1 ctest --test-dir build -R "
                               "ReportGolden, then review `git diff tests/report/golden`.";
}

}  // namespace

TEST(ReportGolden, NormalisingReplacesOnlyTheSourceFolder) {
  const std::string dir = TERRAFIT_SOURCE_DIR;
  EXPECT_EQ(normalised("in " + dir + "/test_data and " + dir + "x"),
            "in " + kSourceToken + "/test_data and " + kSourceToken + "x");
  EXPECT_EQ(normalised("no path, 2026-12-25"), "no path, 2026-12-25");
  EXPECT_EQ(first_difference("a\nb\n", "a\nb\n"), "");
  EXPECT_NE(first_difference("a\nbc\n", "a\nbd\n").find("line 2, column 2"), std::string::npos);
}

TEST(ReportGolden, SidecarComparisonToleratesLastBitsOfNumbersOnly) {
  EXPECT_EQ(json_text_difference(R"({"a": 0.1, "b": [1, "x", null, true]})",
                                 R"({"a": 0.10000000000000003, "b": [1, "x", null, true]})"),
            "");
  EXPECT_EQ(json_text_difference(R"({"a": 1.0})", R"({"a": 1})"), "");
  EXPECT_NE(json_text_difference(R"({"a": 0.1})", R"({"a": 0.1000001})").find("/a: numbers differ"),
            std::string::npos);
  EXPECT_NE(json_text_difference(R"({"a": 1, "b": 2})", R"({"b": 2, "a": 1})").find("key 'a' expected"),
            std::string::npos);
  EXPECT_NE(json_text_difference(R"({"a": [1, 2]})", R"({"a": [1, 2, 3]})").find("/a: arrays differ"),
            std::string::npos);
  EXPECT_NE(json_text_difference(R"({"s": "x"})", R"({"s": "y"})").find("/s: values differ"), std::string::npos);
  EXPECT_NE(json_text_difference(R"({"s": 1})", R"({"s": "1"})").find("/s: types differ"), std::string::npos);
  EXPECT_NE(json_text_difference(R"({"a": 3})", R"({"a": 4})").find("/a: integers differ"), std::string::npos);
  EXPECT_NE(json_text_difference(R"({"a": 0})", R"({"a": 1e-300})").find("numbers differ"), std::string::npos);
}

TEST(ReportGolden, BundledReportPageEqualsItsGoldenFile) {
  if (!fs::exists(kCli)) GTEST_SKIP() << "terrafit CLI not built (" << kCli << ")";
  const Output& o = bundled_output();
  ASSERT_TRUE(o.ok) << o.why;
  check_golden("bundled_report.html", o.html);
}

TEST(ReportGolden, BundledReportSidecarEqualsItsGoldenFile) {
  if (!fs::exists(kCli)) GTEST_SKIP() << "terrafit CLI not built (" << kCli << ")";
  const Output& o = bundled_output();
  ASSERT_TRUE(o.ok) << o.why;
  check_golden("bundled_report.json", o.json, /*as_json=*/true);
}

TEST(ReportGolden, BundledReportHasNoTimestampOrHostOrVersion) {
  if (!fs::exists(kCli)) GTEST_SKIP() << "terrafit CLI not built (" << kCli << ")";
  const Output& o = bundled_output();
  ASSERT_TRUE(o.ok) << o.why;
  for (const std::string* text : {&o.html, &o.json}) {
    EXPECT_EQ(text->find("2026-"), std::string::npos);
    EXPECT_EQ(text->find("terrafit-dem 0."), std::string::npos);
    EXPECT_EQ(text->find(fs::temp_directory_path().string() + "/terrafit-golden"), std::string::npos);
    EXPECT_NE(text->find(kSourceToken + "/test_data/han2020"), std::string::npos);
  }
}
