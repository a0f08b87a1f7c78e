// SVG plotting layer (see include/terrafit/report/svg.h).
#include "terrafit/report/svg.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <map>

#include "terrafit/error.h"
#include "terrafit/io/number_format.h"

namespace terrafit::report::svg {
namespace {

constexpr const char* kFont = "DejaVu Sans, Helvetica, Arial, sans-serif";
constexpr double kCharWidth11 = 6.4;  // average glyph advance at 11 px (DejaVu Sans is wide) [px]

// A coordinate ("12.5", "3", "-0.25"): a non-finite one drawn at 0, any clamped to +-1e6 px.
std::string num(double v) {
  return io::number::fixed_trimmed(std::clamp(std::isfinite(v) ? v : 0.0, -1e6, 1e6), 2);
}

struct Range {
  double lo = kAuto, hi = kAuto;
  bool valid() const { return std::isfinite(lo) && std::isfinite(hi); }
  void add(double v) {
    if (!std::isfinite(v)) return;
    if (!std::isfinite(lo) || v < lo) lo = v;
    if (!std::isfinite(hi) || v > hi) hi = v;
  }
  void merge(const Range& o) {
    add(o.lo);
    add(o.hi);
  }
};

// Raw data range along x or y (no rounding, no explicit limits).
Range data_range(const Plot& p, bool x_axis) {
  Range r;
  for (const Series& s : p.series) {
    if (x_axis) {
      for (double v : s.x) r.add(v);
    } else if (s.kind == SeriesKind::kBand) {
      const std::size_t n = std::min({s.x.size(), s.y_low.size(), s.y_high.size()});
      for (std::size_t i = 0; i < n; ++i) {
        r.add(s.y_low[i]);
        r.add(s.y_high[i]);
      }
    } else {
      for (double v : s.y) r.add(v);
    }
  }
  for (const RefLine& l : p.lines)
    if (l.horizontal != x_axis) r.add(l.value);
  if (x_axis)
    for (const Interval& iv : p.intervals) {
      // Only finite interval ends that lie inside the data extend the range: an interval "Z > 35 mm" with
      // x_high = inf must not blow the axis up.
      if (std::isfinite(iv.x_low) && r.valid() && iv.x_low <= r.hi) r.add(iv.x_low);
    }
  return r;
}

struct ResolvedAxis {
  double lo = 0.0, hi = 1.0;
  std::vector<double> ticks;
  double step = 0.2;
};

ResolvedAxis resolve(const Axis& axis, Range data) {
  if (axis.include_zero) data.add(0.0);
  const bool has_min = std::isfinite(axis.min), has_max = std::isfinite(axis.max);
  if (has_min) data.lo = axis.min;
  if (has_max) data.hi = axis.max;
  if (!data.valid()) {
    data.lo = has_max ? data.hi - 1.0 : 0.0;
    data.hi = has_max ? data.hi : data.lo + 1.0;
  }
  // A range that starts at 0 in substance (mean - SD dipping a little below zero near Z = 0) starts at 0: a
  // tick at -50 N under a force-depth curve says nothing and wastes a row of the plot.
  if (axis.include_zero && !has_min && data.lo < 0.0 && data.hi > 0.0 &&
      -data.lo < 0.05 * (data.hi - data.lo))
    data.lo = 0.0;
  const Ticks t = nice_ticks(data.lo, data.hi, axis.target_ticks);
  ResolvedAxis out;
  out.lo = has_min ? axis.min : t.lo;
  out.hi = has_max ? axis.max : t.hi;
  if (!(out.hi > out.lo)) {
    out.lo = t.lo;
    out.hi = t.hi;
  }
  out.step = t.step;
  const double eps = 1e-9 * (out.hi - out.lo);
  for (double v : t.values)
    if (v >= out.lo - eps && v <= out.hi + eps) out.ticks.push_back(v);
  return out;
}

struct LegendEntry {
  std::string label, color;
  bool line = false, band = false, scatter = false, dashed = false;
};

std::string series_color(const Series& s, std::size_t index) {
  return s.color.empty() ? palette_color(index) : s.color;
}

std::vector<LegendEntry> legend_entries(const Plot& p) {
  std::vector<LegendEntry> entries;
  std::map<std::string, std::size_t> by_label;
  for (std::size_t i = 0; i < p.series.size(); ++i) {
    const Series& s = p.series[i];
    if (s.label.empty()) continue;
    auto it = by_label.find(s.label);
    if (it == by_label.end()) {
      it = by_label.emplace(s.label, entries.size()).first;
      entries.push_back({s.label, series_color(s, i)});
    }
    LegendEntry& e = entries[it->second];
    if (s.kind == SeriesKind::kLine) {
      e.line = true;
      e.dashed = s.dashed;
      e.color = series_color(s, i);  // a line's colour wins over its band's
    }
    if (s.kind == SeriesKind::kBand) e.band = true;
    if (s.kind == SeriesKind::kScatter) e.scatter = true;
  }
  return entries;
}

std::atomic<unsigned> g_plot_counter{0};

class PanelRenderer {
 public:
  PanelRenderer(const Plot& p, double ox, double oy, const ResolvedAxis& xa, const ResolvedAxis& ya)
      : p_(p), xa_(xa), ya_(ya) {
    const double top = 12.0 + (p.title.empty() ? 0.0 : 18.0) + (p.note.empty() ? 0.0 : 14.0);
    px0_ = ox + 64.0;
    px1_ = ox + p.width_px - 14.0;
    py0_ = oy + top;
    py1_ = oy + p.height_px - 44.0;
    ox_ = ox;
    oy_ = oy;
    id_ = "tfp" + std::to_string(g_plot_counter.fetch_add(1));
  }

