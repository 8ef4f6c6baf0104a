#pragma once
/// \file grid.hpp
/// Comparison grids: panels (any figures) arranged in rows, with row labels, column labels, a
/// title and an optional footer (a shared legend or colour bar). Rows longer than `max_columns`
/// wrap onto further rows, and grids taller than a page continue on further pages, so any number
/// of panels can be drawn.

#include <string>
#include <vector>

#include "subgoal/figures/figure.hpp"

namespace subgoal::figures {

struct Grid {
  std::vector<std::vector<Figure>> panels;  ///< panels[row][column]; rows may be ragged
  std::vector<std::string> row_labels;      ///< left of each row (vertical text); extra labels are ignored
  std::vector<std::string> column_labels;   ///< above each column (above each panel when rows wrap)
  std::string title;
  std::vector<Figure> footers;      ///< drawn below the panels on every page, side by side (wrapping)
  int max_columns = 0;              ///< 0: no wrapping
  double max_page_height = 5000.0;  ///< points; a page holds at least one row of panels
};

/// The grid as one or more pages (each a Figure; pages after the first have "(page k of n)" in the
/// title). Cells are sized to the largest panel, panels centred in them. Never throws.
std::vector<Figure> compose_grid(const Grid& grid);

}  // namespace subgoal::figures
