// A small SVG plotting layer for terrafit's HTML reports: line, scatter and band series, shaded x-intervals,
// reference lines, linear axes with "nice" ticks, axis labels with units, legends, and multi-panel figures.
// Output is a self-contained <svg> element (no scripts, no external fonts or styles) meant to be inlined in
// an HTML page (see html.h) or written to an .svg file. Every user-supplied string is XML-escaped.
//
// Usage:
//   svg::Plot p;
//   p.title = "Quartz sand 2";
//   p.x = {"Depth", "mm"};
//   p.y = {"Force", "N"};
//   p.series.push_back(svg::Series::band("mean +/- SD", z, lo, hi, "#1f77b4"));
//   p.series.push_back(svg::Series::line("hemispherical", z, f, "#1f77b4"));
//   std::string markup = svg::render(p);
//
// Coordinates are data units (whatever the caller chose: the report plots mm, N and kPa). Non-finite points
// are skipped: a line is broken there, a band is split into separate pieces. Rendering never throws on data
// (empty plots get a 0..1 axis and a "no data" note); it throws InputError only for a negative or non-finite
// size.
#pragma once

#include <limits>
#include <string>
#include <string_view>
#include <vector>

namespace terrafit::report::svg {

inline constexpr double kAuto = std::numeric_limits<double>::quiet_NaN();

// Escapes & < > " ' for XML text and attribute values.
std::string escape(std::string_view text);

// "Nice" axis ticks (Heckbert 1990, "Nice numbers for graph labels", Graphics Gems): the step is
// {1, 2, 2.5, 5} x 10^k, chosen so that about `target_count` ticks cover [lo, hi]; `lo`/`hi` of the result
// are the data range rounded outwards to whole steps. lo == hi is widened to a unit range around the value.
struct Ticks {
  double lo = 0.0, hi = 1.0, step = 0.2;
  std::vector<double> values;  // lo, lo + step, ..., hi (exact multiples of step, "-0" normalised to 0)
};
Ticks nice_ticks(double lo, double hi, int target_count = 6);
// A tick label with just enough decimals for `step` (e.g. step 2.5 -> one decimal; step 20 -> none).
std::string format_tick(double value, double step);

// The default colour cycle (colour-blind-friendly, Okabe & Ito 2008), as CSS hex colours.
const std::vector<std::string>& palette();
// palette()[i % size]
const std::string& palette_color(std::size_t i);

enum class SeriesKind {
  kLine,     // polyline through (x, y)
  kScatter,  // a circle at every (x, y)
  kBand,     // filled area between y_low and y_high over x (e.g. mean +/- SD, a confidence band)
};

struct Series {
  SeriesKind kind = SeriesKind::kLine;
  std::string label;                  // legend text; empty = not shown in the legend
  std::vector<double> x, y;           // y unused for bands
  std::vector<double> y_low, y_high;  // bands only; same length as x
  std::string color;                  // CSS colour; empty = palette colour by series index
  double line_width_px = 2.0;         // lines (and band outline if > 0 with outline = true)
  bool dashed = false;                // lines: dashed stroke
  double marker_radius_px = 2.5;      // scatter
  double opacity = 1.0;               // stroke/fill opacity; bands default to 0.22 via Series::band
  bool outline = false;               // bands: also stroke the upper and lower edges

  static Series line(std::string label, std::vector<double> x, std::vector<double> y, std::string color = {},
                     bool dashed = false);
  static Series scatter(std::string label, std::vector<double> x, std::vector<double> y,
                        std::string color = {});
  static Series band(std::string label, std::vector<double> x, std::vector<double> low,
                     std::vector<double> high, std::string color = {}, double opacity = 0.22);
};

// A shaded vertical span x_low..x_high (e.g. "constant cross-section, Z > 35 mm"), drawn behind the data.
struct Interval {
  double x_low = 0.0, x_high = 0.0;
  std::string label;  // written at the top of the span
  std::string color = "#888888";
  double opacity = 0.12;
};

// A horizontal (y = value) or vertical (x = value) reference line, drawn dashed behind the data.
struct RefLine {
  bool horizontal = true;
  double value = 0.0;
  std::string label;
  std::string color = "#555555";
};

struct Axis {
  std::string label;   // quantity, e.g. "Depth"
  std::string unit;    // e.g. "mm"; rendered as "Depth [mm]" (omitted when empty)
  double min = kAuto;  // kAuto = from the data, rounded out to a nice tick
  double max = kAuto;
  // Extend the automatic range to include 0; a lower end less than 5 % of the range below 0 is snapped to 0.
  bool include_zero = false;
  int target_ticks = 6;
  bool grid = true;           // light grid lines at the ticks
  std::string title() const;  // "label [unit]"
};

enum class LegendPosition { kAuto, kTopLeft, kTopRight, kBottomLeft, kBottomRight, kNone };

struct Plot {
  std::string title;
  Axis x, y;
  std::vector<Series> series;
  std::vector<Interval> intervals;
  std::vector<RefLine> lines;
  LegendPosition legend = LegendPosition::kAuto;  // kAuto: the corner that hides the fewest data points
  double width_px = 420.0;
  double height_px = 320.0;
  std::string note;  // small grey text under the title (e.g. "n = 5 replicates")
};

// Panels laid out in a grid (row-major), each with its own axes, in one <svg>.
struct Figure {
  std::string title;  // drawn above the panels (may be empty)
  std::vector<Plot> panels;
  int columns = 3;  // panels per row (clamped to 1..panels.size())
  // All panels share one x range / one y range when true (side-by-side comparison is then honest). Only
  // automatic limits (kAuto) are unified; a panel's explicit min/max is kept.
  bool share_x = true;
  bool share_y = true;
};

// Renders a single plot or a figure as one <svg> element with a viewBox (it scales to its container).
// Element classes (stable, tested): "plot" (panel group), "series line|scatter|band", "interval", "refline",
// "tick", "grid", "axis-label", "legend", "title".
std::string render(const Plot& plot);
std::string render(const Figure& figure);

}  // namespace terrafit::report::svg