  std::string render() {
    std::string o;
    o += "<g class=\"plot\">";
    if (!p_.title.empty())
      o += "<text class=\"title\" x=\"" + num((px0_ + px1_) / 2) + "\" y=\"" + num(oy_ + 22) +
           "\" text-anchor=\"middle\" font-size=\"13\" font-weight=\"bold\">" + escape(p_.title) + "</text>";
    if (!p_.note.empty())
      o += "<text class=\"note\" x=\"" + num((px0_ + px1_) / 2) + "\" y=\"" +
           num(oy_ + (p_.title.empty() ? 22 : 37)) +
           "\" text-anchor=\"middle\" font-size=\"10.5\" fill=\"#666\">" + escape(p_.note) + "</text>";
    o += "<clipPath id=\"" + id_ + "-clip\"><rect x=\"" + num(px0_) + "\" y=\"" + num(py0_) + "\" width=\"" +
         num(px1_ - px0_) + "\" height=\"" + num(py1_ - py0_) + "\"/></clipPath>";
    o += "<rect x=\"" + num(px0_) + "\" y=\"" + num(py0_) + "\" width=\"" + num(px1_ - px0_) +
         "\" height=\"" + num(py1_ - py0_) + "\" fill=\"#ffffff\"/>";
    o += grid();
    o += "<g clip-path=\"url(#" + id_ + "-clip)\">";
    o += intervals();
    o += reflines();
    bool any = false;
    for (std::size_t i = 0; i < p_.series.size(); ++i)
      if (p_.series[i].kind == SeriesKind::kBand) any |= band(p_.series[i], i, o);
    for (std::size_t i = 0; i < p_.series.size(); ++i) {
      const Series& s = p_.series[i];
      if (s.kind == SeriesKind::kLine) any |= line(s, i, o);
      if (s.kind == SeriesKind::kScatter) any |= scatter(s, i, o);
    }
    o += "</g>";
    o += axes();
    if (!any)
      o += "<text class=\"no-data\" x=\"" + num((px0_ + px1_) / 2) + "\" y=\"" + num((py0_ + py1_) / 2) +
           "\" text-anchor=\"middle\" font-size=\"12\" fill=\"#999\">no data</text>";
    o += legend();
    o += "</g>";
    return o;
  }

 private:
  double sx(double v) const { return px0_ + (v - xa_.lo) / (xa_.hi - xa_.lo) * (px1_ - px0_); }
  double sy(double v) const { return py1_ - (v - ya_.lo) / (ya_.hi - ya_.lo) * (py1_ - py0_); }

