// End-to-end: the `terrafit report` / `terrafit compare` commands, and the report rendered in a real browser
// (headless Chromium): the screenshot must show drawn plots and the DOM must hold the SVG paths.
// Skipped (GTEST_SKIP) when the CLI was not built or Chromium is not installed.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>
#ifdef TERRAFIT_HAVE_ZLIB
#include <zlib.h>
#endif

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

const std::string kCli = std::string(TERRAFIT_BINARY_DIR) + "/bin/terrafit";

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

int run(const std::string& cmd) {
  const int status = std::system(cmd.c_str());
  if (status == -1 || !WIFEXITED(status)) return -1;
  return WEXITSTATUS(status);
}

std::size_t count(const std::string& s, const std::string& needle) {
  std::size_t n = 0;
  for (auto p = s.find(needle); p != std::string::npos; p = s.find(needle, p + 1)) ++n;
  return n;
}

std::string find_chromium() {
  for (const char* p : {"/usr/bin/chromium", "/usr/bin/chromium-browser", "/usr/lib/chromium/chromium"})
    if (fs::exists(p)) return p;
  return {};
}

struct TempDir {
  fs::path path;
  TempDir() {
    std::string t = (fs::temp_directory_path() / "terrafit-browser-XXXXXX").string();
    if (::mkdtemp(t.data())) path = t;
  }
  ~TempDir() {
    std::error_code ec;
    if (!path.empty()) fs::remove_all(path, ec);
  }
};

#ifdef TERRAFIT_HAVE_ZLIB
// Minimal PNG decoder (8-bit RGB / RGBA, non-interlaced: what Chromium writes) -> RGB pixels.
struct Image {
  int width = 0, height = 0;
  std::vector<unsigned char> rgb;
};

std::uint32_t be32(const unsigned char* p) {
  return (std::uint32_t(p[0]) << 24) | (std::uint32_t(p[1]) << 16) | (std::uint32_t(p[2]) << 8) | p[3];
}

bool decode_png(const std::string& data, Image* img, std::string* why) {
  static const unsigned char sig[8] = {137, 80, 78, 71, 13, 10, 26, 10};
  if (data.size() < 8 || data.compare(0, 8, std::string(reinterpret_cast<const char*>(sig), 8)) != 0) {
    *why = "not a PNG";
    return false;
  }
  const auto* d = reinterpret_cast<const unsigned char*>(data.data());
  std::size_t pos = 8;
  int depth = 0, color = 0, interlace = 0;
  std::string idat;
  while (pos + 12 <= data.size()) {
    const std::uint32_t len = be32(d + pos);
    const std::string type(data, pos + 4, 4);
    if (pos + 12 + len > data.size()) break;
    const unsigned char* body = d + pos + 8;
    if (type == "IHDR") {
      img->width = static_cast<int>(be32(body));
      img->height = static_cast<int>(be32(body + 4));
      depth = body[8];
      color = body[9];
      interlace = body[12];
    } else if (type == "IDAT") {
      idat.append(reinterpret_cast<const char*>(body), len);
    } else if (type == "IEND") {
      break;
    }
    pos += 12 + len;
  }
  const int channels = color == 2 ? 3 : color == 6 ? 4 : 0;
  if (depth != 8 || channels == 0 || interlace != 0 || img->width <= 0 || img->height <= 0) {
    *why = "unsupported PNG (depth " + std::to_string(depth) + ", colour type " + std::to_string(color) + ")";
    return false;
  }
  const std::size_t stride = static_cast<std::size_t>(img->width) * channels;
  std::vector<unsigned char> raw((stride + 1) * static_cast<std::size_t>(img->height));
  uLongf raw_len = raw.size();
  if (uncompress(raw.data(), &raw_len, reinterpret_cast<const Bytef*>(idat.data()), idat.size()) != Z_OK ||
      raw_len != raw.size()) {
    *why = "zlib inflate failed";
    return false;
  }
  std::vector<unsigned char> prev(stride, 0), cur(stride);
  img->rgb.resize(static_cast<std::size_t>(img->width) * img->height * 3);
  for (int y = 0; y < img->height; ++y) {
    const unsigned char* line = raw.data() + static_cast<std::size_t>(y) * (stride + 1);
    const int filter = line[0];
    for (std::size_t i = 0; i < stride; ++i) {
      const int a = i >= static_cast<std::size_t>(channels) ? cur[i - channels] : 0;
      const int b = prev[i];
      const int c = i >= static_cast<std::size_t>(channels) ? prev[i - channels] : 0;
      int v = line[1 + i];
      switch (filter) {
        case 0:
          break;
        case 1:
          v += a;
          break;
        case 2:
          v += b;
          break;
        case 3:
          v += (a + b) / 2;
          break;
        case 4: {
          const int p = a + b - c, pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
          v += (pa <= pb && pa <= pc) ? a : (pb <= pc ? b : c);
          break;
        }
        default:
          *why = "bad PNG filter";
          return false;
      }
      cur[i] = static_cast<unsigned char>(v & 0xff);
    }
    for (int x = 0; x < img->width; ++x)
      for (int k = 0; k < 3; ++k)
        img->rgb[(static_cast<std::size_t>(y) * img->width + x) * 3 + k] =
            cur[static_cast<std::size_t>(x) * channels + k];
    std::swap(prev, cur);
  }
  return true;
}

