#pragma once
/// \file report.hpp
/// The HTML report of `compare` and `train`: one self-contained file (report.html) with the
/// summary tables (sortable by clicking a column header, with a few lines of inline JavaScript)
/// and every figure inline as SVG. No external resource, no network access.

#include <string>
#include <vector>

#include "subgoal/figures/figure.hpp"

namespace subgoal::cli {

struct ReportTable {
  std::string id;       ///< HTML id (letters, digits, '-')
  std::string caption;  ///< shown above the table
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::string row_key_column;         ///< header of the column whose cell names the row (data-key attribute)
  std::vector<std::string> row_keys;  ///< when not empty: the rows' data-key values (instead of row_key_column)
};

struct ReportFigure {
  std::string caption;
  figures::Figure figure;
};

struct Report {
  std::string title;
  std::vector<std::string> paragraphs;  ///< plain text (escaped), shown under the title
  std::vector<ReportTable> tables;
  std::vector<ReportFigure> figures;
};

/// The report as one HTML document. Each figure's SVG is inlined with its ids prefixed ("f3-")
/// so that figures do not share glyph definitions. Cells that parse as numbers sort numerically.
std::string render_report(const Report& report);
/// Writes render_report(report) to `path` atomically.
void write_report(const Report& report, const std::string& path);

}  // namespace subgoal::cli