  std::string grid() const {
    std::string o;
    if (p_.x.grid) {
      o += "<g class=\"grid\" stroke=\"#e6e6e6\" stroke-width=\"1\">";
      for (double t : xa_.ticks)
        o += "<line x1=\"" + num(sx(t)) + "\" y1=\"" + num(py0_) + "\" x2=\"" + num(sx(t)) + "\" y2=\"" +
             num(py1_) + "\"/>";
      o += "</g>";
    }
    if (p_.y.grid) {
      o += "<g class=\"grid\" stroke=\"#e6e6e6\" stroke-width=\"1\">";
      for (double t : ya_.ticks)
        o += "<line x1=\"" + num(px0_) + "\" y1=\"" + num(sy(t)) + "\" x2=\"" + num(px1_) + "\" y2=\"" +
             num(sy(t)) + "\"/>";
      o += "</g>";
    }
    return o;
  }

  std::string intervals() const {
    std::string o;
    for (const Interval& iv : p_.intervals) {
      double a = std::max(std::min(iv.x_low, iv.x_high), xa_.lo);
      double b = std::min(std::max(iv.x_low, iv.x_high), xa_.hi);
      if (!(b > a)) continue;
      o += "<g class=\"interval\"><rect x=\"" + num(sx(a)) + "\" y=\"" + num(py0_) + "\" width=\"" +
           num(sx(b) - sx(a)) + "\" height=\"" + num(py1_ - py0_) + "\" fill=\"" + escape(iv.color) +
           "\" fill-opacity=\"" + num(iv.opacity) + "\"/>";
      if (!iv.label.empty())
        o += "<text x=\"" + num((sx(a) + sx(b)) / 2) + "\" y=\"" + num(py0_ + 12) +
             "\" text-anchor=\"middle\" font-size=\"10\" fill=\"#555\">" + escape(iv.label) + "</text>";
      o += "</g>";
    }
    return o;
  }

  std::string reflines() const {
    std::string o;
    for (const RefLine& l : p_.lines) {
      if (!std::isfinite(l.value)) continue;
      const std::string c = escape(l.color);
      if (l.horizontal) {
        if (l.value < ya_.lo || l.value > ya_.hi) continue;
        const double y = sy(l.value);
        o += "<g class=\"refline\"><line x1=\"" + num(px0_) + "\" y1=\"" + num(y) + "\" x2=\"" + num(px1_) +
             "\" y2=\"" + num(y) + "\" stroke=\"" + c + "\" stroke-width=\"1\" stroke-dasharray=\"5 4\"/>";
        if (!l.label.empty())
          o += "<text x=\"" + num(px1_ - 4) + "\" y=\"" + num(y - 4) +
               "\" text-anchor=\"end\" font-size=\"10\" fill=\"" + c + "\">" + escape(l.label) + "</text>";
      } else {
        if (l.value < xa_.lo || l.value > xa_.hi) continue;
        const double x = sx(l.value);
        o += "<g class=\"refline\"><line x1=\"" + num(x) + "\" y1=\"" + num(py0_) + "\" x2=\"" + num(x) +
             "\" y2=\"" + num(py1_) + "\" stroke=\"" + c + "\" stroke-width=\"1\" stroke-dasharray=\"5 4\"/>";
        if (!l.label.empty())
          o += "<text x=\"" + num(x + 4) + "\" y=\"" + num(py1_ - 6) + "\" font-size=\"10\" fill=\"" + c +
               "\">" + escape(l.label) + "</text>";
      }
      o += "</g>";
    }
    return o;
  }

