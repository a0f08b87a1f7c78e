// Tests of the SVG plotting layer and the HTML page builder.
#include "terrafit/report/svg.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <regex>
#include <set>
#include <string>

#include "terrafit/error.h"
#include "terrafit/report/html.h"

namespace svg = terrafit::report::svg;
namespace html = terrafit::report::html;

namespace {

std::size_t count(const std::string& haystack, const std::string& needle) {
  std::size_t n = 0;
  for (std::size_t p = haystack.find(needle); p != std::string::npos; p = haystack.find(needle, p + 1)) ++n;
  return n;
}

// The d attribute of the first element carrying `cls`.
std::string path_d(const std::string& markup, const std::string& cls) {
  const std::regex re("class=\"" + cls + "\" d=\"([^\"]*)\"");
  std::smatch m;
  if (!std::regex_search(markup, m, re)) return {};
  return m[1];
}

bool is_nice_step(double step) {
  const double mag = std::pow(10.0, std::floor(std::log10(step) + 1e-12));
  const double f = step / mag;
  for (double c : {1.0, 2.0, 2.5, 5.0, 10.0})
    if (std::fabs(f - c) < 1e-9 * c) return true;
  return false;
}

}  // namespace

TEST(SvgTicks, ZeroToSixtyGivesStepTen) {
  const svg::Ticks t = svg::nice_ticks(0.0, 60.0, 6);
  EXPECT_DOUBLE_EQ(t.step, 10.0);
  ASSERT_EQ(t.values.size(), 7u);
  for (std::size_t i = 0; i < t.values.size(); ++i)
    EXPECT_DOUBLE_EQ(t.values[i], 10.0 * static_cast<double>(i));
}

TEST(SvgTicks, RangeIsRoundedOutwardsToWholeSteps) {
  const svg::Ticks t = svg::nice_ticks(0.013, 0.987, 6);
  EXPECT_DOUBLE_EQ(t.step, 0.2);
  EXPECT_DOUBLE_EQ(t.lo, 0.0);
  EXPECT_DOUBLE_EQ(t.hi, 1.0);
  EXPECT_EQ(svg::format_tick(t.values[3], t.step), "0.6");
}

TEST(SvgTicks, RandomRangesGiveNiceCoveringTicks) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> exponent(-4.0, 5.0), unit(-1.0, 1.0);
  for (int trial = 0; trial < 2000; ++trial) {
    const double scale = std::pow(10.0, exponent(rng));
    double a = unit(rng) * scale, b = unit(rng) * scale;
    if (a == b) continue;
    const svg::Ticks t = svg::nice_ticks(a, b, 6);
    ASSERT_TRUE(is_nice_step(t.step)) << t.step;
    EXPECT_LE(t.lo, std::min(a, b));
    EXPECT_GE(t.hi, std::max(a, b));
    EXPECT_GE(t.values.size(), 3u);
    EXPECT_LE(t.values.size(), 12u);
    for (double v : t.values) {
      const double k = v / t.step;
      ASSERT_NEAR(k, std::round(k), 1e-6) << "tick " << v << " not a multiple of " << t.step;
    }
  }
}

TEST(SvgTicks, DegenerateRangeIsWidened) {
  const svg::Ticks t = svg::nice_ticks(5.0, 5.0, 6);
  EXPECT_LT(t.lo, 5.0);
  EXPECT_GT(t.hi, 5.0);
  const svg::Ticks z = svg::nice_ticks(0.0, 0.0, 6);
  EXPECT_LT(z.lo, 0.0);
  EXPECT_GT(z.hi, 0.0);
}

TEST(SvgTicks, LabelsUseJustEnoughDecimals) {
  EXPECT_EQ(svg::format_tick(20.0, 20.0), "20");
  EXPECT_EQ(svg::format_tick(2.5, 2.5), "2.5");
  EXPECT_EQ(svg::format_tick(0.1 * 3.0, 0.1), "0.3");
  EXPECT_EQ(svg::format_tick(-0.0, 0.5), "0");
  EXPECT_EQ(svg::format_tick(0.25, 0.05), "0.25");
  EXPECT_EQ(svg::format_tick(1500.0, 500.0), "1500");
}