#endif  // TERRAFIT_HAVE_ZLIB

const char* kChromiumFlags =
    " --headless --no-sandbox --disable-gpu --disable-quic --no-first-run --disable-background-networking"
    " --disable-component-update --disable-sync --hide-scrollbars";

}  // namespace

TEST(ReportCli, CompareWritesMetricsAndRejectsBadInput) {
  if (!fs::exists(kCli)) GTEST_SKIP() << "terrafit CLI not built (" << kCli << ")";
  TempDir t;
  ASSERT_FALSE(t.path.empty());
  {
    std::ofstream a(t.path / "a.csv"), b(t.path / "b.csv");
    a << "depth_mm,force_N\n";
    b << "depth_mm,force_N\n";
    for (int i = 1; i <= 40; ++i) {
      a << i << "," << 2.0 * i + 1.5 << "\n";  // A = B + 1.5 N
      b << i << "," << 2.0 * i << "\n";
    }
  }
  const fs::path html = t.path / "c.html", js = t.path / "c.json";
  ASSERT_EQ(run(kCli + " compare " + (t.path / "a.csv").string() + " " + (t.path / "b.csv").string() +
                " --out " + html.string() + " --json " + js.string() + " > " + (t.path / "out.txt").string()),
            0);
  const auto j = nlohmann::json::parse(slurp(js));
  EXPECT_NEAR(j["metrics"]["bias"].get<double>(), 1.5, 1e-9);
  EXPECT_NEAR(j["metrics"]["rmse"].get<double>(), 1.5, 1e-9);
  EXPECT_EQ(j["depth_m"].size(), 40u);
  EXPECT_NE(slurp(html).find("class=\"series line\""), std::string::npos);
  EXPECT_NE(slurp(t.path / "out.txt").find("RMSE 1.500 N"), std::string::npos);
  // Missing file: exit 2, one line on stderr, no output written.
  const fs::path err = t.path / "err.txt", out2 = t.path / "c2.html";
  EXPECT_EQ(run(kCli + " compare " + (t.path / "nope.csv").string() + " " + (t.path / "b.csv").string() +
                " --out " + out2.string() + " 2> " + err.string()),
            2);
  EXPECT_FALSE(fs::exists(out2));
  const std::string e = slurp(err);
  EXPECT_EQ(count(e, "\n"), 1u) << e;
  EXPECT_NE(e.find("nope.csv"), std::string::npos);
  // A report input of an unknown kind: exit 2, nothing written.
  const fs::path out3 = t.path / "r.html";
  EXPECT_EQ(
      run(kCli + " report " + (t.path / "a.xlsx").string() + " --out " + out3.string() + " 2> /dev/null"), 2);
  EXPECT_FALSE(fs::exists(out3));
}