  bool band(const Series& s, std::size_t index, std::string& o) const {
    const std::size_t n = std::min({s.x.size(), s.y_low.size(), s.y_high.size()});
    std::string d;
    std::size_t i = 0;
    bool drew = false;
    std::string edges;
    while (i < n) {
      auto ok = [&](std::size_t k) {
        return std::isfinite(s.x[k]) && std::isfinite(s.y_low[k]) && std::isfinite(s.y_high[k]);
      };
      while (i < n && !ok(i)) ++i;
      std::size_t j = i;
      while (j < n && ok(j)) ++j;
      if (j > i) {
        for (std::size_t k = i; k < j; ++k)
          d += (k == i ? "M" : "L") + num(sx(s.x[k])) + " " + num(sy(s.y_high[k]));
        for (std::size_t k = j; k-- > i;) d += "L" + num(sx(s.x[k])) + " " + num(sy(s.y_low[k]));
        d += "Z";
        if (s.outline) {
          for (std::size_t k = i; k < j; ++k)
            edges += (k == i ? "M" : "L") + num(sx(s.x[k])) + " " + num(sy(s.y_high[k]));
          for (std::size_t k = i; k < j; ++k)
            edges += (k == i ? "M" : "L") + num(sx(s.x[k])) + " " + num(sy(s.y_low[k]));
        }
        drew = true;
      }
      i = j;
    }
    if (!drew) return false;
    const std::string c = escape(series_color(s, index));
    o += "<path class=\"series band\" d=\"" + d + "\" fill=\"" + c + "\" fill-opacity=\"" + num(s.opacity) +
         "\" stroke=\"none\"/>";
    if (!edges.empty())
      o += "<path class=\"series band-edge\" d=\"" + edges + "\" fill=\"none\" stroke=\"" + c +
           "\" stroke-width=\"0.8\" stroke-opacity=\"0.6\"/>";
    return true;
  }

  bool line(const Series& s, std::size_t index, std::string& o) const {
    const std::size_t n = std::min(s.x.size(), s.y.size());
    std::string d;
    bool pen_down = false;
    for (std::size_t i = 0; i < n; ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) {
        pen_down = false;
        continue;
      }
      d += (pen_down ? "L" : "M") + num(sx(s.x[i])) + " " + num(sy(s.y[i]));
      pen_down = true;
    }
    if (d.empty()) return false;
    o += "<path class=\"series line\" d=\"" + d + "\" fill=\"none\" stroke=\"" +
         escape(series_color(s, index)) + "\" stroke-width=\"" + num(s.line_width_px) +
         "\" stroke-linejoin=\"round\" stroke-linecap=\"round\"";
    if (s.dashed) o += " stroke-dasharray=\"7 4\"";
    if (s.opacity < 1.0) o += " stroke-opacity=\"" + num(s.opacity) + "\"";
    o += "/>";
    return true;
  }

  bool scatter(const Series& s, std::size_t index, std::string& o) const {
    const std::size_t n = std::min(s.x.size(), s.y.size());
    std::string body;
    for (std::size_t i = 0; i < n; ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      body += "<circle cx=\"" + num(sx(s.x[i])) + "\" cy=\"" + num(sy(s.y[i])) + "\" r=\"" +
              num(s.marker_radius_px) + "\"/>";
    }
    if (body.empty()) return false;
    o += "<g class=\"series scatter\" fill=\"" + escape(series_color(s, index)) + "\"";
    if (s.opacity < 1.0) o += " fill-opacity=\"" + num(s.opacity) + "\"";
    o += ">" + body + "</g>";
    return true;
  }

