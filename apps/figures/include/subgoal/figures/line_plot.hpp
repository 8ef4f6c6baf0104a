#pragma once
/// \file line_plot.hpp
/// Learning curves: lines with interval bands, optional horizontal reference lines (an optimum),
/// on a linear or log10 y axis, with the legend outside the plot area.

#include <string>
#include <vector>

#include "subgoal/figures/figure.hpp"

namespace subgoal::figures {

/// One line, with an optional band (e.g. a 95% interval). Points whose x or y is not finite (or
/// y <= 0 on a log axis) are skipped: the line breaks there.
struct Series {
  std::string label;  ///< legend entry; an empty label is left out of the legend
  /// Empty: x = 1, 2, 3, ...; otherwise the first min(x.size(), y.size()) points are drawn.
  std::vector<double> x;
  std::vector<double> y;
  std::vector<double> lo;  ///< empty or same size as y (otherwise the band is not drawn)
  std::vector<double> hi;
  int style = -1;  ///< series_style index; -1 = the series' position
};
/// A horizontal line across the plot, e.g. the optimal expected steps.
struct ReferenceLine {
  double y = 0.0;
  std::string label;  ///< legend entry
};
struct LinePlot {
  std::string title;
  std::string x_label;
  std::string y_label;
  std::vector<Series> series;
  std::vector<ReferenceLine> references;  ///< drawn grey and dashed, listed in the legend after the series
  double width = 300.0;                   ///< size of the axes box in points (the legend is added to the right)
  double height = 200.0;
  bool log_y = false;  ///< log10 y axis; values and band ends <= 0 are moved to the axis bottom
  bool legend = true;  ///< false: no legend (e.g. one shared legend for a grid, see legend_figure)
};

/// Where line_plot_figure puts things, in points, and the axis ranges.
struct LinePlotLayout {
  double width = 0, height = 0;
  double plot_x = 0, plot_y = 0, plot_w = 0, plot_h = 0;  ///< the data area
  double x_lo = 0, x_hi = 1, y_lo = 0, y_hi = 1;          ///< axis ranges (data values, not logs)
  double legend_x = 0;                                    ///< left of the legend (0: none)
};
/// Axis ranges: the data (bands and reference lines included; on a log axis positive values only)
/// padded by 4% (of the log range on a log axis); a constant range is widened; no finite data:
/// [0, 1] (log: [1, 10]).
LinePlotLayout line_plot_layout(const LinePlot& spec);
/// The plot: about five "nice" ticks (1, 2, 2.5, 5 x 10^k; log axis: powers of ten or 1-2-5
/// multiples), light grid lines, bands at 20% opacity (0.8 / #series beyond four series) clipped to the axes, lines in
/// series_style colours and dashes, reference lines grey dashed. Never throws for degenerate data or sizes.
Figure line_plot_figure(const LinePlot& spec);
/// A standalone legend for `series` and `references` (the styles line_plot_figure gives them),
/// laid out in columns no wider than `max_width` in total.
Figure legend_figure(const std::vector<Series>& series, const std::vector<ReferenceLine>& references,
                     double max_width = 600.0);

}  // namespace subgoal::figures