TEST(ReportBrowser, HeadlessChromiumDrawsThePlots) {
  if (!fs::exists(kCli)) GTEST_SKIP() << "terrafit CLI not built (" << kCli << ")";
  const std::string chromium = find_chromium();
  if (chromium.empty()) GTEST_SKIP() << "chromium is not installed (Debian package 'chromium')";
  TempDir t;
  ASSERT_FALSE(t.path.empty());
  const fs::path html = t.path / "report.html", js = t.path / "report.json";
  ASSERT_EQ(run(kCli + " report --out " + html.string() + " --json " + js.string() + " > " +
                (t.path / "cli.txt").string() + " 2>&1"),
            0)
      << slurp(t.path / "cli.txt");
  ASSERT_TRUE(fs::exists(html));

  // Screenshot.
  const fs::path png = t.path / "shot.png";
  const std::string profile = (t.path / "profile").string();
  const std::string shot_cmd = "timeout 120 " + chromium + kChromiumFlags + " --user-data-dir=" + profile +
                               " --screenshot=" + png.string() + " --window-size=1200,3000 file://" +
                               html.string() + " > " + (t.path / "chromium.log").string() + " 2>&1";
  ASSERT_EQ(run(shot_cmd), 0) << slurp(t.path / "chromium.log");
  ASSERT_TRUE(fs::exists(png));
#ifdef TERRAFIT_HAVE_ZLIB
  Image img;
  std::string why;
  ASSERT_TRUE(decode_png(slurp(png), &img, &why)) << why;
  EXPECT_EQ(img.width, 1200);
  EXPECT_EQ(img.height, 3000);
  std::size_t non_white = 0, series_blue = 0, series_orange = 0;
  for (std::size_t i = 0; i + 2 < img.rgb.size(); i += 3) {
    const int r = img.rgb[i], g = img.rgb[i + 1], b = img.rgb[i + 2];
    if (r < 235 || g < 235 || b < 235) ++non_white;
    // palette colours of the hemispherical (#0072B2) and semicylindrical (#D55E00) feet, antialiasing allowed
    if (std::abs(r - 0x00) < 40 && std::abs(g - 0x72) < 40 && std::abs(b - 0xB2) < 40) ++series_blue;
    if (std::abs(r - 0xD5) < 40 && std::abs(g - 0x5E) < 40 && std::abs(b - 0x00) < 40) ++series_orange;
  }
  const double total = static_cast<double>(img.width) * img.height;
  EXPECT_GT(non_white / total, 0.05) << "screenshot is (nearly) blank";
  EXPECT_GT(series_blue, 1500u) << "hemispherical-foot lines not drawn";
  EXPECT_GT(series_orange, 1500u) << "semicylindrical-foot lines not drawn";

#else
  // Without zlib: a blank 1200 x 3000 page compresses to a few kB; plots, text and tables make it far larger.
  EXPECT_GT(fs::file_size(png), 100000u) << "screenshot is (nearly) blank";
#endif

  // DOM after parsing: every figure is an inline SVG with its data paths.
  const fs::path dom = t.path / "dom.html";
  const std::string dom_cmd = "timeout 120 " + chromium + kChromiumFlags + " --user-data-dir=" + profile +
                              " --dump-dom file://" + html.string() + " > " + dom.string() + " 2> " +
                              (t.path / "chromium2.log").string();
  ASSERT_EQ(run(dom_cmd), 0) << slurp(t.path / "chromium2.log");
  const std::string d = slurp(dom);
  EXPECT_GE(count(d, "<svg"), 5u);  // Figures 7, 8, 14 and two residual figures
  EXPECT_GE(count(d, "class=\"series line\""), 66u);
  EXPECT_GE(count(d, "class=\"series band\""), 36u);
  EXPECT_NE(d.find("Depth Z [mm]"), std::string::npos);
  EXPECT_NE(d.find("Force F [N]"), std::string::npos);
  EXPECT_EQ(d.find("<script"), std::string::npos);
}