  std::string axes() const {
    std::string o;
    o += "<rect class=\"frame\" x=\"" + num(px0_) + "\" y=\"" + num(py0_) + "\" width=\"" + num(px1_ - px0_) +
         "\" height=\"" + num(py1_ - py0_) + "\" fill=\"none\" stroke=\"#444\" stroke-width=\"1\"/>";
    o += "<g class=\"tick x\" font-size=\"11\" fill=\"#222\" text-anchor=\"middle\">";
    for (double t : xa_.ticks) {
      const double x = sx(t);
      o += "<line x1=\"" + num(x) + "\" y1=\"" + num(py1_) + "\" x2=\"" + num(x) + "\" y2=\"" +
           num(py1_ + 4) + "\" stroke=\"#444\"/><text x=\"" + num(x) + "\" y=\"" + num(py1_ + 16) + "\">" +
           escape(io::number::axis_tick(t, xa_.step)) + "</text>";
    }
    o += "</g><g class=\"tick y\" font-size=\"11\" fill=\"#222\" text-anchor=\"end\">";
    for (double t : ya_.ticks) {
      const double y = sy(t);
      o += "<line x1=\"" + num(px0_ - 4) + "\" y1=\"" + num(y) + "\" x2=\"" + num(px0_) + "\" y2=\"" +
           num(y) + "\" stroke=\"#444\"/><text x=\"" + num(px0_ - 7) + "\" y=\"" + num(y + 4) + "\">" +
           escape(io::number::axis_tick(t, ya_.step)) + "</text>";
    }
    o += "</g>";
    const std::string xt = p_.x.title(), yt = p_.y.title();
    if (!xt.empty())
      o += "<text class=\"axis-label x\" x=\"" + num((px0_ + px1_) / 2) + "\" y=\"" + num(py1_ + 34) +
           "\" text-anchor=\"middle\" font-size=\"12\">" + escape(xt) + "</text>";
    if (!yt.empty()) {
      const double cx = ox_ + 14, cy = (py0_ + py1_) / 2;
      o += "<text class=\"axis-label y\" x=\"" + num(cx) + "\" y=\"" + num(cy) +
           "\" text-anchor=\"middle\" font-size=\"12\" transform=\"rotate(-90 " + num(cx) + " " + num(cy) +
           ")\">" + escape(yt) + "</text>";
    }
    return o;
  }

  std::string legend() const {
    if (p_.legend == LegendPosition::kNone) return {};
    const std::vector<LegendEntry> entries = legend_entries(p_);
    if (entries.empty()) return {};
    std::size_t longest = 0;
    for (const auto& e : entries) longest = std::max(longest, e.label.size());
    const double row = 15.0;
    const double w = std::min(34.0 + kCharWidth11 * static_cast<double>(longest), px1_ - px0_ - 8.0);
    const double h = 6.0 + row * static_cast<double>(entries.size());
    const double pad = 6.0;
    struct Corner {
      LegendPosition pos;
      double x, y;
    };
    const Corner corners[] = {{LegendPosition::kTopLeft, px0_ + pad, py0_ + pad},
                              {LegendPosition::kTopRight, px1_ - pad - w, py0_ + pad},
                              {LegendPosition::kBottomRight, px1_ - pad - w, py1_ - pad - h},
                              {LegendPosition::kBottomLeft, px0_ + pad, py1_ - pad - h}};
    Corner chosen = corners[0];
    if (p_.legend == LegendPosition::kAuto) {
      std::size_t best = static_cast<std::size_t>(-1);
      for (const Corner& c : corners) {
        const std::size_t hidden = points_inside(c.x, c.y, w, h);
        if (hidden < best) {
          best = hidden;
          chosen = c;
        }
      }
    } else {
      for (const Corner& c : corners)
        if (c.pos == p_.legend) chosen = c;
    }
    std::string o = "<g class=\"legend\" font-size=\"11\">";
    o += "<rect x=\"" + num(chosen.x) + "\" y=\"" + num(chosen.y) + "\" width=\"" + num(w) + "\" height=\"" +
         num(h) + "\" fill=\"#ffffff\" fill-opacity=\"0.88\" stroke=\"#bbbbbb\" rx=\"3\"/>";
    for (std::size_t i = 0; i < entries.size(); ++i) {
      const LegendEntry& e = entries[i];
      const double y = chosen.y + 3.0 + row * (static_cast<double>(i) + 0.5);
      const double x = chosen.x + 6.0;
      const std::string c = escape(e.color);
      if (e.band)
        o += "<rect x=\"" + num(x) + "\" y=\"" + num(y - 5) + "\" width=\"20\" height=\"10\" fill=\"" + c +
             "\" fill-opacity=\"0.25\"/>";
      if (e.line) {
        o += "<line x1=\"" + num(x) + "\" y1=\"" + num(y) + "\" x2=\"" + num(x + 20) + "\" y2=\"" + num(y) +
             "\" stroke=\"" + c + "\" stroke-width=\"2\"";
        if (e.dashed) o += " stroke-dasharray=\"5 3\"";
        o += "/>";
      }
      if (e.scatter)
        o += "<circle cx=\"" + num(x + 10) + "\" cy=\"" + num(y) + "\" r=\"3\" fill=\"" + c + "\"/>";
      o += "<text x=\"" + num(x + 26) + "\" y=\"" + num(y + 4) + "\">" + escape(e.label) + "</text>";
    }
    o += "</g>";
    return o;
  }