TEST(SvgEscape, SpecialCharactersAreEscaped) {
  EXPECT_EQ(svg::escape("a<b & \"c\" 'd'>"), "a&lt;b &amp; &quot;c&quot; &#39;d&#39;&gt;");
  svg::Plot p;
  p.title = "<script>alert(1)</script>";
  p.x = {"Depth & \"sinkage\"", "mm"};
  p.series.push_back(svg::Series::line("F < 5 N", {0, 1}, {0, 1}));
  const std::string s = svg::render(p);
  EXPECT_EQ(s.find("<script"), std::string::npos);
  EXPECT_NE(s.find("&lt;script&gt;"), std::string::npos);
  EXPECT_NE(s.find("Depth &amp; &quot;sinkage&quot; [mm]"), std::string::npos);
  EXPECT_NE(s.find("F &lt; 5 N"), std::string::npos);
}

TEST(SvgPlot, DataCornersMapToPlotAreaCorners) {
  svg::Plot p;  // 420 x 320, no title: plot area x 64..406, y 12..276
  p.x.min = 0;
  p.x.max = 10;
  p.y.min = 0;
  p.y.max = 10;
  p.series.push_back(svg::Series::line("", {0.0, 10.0}, {0.0, 10.0}));
  EXPECT_EQ(path_d(svg::render(p), "series line"), "M64 276L406 12");
}

TEST(SvgPlot, SeriesBecomePathsAndCircles) {
  svg::Plot p;
  p.x = {"Depth", "mm"};
  p.y = {"Force", "N"};
  p.series.push_back(svg::Series::band("SD", {0, 1, 2}, {0, 1, 2}, {1, 2, 3}));
  p.series.push_back(svg::Series::line("mean", {0, 1, 2}, {0.5, 1.5, 2.5}));
  p.series.push_back(svg::Series::scatter("test", {0, 1, 2, 3}, {0, 1, 2, 3}));
  const std::string s = svg::render(p);
  EXPECT_EQ(s.rfind("<svg xmlns=\"http://www.w3.org/2000/svg\"", 0), 0u);
  EXPECT_EQ(count(s, "class=\"series line\""), 1u);
  EXPECT_EQ(count(s, "class=\"series band\""), 1u);
  EXPECT_EQ(count(s, "<circle"), 4u + 1u);  // 4 points + the legend marker
  const std::string band = path_d(s, "series band");
  EXPECT_EQ(band.front(), 'M');
  EXPECT_EQ(band.back(), 'Z');
  EXPECT_EQ(count(band, "L"), 5u);  // 3 upper + 3 lower vertices, one of them the M
  EXPECT_NE(s.find(">Depth [mm]<"), std::string::npos);
  EXPECT_NE(s.find(">Force [N]<"), std::string::npos);
  EXPECT_EQ(count(s, "class=\"legend\""), 1u);
  EXPECT_NE(s.find(">mean<"), std::string::npos);
}

TEST(SvgPlot, NonFiniteValuesBreakTheLine) {
  svg::Plot p;
  const double nan = std::nan("");
  p.series.push_back(svg::Series::line("", {0, 1, 2, 3, 4}, {0, 1, nan, 3, 4}));
  const std::string d = path_d(svg::render(p), "series line");
  EXPECT_EQ(count(d, "M"), 2u);
  EXPECT_EQ(count(d, "L"), 2u);
}

TEST(SvgPlot, EmptyPlotSaysNoData) {
  svg::Plot p;
  const std::string s = svg::render(p);
  EXPECT_NE(s.find(">no data<"), std::string::npos);
  EXPECT_EQ(count(s, "class=\"series"), 0u);
}

