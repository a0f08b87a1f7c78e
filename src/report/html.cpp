// Self-contained HTML page builder (see include/terrafit/report/html.h).
#include "terrafit/report/html.h"

#include "terrafit/io/number_format.h"
#include "terrafit/report/svg.h"

namespace terrafit::report::html {
namespace {

const char* mark_class(Mark m) {
  switch (m) {
    case Mark::kGood:
      return "good";
    case Mark::kBad:
      return "bad";
    case Mark::kNeutral:
      return "neutral";
    case Mark::kNone:
      break;
  }
  return "";
}

std::string sanitize_id(std::string_view id) {
  std::string out;
  for (char c : id) {
    const bool ok =
        (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '-' || c == '_';
    out += ok ? c : '-';
  }
  if (out.empty() || !((out[0] >= 'a' && out[0] <= 'z') || (out[0] >= 'A' && out[0] <= 'Z')))
    out = "s-" + out;
  return out;
}

constexpr const char* kStyle = R"CSS(
:root { color-scheme: light; }
body { font-family: "DejaVu Sans", Helvetica, Arial, sans-serif; color: #1a1a1a; background: #ffffff;
       margin: 0 auto; padding: 16px 28px 48px; max-width: 1320px; line-height: 1.45; font-size: 14px; }
h1 { font-size: 24px; margin: 8px 0 2px; }
h2 { font-size: 18px; margin: 34px 0 8px; padding-bottom: 4px; border-bottom: 2px solid #d9d9d9; }
p.subtitle { color: #555; margin: 0 0 12px; }
nav.toc { background: #f5f7fa; border: 1px solid #dde3ea; border-radius: 4px; padding: 8px 14px; }
nav.toc ol { margin: 4px 0; padding-left: 22px; columns: 2; }
nav.toc a { color: #0b4f8a; text-decoration: none; }
figure { margin: 10px 0 18px; }
figure svg { max-width: 100%; height: auto; display: block; }
figcaption { color: #444; font-size: 13px; margin-top: 4px; }
table { border-collapse: collapse; margin: 8px 0 4px; font-size: 13px; }
caption { text-align: left; font-weight: bold; padding: 4px 0; }
th, td { border: 1px solid #d0d0d0; padding: 3px 8px; }
th { background: #eef1f5; text-align: center; }
td.num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
td.txt { text-align: left; white-space: nowrap; }
td.wrap { white-space: normal; min-width: 220px; }
td.good { background: #e3f4e6; }
td.bad { background: #fbe3e1; }
td.neutral { background: #f3f3f3; }
p.note { color: #555; font-size: 12px; margin: 2px 0 14px; max-width: 1100px; }
div.verdict { margin: 6px 0; }
span.badge { display: inline-block; min-width: 88px; text-align: center; border-radius: 10px; padding: 1px 8px;
             font-weight: bold; font-size: 12px; margin-right: 8px; }
span.badge.good { background: #2e7d32; color: #fff; }
span.badge.bad { background: #c62828; color: #fff; }
span.badge.neutral { background: #757575; color: #fff; }
div.verdict .evidence { color: #555; font-size: 12.5px; margin-left: 104px; }
@media print { nav.toc { display: none; } h2 { page-break-before: auto; } figure { page-break-inside: avoid; } }
)CSS";

}  // namespace

std::string escape(std::string_view text) { return svg::escape(text); }

Section& Section::paragraph(std::string_view text) {
  blocks.push_back("<p>" + escape(text) + "</p>");
  return *this;
}

Section& Section::figure(std::string svg_markup, std::string_view caption) {
  std::string b = "<figure>" + std::move(svg_markup);
  if (!caption.empty()) b += "<figcaption>" + escape(caption) + "</figcaption>";
  b += "</figure>";
  blocks.push_back(std::move(b));
  return *this;
}

Section& Section::table(const Table& t) {
  std::string b = "<table>";
  if (!t.caption.empty()) b += "<caption>" + escape(t.caption) + "</caption>";
  if (!t.header.empty()) {
    b += "<thead><tr>";
    for (const auto& h : t.header) b += "<th>" + escape(h) + "</th>";
    b += "</tr></thead>";
  }
  b += "<tbody>";
  for (const auto& row : t.rows) {
    b += "<tr>";
    for (const Cell& c : row) {
      std::string cls = c.numeric ? "num" : (c.text.size() > 40 ? "txt wrap" : "txt");
      if (c.mark != Mark::kNone) cls += std::string(" ") + mark_class(c.mark);
      b += "<td class=\"" + cls + "\"";
      if (!c.title.empty()) b += " title=\"" + escape(c.title) + "\"";
      b += ">" + escape(c.text) + "</td>";
    }
    b += "</tr>";
  }
  b += "</tbody></table>";
  if (!t.note.empty()) b += "<p class=\"note\">" + escape(t.note) + "</p>";
  blocks.push_back(std::move(b));
  return *this;
}

Section& Section::bullets(const std::vector<std::string>& items) {
  std::string b = "<ul>";
  for (const auto& i : items) b += "<li>" + escape(i) + "</li>";
  b += "</ul>";
  blocks.push_back(std::move(b));
  return *this;
}

Section& Section::verdict(std::string_view badge, Mark mark, std::string_view statement,
                          std::string_view evidence) {
  std::string b = "<div class=\"verdict\"><span class=\"badge " + std::string(mark_class(mark)) + "\">" +
                  escape(badge) + "</span>" + escape(statement);
  if (!evidence.empty()) b += "<div class=\"evidence\">" + escape(evidence) + "</div>";
  b += "</div>";
  blocks.push_back(std::move(b));
  return *this;
}

Section& Section::raw(std::string markup) {
  blocks.push_back(std::move(markup));
  return *this;
}

Section& Page::add_section(std::string id, std::string title_text) {
  Section s;
  s.id = std::move(id);
  s.title = std::move(title_text);
  sections.push_back(std::move(s));
  return sections.back();
}

std::string Page::render() const {
  std::string o = "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n";
  o += "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n";
  o += "<title>" + escape(title) + "</title>\n<style>" + kStyle + "</style>\n</head>\n<body>\n";
  o += "<h1>" + escape(title) + "</h1>\n";
  if (!subtitle.empty()) o += "<p class=\"subtitle\">" + escape(subtitle) + "</p>\n";
  if (sections.size() > 1) {
    o += "<nav class=\"toc\"><strong>Contents</strong><ol>";
    for (const Section& s : sections)
      o += "<li><a href=\"#" + sanitize_id(s.id) + "\">" + escape(s.title) + "</a></li>";
    o += "</ol></nav>\n";
  }
  for (const Section& s : sections) {
    o += "<section id=\"" + sanitize_id(s.id) + "\">\n<h2>" + escape(s.title) + "</h2>\n";
    for (const std::string& b : s.blocks) o += b + "\n";
    o += "</section>\n";
  }
  o += "</body>\n</html>\n";
  return o;
}

std::string format_number(double value, int digits) { return io::number::readable(value, digits); }

std::string format_interval(double value, double low, double high, int digits) {
  return io::number::readable_interval(value, low, high, digits);
}

}  // namespace terrafit::report::html