  std::size_t points_inside(double bx, double by, double w, double h) const {
    std::size_t count = 0;
    auto test = [&](double x, double y) {
      if (!std::isfinite(x) || !std::isfinite(y)) return;
      const double X = sx(x), Y = sy(y);
      if (X >= bx && X <= bx + w && Y >= by && Y <= by + h) ++count;
    };
    for (const Series& s : p_.series) {
      if (s.kind == SeriesKind::kBand) {
        const std::size_t n = std::min({s.x.size(), s.y_low.size(), s.y_high.size()});
        for (std::size_t i = 0; i < n; ++i) {
          test(s.x[i], s.y_low[i]);
          test(s.x[i], s.y_high[i]);
        }
      } else {
        const std::size_t n = std::min(s.x.size(), s.y.size());
        for (std::size_t i = 0; i < n; ++i) test(s.x[i], s.y[i]);
        // Also sample between points so that steep line segments count.
        if (s.kind == SeriesKind::kLine)
          for (std::size_t i = 1; i < n; ++i) test(0.5 * (s.x[i] + s.x[i - 1]), 0.5 * (s.y[i] + s.y[i - 1]));
      }
    }
    return count;
  }

  const Plot& p_;
  const ResolvedAxis& xa_;
  const ResolvedAxis& ya_;
  double px0_, px1_, py0_, py1_, ox_, oy_;
  std::string id_;
};

void check_size(double w, double h) {
  if (!(std::isfinite(w) && std::isfinite(h) && w >= 120.0 && h >= 100.0 && w <= 20000.0 && h <= 20000.0))
    throw InputError("svg plot size must be finite and between 120x100 and 20000x20000 px, got " + num(w) +
                     "x" + num(h));
}

std::string svg_open(double w, double h, const std::string& label) {
  return "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"terrafit-plot\" viewBox=\"0 0 " + num(w) + " " +
         num(h) + "\" width=\"" + num(w) + "\" height=\"" + num(h) + "\" role=\"img\" aria-label=\"" +
         escape(label) + "\" font-family=\"" + kFont + "\">";
}

}  // namespace

std::string escape(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        // Control characters other than tab/newline are not allowed in XML 1.0: drop them.
        if (static_cast<unsigned char>(c) < 0x20 && c != '\t' && c != '\n' && c != '\r') break;
        out += c;
    }
  }
  return out;
}

Ticks nice_ticks(double lo, double hi, int target_count) {
  Ticks t;
  if (!std::isfinite(lo) || !std::isfinite(hi)) {
    lo = 0.0;
    hi = 1.0;
  }
  if (lo > hi) std::swap(lo, hi);
  if (hi - lo <= 1e-12 * std::max(std::fabs(lo), std::fabs(hi)) || hi == lo) {
    const double d = lo == 0.0 ? 1.0 : 0.1 * std::fabs(lo);
    lo -= d;
    hi += d;
  }
  target_count = std::clamp(target_count, 2, 50);
  const double raw = (hi - lo) / static_cast<double>(target_count - 1);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double f = raw / mag;
  // Round the raw step to the nearest nice value (geometric midpoints between candidates).
  double nice = 10.0;
  if (f < 1.45)
    nice = 1.0;
  else if (f < 2.25)
    nice = 2.0;
  else if (f < 3.5)
    nice = 2.5;
  else if (f < 7.1)
    nice = 5.0;
  t.step = nice * mag;
  const long k0 = static_cast<long>(std::floor(lo / t.step + 1e-9));
  const long k1 = static_cast<long>(std::ceil(hi / t.step - 1e-9));
  t.lo = static_cast<double>(k0) * t.step;
  t.hi = static_cast<double>(k1) * t.step;
  for (long k = k0; k <= k1; ++k) {
    double v = static_cast<double>(k) * t.step;
    // Snap to the step's decimal grid so 0.1 * 3 prints and compares as 0.3.
    const double scale = std::pow(10.0, std::max(0.0, -std::floor(std::log10(t.step)) + 2.0));
    v = std::round(v * scale) / scale;
    if (v == 0.0) v = 0.0;  // -0 -> 0
    t.values.push_back(v);
  }
  return t;
}