TEST(SvgPlot, AutoLegendAvoidsTheData) {
  svg::Plot p;  // falling line from top-left to bottom-right: top-left and bottom-right corners are taken
  std::vector<double> x, y;
  for (int i = 0; i <= 100; ++i) {
    x.push_back(i);
    y.push_back(100 - i);
  }
  p.series.push_back(svg::Series::line("falling", x, y));
  const std::string s = svg::render(p);
  const std::regex re("class=\"legend\"[^>]*><rect x=\"([0-9.]+)\" y=\"([0-9.]+)\"");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(s, m, re));
  EXPECT_GT(std::stod(m[1]), 235.0);  // right half of the 64..406 plot area
  EXPECT_LT(std::stod(m[2]), 144.0);  // top half of 12..276
}

TEST(SvgFigure, SharedYRangeAcrossPanels) {
  svg::Figure f;
  f.columns = 2;
  for (double top : {10.0, 100.0}) {
    svg::Plot p;
    p.series.push_back(svg::Series::line("", {0, 1}, {0, top}));
    f.panels.push_back(p);
  }
  const std::string s = svg::render(f);
  EXPECT_EQ(count(s, "class=\"plot\""), 2u);
  EXPECT_EQ(count(s, ">100</text>"), 2u);  // both panels go to 100
  f.share_y = false;
  EXPECT_EQ(count(svg::render(f), ">100</text>"), 1u);
  // clip-path ids are unique within the figure
  const std::regex re("clipPath id=\"([^\"]+)\"");
  std::set<std::string> ids;
  for (auto it = std::sregex_iterator(s.begin(), s.end(), re); it != std::sregex_iterator(); ++it)
    ids.insert((*it)[1]);
  EXPECT_EQ(ids.size(), 2u);
}

TEST(SvgPlot, BadSizeThrowsInputError) {
  svg::Plot p;
  p.width_px = 0;
  EXPECT_THROW(svg::render(p), terrafit::InputError);
}

TEST(Html, PageIsSelfContainedAndEscaped) {
  html::Page page;
  page.title = "Report <1>";
  page.add_section("a b", "First & only").paragraph("x < y");
  page.add_section("two", "Second");
  html::Table t;
  t.header = {"RMSE [N]"};
  t.rows.push_back({html::Cell{"1.5", html::Mark::kGood, true, {}}});
  page.sections[1].table(t).verdict("yes", html::Mark::kGood, "lowest", "F = 3 N");
  const std::string s = page.render();
  EXPECT_EQ(s.rfind("<!DOCTYPE html>", 0), 0u);
  EXPECT_EQ(s.find("<script"), std::string::npos);
  EXPECT_EQ(s.find("http"), std::string::npos);  // no external resource at all
  EXPECT_NE(s.find("<title>Report &lt;1&gt;</title>"), std::string::npos);
  EXPECT_NE(s.find("<section id=\"a-b\">"), std::string::npos);
  EXPECT_NE(s.find("href=\"#a-b\""), std::string::npos);
  EXPECT_NE(s.find("<p>x &lt; y</p>"), std::string::npos);
  EXPECT_NE(s.find("<td class=\"num good\">1.5</td>"), std::string::npos);
  EXPECT_NE(s.find("badge good\">yes</span>lowest"), std::string::npos);
}

TEST(Html, NumbersUseSignificantDigits) {
  EXPECT_EQ(html::format_number(1234.5678, 4), "1235");
  EXPECT_EQ(html::format_number(0.012345, 3), "0.0123");
  EXPECT_EQ(html::format_number(0.91888, 4), "0.9189");
  EXPECT_EQ(html::format_number(std::nan(""), 4), "n/a");
  EXPECT_EQ(html::format_number(1.5e-5, 4), "1.500e-05");
  EXPECT_EQ(html::format_interval(1.0, 0.5, 1.5, 2), "1.0 [0.50, 1.5]");
}
