#pragma once
/// \file heatmap.hpp
/// Map figures: a grid world's cells coloured by a value (the paper's Figures 3, 5 and 9) and a
/// continuous arena with binned values (Figure 10), each with a labelled colour bar drawn with the
/// same colour stops as the cells and a legend of the markers below the map.

#include <optional>
#include <string>
#include <vector>

#include "subgoal/figures/figure.hpp"
#include "subgoal/types.hpp"

namespace subgoal::figures {

/// What a grid-world heatmap shows. Cells are addressed by (row, col) of a rows x cols grid.
struct GridHeatmap {
  int rows = 0;
  int cols = 0;
  std::vector<bool> wall;          ///< rows*cols, row-major; walls drawn dark grey
  std::vector<double> value;       ///< rows*cols; NaN = no value (drawn white)
  bool show_values = true;         ///< false: free cells drawn white (only the markers are shown)
  std::optional<Cell> start;       ///< an "S" in the cell
  std::optional<Cell> goal;        ///< drawn white with a "G"
  std::vector<Cell> ground_truth;  ///< outlined (white inside a black line)
  std::vector<Cell> subgoals;      ///< vermillion dots
  std::vector<Cell> highlight;     ///< e.g. an initiation set: its boundary drawn dashed
  /// Optional policy arrows: rows*cols entries, -1 none, 0 up, 1 down, 2 left, 3 right, 4 other (dot).
  std::vector<int> arrows;
  std::string title;
  std::string value_label = "value";  ///< the colour bar's label
  /// Side of one cell in points; shrunk so that the grid stays within 560 pt per side.
  double cell_size = 12.0;
  bool colorbar = true;  ///< a colour bar (when some value is finite and show_values)
  bool legend = true;    ///< a legend of the markers present (ground truth, subgoals, ...)
};

/// Where heatmap_figure puts things, in points.
struct HeatmapLayout {
  double width = 0, height = 0;
  double grid_x = 0, grid_y = 0;  ///< top-left corner of cell (0, 0)
  double cell = 0;                ///< cell side
  bool colorbar = false;
  double bar_x = 0, bar_y = 0, bar_w = 0, bar_h = 0;  ///< the gradient; value lo at the bottom, hi at the top
  double lo = 0, hi = 0;                              ///< the colour scale's range
  double legend_y = 0;                                ///< top of the legend rows (0: no legend)
};
/// The layout heatmap_figure uses. Cell (r, c) covers [grid_x + c*cell, +cell) x [grid_y + r*cell, +cell).
/// The colour scale spans lo = min(0, min v) to hi = max(0, max v) over finite values (value / max
/// for non-negative data); a cell's colour is sequential_color((v - lo) / (hi - lo)), or
/// sequential_color(0) when hi == lo. Throws subgoal::Error if rows or cols is negative or above 4096.
HeatmapLayout heatmap_layout(const GridHeatmap& spec);
/// The heatmap as a figure. Vectors shorter than rows*cols read as "no wall"/NaN/no arrow; cells
/// outside the grid are ignored. Throws as heatmap_layout.
Figure heatmap_figure(const GridHeatmap& spec);

/// A standalone horizontal colour bar (e.g. below a grid of heatmaps that share one scale).
Figure colorbar_figure(const std::string& label, double lo, double hi, double length = 200.0);
/// A standalone legend of the grid heatmap's markers (ground truth, subgoals, start, goal).
Figure marker_legend_figure(bool ground_truth, bool subgoals, bool highlight, double max_width = 400.0);

/// An axis-aligned box in arena units.
struct Box {
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;
};
/// A continuous arena (y up) with values on bins, like the paper's Figure 10.
struct ArenaMap {
  double width = 1.0, height = 1.0;                 ///< arena size in arena units
  std::vector<Box> bins;                            ///< shaded by value / max (white = 0)
  std::vector<double> bin_values;                   ///< one per bin
  std::vector<Box> wall_boxes;                      ///< filled dark grey
  std::vector<Box> wall_segments;                   ///< lines from (x0, y0) to (x1, y1)
  std::optional<Box> goal;                          ///< outlined green
  std::vector<Box> doorways;                        ///< outlined blue (ground truth)
  std::vector<std::pair<double, double>> starts;    ///< "S"
  std::vector<std::pair<double, double>> subgoals;  ///< black dots
  double subgoal_radius = 0.02;                     ///< in arena units
  std::string title;
  std::string value_label = "value";
  double points_per_unit = 150.0;  ///< scale; the arena is kept within 600 pt per side
};
/// Where arena_figure puts things, in points.
struct ArenaLayout {
  double width = 0, height = 0;
  double arena_x = 0, arena_y = 0, scale = 1;  ///< arena point (x, y) -> (arena_x + x*scale, arena_y + (H - y)*scale)
  double bar_x = 0, bar_y = 0, bar_w = 0, bar_h = 0;  ///< horizontal colour bar: 0 left, max right
  double max_value = 0;
};
ArenaLayout arena_layout(const ArenaMap& spec);
/// Bins are coloured by a white-to-dark-red lightness ramp (arena_color), which the colour bar repeats.
Figure arena_figure(const ArenaMap& spec);
/// The arena ramp: white at 0, (178, 24, 43) at 1, linear in sRGB; clamped; NaN is white.
Rgb arena_color(double t);

}  // namespace subgoal::figures