std::string format_tick(double value, double step) { return io::number::axis_tick(value, step); }

const std::vector<std::string>& palette() {
  static const std::vector<std::string> colors = {"#0072B2", "#D55E00", "#009E73", "#CC79A7",
                                                  "#E69F00", "#56B4E9", "#000000"};
  return colors;
}

const std::string& palette_color(std::size_t i) { return palette()[i % palette().size()]; }

Series Series::line(std::string label, std::vector<double> x, std::vector<double> y, std::string color,
                    bool dashed) {
  Series s;
  s.kind = SeriesKind::kLine;
  s.label = std::move(label);
  s.x = std::move(x);
  s.y = std::move(y);
  s.color = std::move(color);
  s.dashed = dashed;
  return s;
}

Series Series::scatter(std::string label, std::vector<double> x, std::vector<double> y, std::string color) {
  Series s;
  s.kind = SeriesKind::kScatter;
  s.label = std::move(label);
  s.x = std::move(x);
  s.y = std::move(y);
  s.color = std::move(color);
  return s;
}

Series Series::band(std::string label, std::vector<double> x, std::vector<double> low,
                    std::vector<double> high, std::string color, double opacity) {
  Series s;
  s.kind = SeriesKind::kBand;
  s.label = std::move(label);
  s.x = std::move(x);
  s.y_low = std::move(low);
  s.y_high = std::move(high);
  s.color = std::move(color);
  s.opacity = opacity;
  return s;
}

std::string Axis::title() const {
  if (unit.empty()) return label;
  if (label.empty()) return "[" + unit + "]";
  return label + " [" + unit + "]";
}

std::string render(const Plot& plot) {
  check_size(plot.width_px, plot.height_px);
  const ResolvedAxis xa = resolve(plot.x, data_range(plot, true));
  const ResolvedAxis ya = resolve(plot.y, data_range(plot, false));
  std::string o = svg_open(plot.width_px, plot.height_px, plot.title);
  o += PanelRenderer(plot, 0.0, 0.0, xa, ya).render();
  o += "</svg>";
  return o;
}

std::string render(const Figure& figure) {
  if (figure.panels.empty()) {
    Plot empty;
    empty.title = figure.title;
    return render(empty);
  }
  const std::size_t n = figure.panels.size();
  const std::size_t cols =
      std::clamp<std::size_t>(figure.columns < 1 ? 1 : static_cast<std::size_t>(figure.columns), 1, n);
  const std::size_t rows = (n + cols - 1) / cols;
  double cw = 0.0, ch = 0.0;
  for (const Plot& p : figure.panels) {
    check_size(p.width_px, p.height_px);
    cw = std::max(cw, p.width_px);
    ch = std::max(ch, p.height_px);
  }
  Range xs, ys;
  for (const Plot& p : figure.panels) {
    xs.merge(data_range(p, true));
    ys.merge(data_range(p, false));
  }
  const double title_h = figure.title.empty() ? 0.0 : 28.0;
  const double W = cw * static_cast<double>(cols), H = title_h + ch * static_cast<double>(rows);
  std::string o = svg_open(W, H, figure.title);
  if (!figure.title.empty())
    o += "<text class=\"title figure-title\" x=\"" + num(W / 2) +
         "\" y=\"20\" text-anchor=\"middle\" font-size=\"15\" font-weight=\"bold\">" + escape(figure.title) +
         "</text>";
  for (std::size_t i = 0; i < n; ++i) {
    const Plot& p = figure.panels[i];
    const ResolvedAxis xa = resolve(p.x, figure.share_x ? xs : data_range(p, true));
    const ResolvedAxis ya = resolve(p.y, figure.share_y ? ys : data_range(p, false));
    const double ox = cw * static_cast<double>(i % cols), oy = title_h + ch * static_cast<double>(i / cols);
    o += PanelRenderer(p, ox, oy, xa, ya).render();
  }
  o += "</svg>";
  return o;
}

}  // namespace terrafit::report::svg
