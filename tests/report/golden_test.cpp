// Golden files of `terrafit report` on the bundled data (no input: test_data/han2020): the page and the
// sidecar must equal tests/report/golden/bundled_report.{html,json} byte for byte, so that a change of the
// report's output is always a change on purpose.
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

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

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

// Compares (or, with TERRAFIT_UPDATE_GOLDEN=1, rewrites) one golden file.
void check_golden(const std::string& file, const std::string& actual) {
  const fs::path golden = kGoldenDir / file;
  if (updating()) {
    fs::create_directories(kGoldenDir);
    spit(golden, actual);
    std::cout << "[golden] rewrote " << golden.string() << " (" << actual.size() << " bytes)\n";
    return;
  }
  ASSERT_TRUE(fs::exists(golden)) << golden << " is missing; make it with TERRAFIT_UPDATE_GOLDEN=1";
  const std::string diff = first_difference(slurp(golden), actual);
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
  check_golden("bundled_report.json", o.json);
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
