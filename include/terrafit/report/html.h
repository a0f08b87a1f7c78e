// Self-contained HTML page builder for terrafit reports: one file with inline CSS and inline SVG figures,
// no scripts, no external resources (it opens offline and prints). Text is HTML-escaped unless a function
// says it takes markup.
//
//   html::Page page;
//   page.title = "terrafit comparison report";
//   html::Section& s = page.add_section("fig7", "Figure 7: force against depth");
//   s.paragraph("Mean of 5 replicates, band = +/- 1 SD.");
//   s.figure(svg::render(figure), "Force-depth curves, one panel per sand.");
//   s.table(table);
//   std::string text = page.render();
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace terrafit::report::html {

// Escapes & < > " ' (same rules as svg::escape).
std::string escape(std::string_view text);

// Verdict classes used for cells and conclusion lines; rendered as coloured badges.
enum class Mark { kNone, kGood, kBad, kNeutral };

struct Cell {
  std::string text;         // plain text (escaped on output)
  Mark mark = Mark::kNone;  // colours the cell
  bool numeric = true;      // right-aligned with tabular figures
  std::string title;        // tooltip (e.g. the unrounded value); empty = none

  // Implicit from text, so that rows can be written as {{"1.5"}, {"2.0", Mark::kGood}}.
  Cell(std::string text_ = {}, Mark mark_ = Mark::kNone, bool numeric_ = true, std::string title_ = {})
      : text(std::move(text_)), mark(mark_), numeric(numeric_), title(std::move(title_)) {}
  Cell(const char* text_, Mark mark_ = Mark::kNone) : Cell(std::string(text_), mark_) {}
};
inline Cell text_cell(std::string t, Mark m = Mark::kNone) { return Cell{std::move(t), m, false, {}}; }

struct Table {
  std::string caption;              // shown above the table
  std::vector<std::string> header;  // column headings (may carry units, e.g. "RMSE [N]")
  std::vector<std::vector<Cell>> rows;
  std::string note;  // small print under the table (sources, definitions)
};

// One titled section; blocks are HTML fragments appended in order by the builder functions.
struct Section {
  std::string id;  // anchor (letters, digits, '-', '_' kept; others replaced by '-')
  std::string title;
  std::vector<std::string> blocks;

  Section& paragraph(std::string_view text);
  // Inline SVG markup (from svg::render) with a caption under it.
  Section& figure(std::string svg_markup, std::string_view caption);
  Section& table(const Table& t);
  Section& bullets(const std::vector<std::string>& items);
  // A conclusion line: badge ("yes", "no", "partly", "not testable") + statement + evidence.
  Section& verdict(std::string_view badge, Mark mark, std::string_view statement, std::string_view evidence);
  // Trusted markup (the caller has escaped any text in it).
  Section& raw(std::string markup);
};

struct Page {
  std::string title;
  std::string subtitle;  // a line under the title (data source, date, version)
  std::vector<Section> sections;

  Section& add_section(std::string id, std::string title);
  // The whole document: <!DOCTYPE html>, inline <style>, a table of contents, the sections.
  std::string render() const;
};

// Number formatting shared by reports: `digits` significant digits, no exponent for 1e-3 <= |v| < 1e6,
// "n/a" for NaN, "inf"/"-inf" for infinities.
std::string format_number(double value, int digits = 4);
// "value [low, high]" with the same formatting.
std::string format_interval(double value, double low, double high, int digits = 4);

}  // namespace terrafit::report::html