TEST(ReportCli, StudyOptionAddsPagesTurnsTheStudyRowsAndABadStudyWritesNothing) {
  if (!fs::exists(kCli)) GTEST_SKIP() << "terrafit CLI not built (" << kCli << ")";
  TempDir t;
  ASSERT_FALSE(t.path.empty());
  const std::string data = std::string(TERRAFIT_SOURCE_DIR) + "/tests/report/data/";
  const std::string curve =
      std::string(TERRAFIT_SOURCE_DIR) + "/test_data/han2020/circular_quartz-sand-2.csv";
  const fs::path html = t.path / "r.html", js = t.path / "r.json";
  std::string studies;
  for (const char* f : {"study_shape/study.json", "study_compaction/study.json", "bulk_sand1.json",
                        "bulk_sand2.json", "bulk_sand3.json"})
    studies += " --study " + data + f;
  ASSERT_EQ(run(kCli + " report " + curve + studies + " --out " + html.string() + " --json " + js.string() +
                " > " + (t.path / "out.txt").string() + " 2>&1"),
            0)
      << slurp(t.path / "out.txt");
  const auto j = nlohmann::json::parse(slurp(js));
  ASSERT_EQ(j["studies"].size(), 5u);
  std::map<std::string, std::string> verdict;
  for (const auto& c : j["conclusions"]) verdict[c["id"]] = c["verdict"];
  EXPECT_EQ(verdict["shape-and-compaction"], "partly");  // shape yes, compaction partly
  EXPECT_EQ(verdict["finer-sand-denser"],
            "partly");  // the fixtures' angles rise, their densities do not fall
  EXPECT_NE(slurp(t.path / "out.txt").find("[partly] Finer sand: higher bulk density"), std::string::npos);
  EXPECT_EQ(count(slurp(html), "<h2>Study: "), 2u);
  EXPECT_EQ(count(slurp(html), "<h2>Bulk test: "), 3u);

  // A study file of an unknown kind: exit 2, one line naming the file and what was expected, nothing written.
  const fs::path bad = t.path / "bad_study.json", err = t.path / "err.txt", html2 = t.path / "r2.html",
                 js2 = t.path / "r2.json";
  nlohmann::json d = nlohmann::json::parse(slurp(data + "study_shape/study.json"));
  d["study"] = "temperature";
  std::ofstream(bad) << d.dump();
  EXPECT_EQ(run(kCli + " report " + curve + " --study " + bad.string() + " --out " + html2.string() +
                " --json " + js2.string() + " 2> " + err.string()),
            2);
  EXPECT_FALSE(fs::exists(html2));
  EXPECT_FALSE(fs::exists(js2));
  const std::string e = slurp(err);
  EXPECT_EQ(count(e, "\n"), 1u) << e;
  EXPECT_NE(e.find(bad.string() +
                   ": key 'study': expected speed, size, compaction or shape, found \"temperature\""),
            std::string::npos)
      << e;
}

TEST(ReportBrowser, HeadlessChromiumDrawsTheStudyCharts) {
  if (!fs::exists(kCli)) GTEST_SKIP() << "terrafit CLI not built (" << kCli << ")";
  const std::string chromium = find_chromium();
  if (chromium.empty()) GTEST_SKIP() << "chromium is not installed (Debian package 'chromium')";
  TempDir t;
  ASSERT_FALSE(t.path.empty());
  const std::string data = std::string(TERRAFIT_SOURCE_DIR) + "/tests/report/data/";
  const std::string curve =
      std::string(TERRAFIT_SOURCE_DIR) + "/test_data/han2020/circular_quartz-sand-2.csv";
  const fs::path html = t.path / "r.html";
  ASSERT_EQ(run(kCli + " report " + curve + " --study " + data + "study_speed/study.json --out " +
                html.string() + " > /dev/null 2>&1"),
            0);
  const fs::path dom = t.path / "dom.html";
  ASSERT_EQ(
      run("timeout 120 " + chromium + kChromiumFlags + " --user-data-dir=" + (t.path / "profile").string() +
          " --dump-dom file://" + html.string() + " > " + dom.string() + " 2> /dev/null"),
      0);
  const std::string d = slurp(dom);
  const auto start = d.find("<h2>Study: intrusion speed");
  ASSERT_NE(start, std::string::npos);
  const std::string page = d.substr(start);
  EXPECT_EQ(count(page, "<svg"), 1u);                   // one figure of two panels
  EXPECT_EQ(count(page, "class=\"plot\""), 2u);         // curves and means
  EXPECT_GE(count(page, "class=\"series band\""), 3u);  // each level's +/- SD band
  EXPECT_NE(page.find("Intrusion speed [m/s]"), std::string::npos);
}
