#include "cli/report.hpp"

#include <fmt/format.h>

#include "subgoal/figures/figure.hpp"
#include "subgoal/io.hpp"

namespace subgoal::cli {

namespace {

std::string escape(const std::string& s) { return figures::xml_escape(s); }

/// Replaces every occurrence of `from` with `to`.
void replace_all(std::string& s, const std::string& from, const std::string& to) {
  for (std::size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size()))
    s.replace(at, from.size(), to);
}

/// Cairo's SVG with its XML prolog removed and every id (and reference to one) prefixed, so that
/// several SVGs can live in one HTML document.
std::string inline_svg(const figures::Figure& f, const std::string& prefix) {
  std::string svg = figures::render(f, figures::Format::svg);
  const std::size_t start = svg.find("<svg");
  if (start != std::string::npos) svg.erase(0, start);
  replace_all(svg, "id=\"", "id=\"" + prefix);
  replace_all(svg, "href=\"#", "href=\"#" + prefix);
  replace_all(svg, "url(#", "url(#" + prefix);
  // Scale with the page: keep the viewBox, let CSS choose the width.
  const std::size_t w = svg.find(" width=\"");
  const std::size_t close = svg.find('>');
  if (w != std::string::npos && w < close) {
    const std::size_t e = svg.find('"', w + 8);
    svg.insert(e + 1, " style=\"max-width:100%;height:auto\"");
  }
  return svg;
}

constexpr const char* style = R"(
body{font-family:"DejaVu Sans",sans-serif;margin:24px;color:#111;max-width:1400px}
h1{font-size:22px}h2{font-size:17px;margin-top:28px}
table{border-collapse:collapse;font-size:13px;margin:8px 0}
th,td{border:1px solid #bbb;padding:3px 7px;text-align:left}
th{background:#eee;cursor:pointer;user-select:none}
th.asc::after{content:" \25B2"}th.desc::after{content:" \25BC"}
td.num{text-align:right;font-variant-numeric:tabular-nums}
figure{margin:16px 0}figcaption{font-size:13px;color:#333;margin-top:4px}
p.note{font-size:13px;color:#333}
)";

// Click a header to sort by that column (numbers numerically, "n/a" last); click again to reverse.
constexpr const char* script = R"(
document.querySelectorAll('table.sortable').forEach(function (table) {
  table.querySelectorAll('th').forEach(function (th, col) {
    th.addEventListener('click', function () {
      var asc = !th.classList.contains('asc');
      table.querySelectorAll('th').forEach(function (h) { h.classList.remove('asc', 'desc'); });
      th.classList.add(asc ? 'asc' : 'desc');
      var body = table.tBodies[0];
      var rows = Array.prototype.slice.call(body.rows);
      var key = function (r) { var t = r.cells[col].textContent; var v = parseFloat(t); return isNaN(v) ? t : v; };
      rows.sort(function (a, b) {
        var x = key(a), y = key(b);
        if (typeof x !== typeof y) return typeof x === 'number' ? -1 : 1;
        var c = x < y ? -1 : (x > y ? 1 : 0);
        return asc ? c : -c;
      });
      rows.forEach(function (r) { body.appendChild(r); });
    });
  });
});
)";

bool numeric(const std::string& s) {
  if (s.empty()) return false;
  const char c = s[0];
  return (c >= '0' && c <= '9') || ((c == '-' || c == '.') && s.size() > 1);
}

}  // namespace

std::string render_report(const Report& r) {
  std::string html = "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>" +
                     escape(r.title) + "</title>\n<style>" + style + "</style>\n</head>\n<body>\n<h1>" +
                     escape(r.title) + "</h1>\n";
  for (const auto& p : r.paragraphs) html += "<p class=\"note\">" + escape(p) + "</p>\n";
  for (const ReportTable& t : r.tables) {
    html += "<h2>" + escape(t.caption) + "</h2>\n<table class=\"sortable\" id=\"" + escape(t.id) + "\">\n<thead><tr>";
    std::size_t key_column = t.header.size();
    for (std::size_t c = 0; c < t.header.size(); ++c) {
      html += "<th>" + escape(t.header[c]) + "</th>";
      if (t.header[c] == t.row_key_column) key_column = c;
    }
    html += "</tr></thead>\n<tbody>\n";
    for (std::size_t i = 0; i < t.rows.size(); ++i) {
      const auto& row = t.rows[i];
      if (i < t.row_keys.size())
        html += "<tr data-key=\"" + escape(t.row_keys[i]) + "\">";
      else
        html += key_column < row.size() ? "<tr data-key=\"" + escape(row[key_column]) + "\">" : "<tr>";
      for (const auto& cell : row) html += (numeric(cell) ? "<td class=\"num\">" : "<td>") + escape(cell) + "</td>";
      html += "</tr>\n";
    }
    html += "</tbody>\n</table>\n";
  }
  if (!r.figures.empty()) html += "<h2>Figures</h2>\n";
  for (std::size_t i = 0; i < r.figures.size(); ++i) {
    html += "<figure>\n" + inline_svg(r.figures[i].figure, fmt::format("f{}-", i)) + "\n<figcaption>" +
            escape(r.figures[i].caption) + "</figcaption>\n</figure>\n";
  }
  html += "<script>" + std::string(script) + "</script>\n</body>\n</html>\n";
  return html;
}

void write_report(const Report& report, const std::string& path) { write_file_atomically(path, render_report(report)); }

}  // namespace subgoal::cli
