#pragma once
/// \file plot.hpp
/// Small raster plotting for paper figures: an RGB image with drawing primitives and text, PNG
/// output (stb_image_write), grid-world heatmaps, figure grids and line plots. No external
/// plotting stack: figures are produced by the same binary that produced the numbers.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "subgoal/types.hpp"

namespace subgoal::plot {

struct Rgb {
  std::uint8_t r = 0, g = 0, b = 0;
  friend constexpr bool operator==(Rgb, Rgb) = default;
};

inline constexpr Rgb white{255, 255, 255};
inline constexpr Rgb black{0, 0, 0};

/// A colour from a perceptually ordered map ("viridis"-like) for t in [0, 1] (clamped; NaN -> grey).
Rgb sequential_color(double t);
/// A distinct colour for series `index` (cycles through a qualitative palette).
Rgb series_color(int index);

/// An RGB8 image, origin at the top-left, x to the right, y down. Pixel (x, y) covers the square
/// [x, x+1) x [y, y+1); the floating-point primitives (lines, circles, arrows) are anti-aliased
/// and sample pixel centres (x + 0.5, y + 0.5). Every drawing call clips to the image, ignores
/// non-finite coordinates (and segments whose extent overflows a double) and never throws.
class Image {
 public:
  /// Largest accepted width or height, in pixels.
  static constexpr int max_side = 32768;
  /// A `width` x `height` image filled with `background`. Negative sizes are treated as 0 (an
  /// empty image is valid and draws nothing). Throws subgoal::Error if a side exceeds `max_side`.
  Image(int width, int height, Rgb background = white);
  int width() const noexcept { return width_; }
  int height() const noexcept { return height_; }
  /// Out-of-bounds writes are ignored (clipping); reads throw std::out_of_range.
  void set(int x, int y, Rgb color) noexcept;
  Rgb get(int x, int y) const;
  /// Mixes `color` into pixel (x, y): `alpha` 0 keeps the pixel, 1 replaces it (clamped to [0, 1]).
  /// Out-of-bounds or NaN alpha: ignored.
  void blend(int x, int y, Rgb color, double alpha) noexcept;
  /// Fills the rectangle [x, x+w) x [y, y+h); w or h <= 0 draws nothing.
  void fill_rect(int x, int y, int w, int h, Rgb color) noexcept;
  /// Outlines the same rectangle with a border `thickness` pixels wide, drawn inside it.
  void draw_rect(int x, int y, int w, int h, Rgb color, int thickness = 1) noexcept;
  /// A segment with round caps, `thickness` pixels wide (at least 1), in pixel coordinates.
  void draw_line(double x0, double y0, double x1, double y1, Rgb color, int thickness = 1) noexcept;
  /// A connected line through (xs[i], ys[i]) (the first min(sizes) points), each pixel blended
  /// once so joints do not darken. A non-finite point breaks the line; a point with no finite
  /// neighbour is drawn as a dot.
  void draw_polyline(const std::vector<double>& xs, const std::vector<double>& ys, Rgb color,
                     int thickness = 1) noexcept;
  /// A filled disc; radius <= 0 draws nothing.
  void fill_circle(double cx, double cy, double radius, Rgb color) noexcept;
  /// An arrow from (x0,y0) to (x1,y1) with a small head.
  void draw_arrow(double x0, double y0, double x1, double y1, Rgb color, int thickness = 1) noexcept;
  /// Text in a built-in bitmap font (stb_easy_font, proportional, ASCII): (x, y) is the top-left of
  /// the text box, `scale` (clamped to [1, 16]) multiplies the glyph size (glyphs ~6x9 px at scale
  /// 1, capitals 7 px tall). '\n' starts a new line; other characters outside printable ASCII are
  /// drawn as '?'.
  void draw_text(int x, int y, const std::string& text, Rgb color, int scale = 1) noexcept;
  /// The same text rotated 90 degrees counter-clockwise (reading bottom to top, as a y-axis label);
  /// (x, y) is the top-left of the rotated box, which is text_height() wide and text_width() tall.
  void draw_text_vertical(int x, int y, const std::string& text, Rgb color, int scale = 1) noexcept;
  /// Pixel width of `text` at `scale` (the widest line).
  static int text_width(const std::string& text, int scale = 1) noexcept;
  /// Pixel height of one line of text at `scale`, descenders included (9 * scale).
  static int text_height(int scale = 1) noexcept;
  /// Copies `other` with its top-left corner at (x, y), clipped.
  void blit(const Image& other, int x, int y) noexcept;
  /// Row-major RGB bytes, 3 per pixel.
  const std::vector<std::uint8_t>& pixels() const noexcept { return pixels_; }

 private:
  int width_;
  int height_;
  std::vector<std::uint8_t> pixels_;
};

/// Encodes `image` as PNG and writes it atomically (temporary file + rename, through
/// subgoal::write_file_atomically). Throws subgoal::Error naming the path on failure, including
/// for an empty image.
void write_png(const Image& image, const std::string& path);
/// Encodes to PNG bytes in memory (8-bit RGB, stb_image_write). Throws subgoal::Error for an empty
/// (0-pixel) image, which PNG cannot represent.
std::vector<std::uint8_t> encode_png(const Image& image);

/// The colours of a grid heatmap's overlays.
struct HeatmapStyle {
  Rgb wall{64, 64, 64};            ///< wall cells
  Rgb goal = white;                ///< the goal cell (its "G" is drawn in a contrasting colour)
  Rgb ground_truth{230, 60, 20};   ///< cell outline
  Rgb subgoal{80, 215, 255};       ///< dot fill
  Rgb subgoal_border{20, 30, 60};  ///< dot rim
  Rgb highlight{255, 80, 200};     ///< tint mixed into the cell colour
  double highlight_alpha = 0.45;
};

/// What a grid-world heatmap shows. Cells are addressed by (row, col) of a rows x cols grid.
struct GridHeatmap {
  int rows = 0;
  int cols = 0;
  std::vector<bool> wall;          ///< rows*cols, row-major; walls drawn dark grey
  std::vector<double> value;       ///< rows*cols; NaN = no value (drawn white); scaled to [0,1] by max
  std::optional<Cell> start;       ///< drawn as a small "S"
  std::optional<Cell> goal;        ///< drawn white with a "G"
  std::vector<Cell> ground_truth;  ///< outlined in a contrasting colour
  std::vector<Cell> subgoals;      ///< marked with a filled dot
  std::vector<Cell> highlight;     ///< e.g. an initiation set: drawn with a translucent tint
  /// Optional policy arrows: rows*cols entries, -1 none, 0 up, 1 down, 2 left, 3 right, 4 other (dot).
  std::vector<int> arrows;
  std::string title;
  /// Side of one cell in pixels, clamped to [1, 256]; shrunk (to no less than 1) so that the grid
  /// stays within 8192 px per side.
  int cell_pixels = 24;
  bool colorbar = true;  ///< a colour bar with the min and max value
  HeatmapStyle style{};
};

/// Where render_grid_heatmap puts things. With margin m = 8 and the title at scale 2 (1 when
/// cell_pixels < 16): the grid starts at x = m (or is centred under a wider title), y = m, or
/// m + text_height(title scale) + m with a title; the image is 2m + cols*cell_pixels wide (plus,
/// with a colour bar, 12 gap + 14 bar + 4 + the wider of the min/max labels at scale 1) and
/// 2m + rows*cell_pixels tall (plus the title band); the bar is as tall as the grid (at least 26).
struct HeatmapLayout {
  int width = 0;  ///< image size
  int height = 0;
  int grid_x = 0;  ///< top-left pixel of cell (0, 0)
  int grid_y = 0;
  int cell_pixels = 1;    ///< effective cell side
  bool colorbar = false;  ///< whether a bar is drawn (false when no value is finite)
  int bar_x = 0;          ///< top-left of the colour bar's gradient
  int bar_y = 0;
  int bar_width = 0;
  int bar_height = 0;
};
/// The layout render_grid_heatmap uses for `spec`, e.g. to find a cell's pixels:
/// cell (r, c) covers [grid_x + c*cell_pixels, +cell_pixels) x [grid_y + r*cell_pixels, ...).
/// Throws subgoal::Error if rows or cols exceed Image::max_side / 2.
HeatmapLayout heatmap_layout(const GridHeatmap& spec);

/// Renders a heatmap like the paper's Figures 3 and 5 (model-change counts, detected subgoals).
/// A cell's colour is sequential_color((v - lo) / (hi - lo)) with lo = min(0, min v) and
/// hi = max(0, max v) over finite values, i.e. value/max for non-negative data; if hi == lo every
/// valued cell gets sequential_color(0). NaN (or a missing entry) is drawn white; +-inf clamps.
/// Vectors shorter than rows*cols are read as "no wall"/NaN/no arrow; cells outside the grid in
/// `start`, `goal` and the cell lists are ignored. Drawing order: cell colours, highlight tint,
/// arrows (skipped in cells showing "S", "G" or a subgoal dot, whose marks take their place),
/// "S"/"G", ground-truth outlines, subgoal dots, title, colour bar. Throws as heatmap_layout.
Image render_grid_heatmap(const GridHeatmap& spec);

/// Arranges panels in a grid with optional row labels (left) and column labels (top), like the
/// paper's Figure 9. `panels[r][c]`; panels may differ in size (cells are sized to the largest,
/// panels centred in them, 10 px apart, 10 px margins); rows may be ragged. Labels are drawn at
/// scale 2, the title in bold at scale 2 above the column labels; labels beyond the panel
/// rows/columns are ignored. Throws subgoal::Error if the figure would exceed Image::max_side.
Image compose_grid(const std::vector<std::vector<Image>>& panels, const std::vector<std::string>& row_labels = {},
                   const std::vector<std::string>& column_labels = {}, const std::string& title = {});

/// One line of a line plot, with an optional band (e.g. a 95% interval).
/// Points whose x or y is not finite (or y <= 0 on a log axis) are skipped: the line breaks there.
struct Series {
  std::string label;  ///< legend entry; an empty label is left out of the legend
  /// Empty: x = 0, 1, 2, ...; otherwise the first min(x.size(), y.size()) points are drawn.
  std::vector<double> x;
  std::vector<double> y;
  std::vector<double> lo;  ///< empty or same size as y (otherwise the band is not drawn)
  std::vector<double> hi;
};
struct LinePlot {
  std::string title;
  std::string x_label;
  std::string y_label;
  std::vector<Series> series;
  int width = 640;  ///< image size in pixels (clamped to [1, Image::max_side])
  int height = 420;
  bool log_y = false;  ///< a log10 y axis; values (and band ends) <= 0 are skipped
  /// Scale of tick labels, axis labels and legend text; the title is one step larger.
  int text_scale = 1;
};
/// Renders axes with about five "nice" ticks (1, 2, 2.5, 5 x 10^k; on a log axis powers of ten,
/// or 1-3 / 1-2-5 multiples when fewer than three powers fit), light grid lines, the series in
/// series_color(i) with their bands at 20% opacity, and a legend in the corner of the plot area
/// that covers the fewest points. Axis limits are the data range (bands included) padded by 4%;
/// a constant range is widened; with no finite data the axes span [0, 1]. Never throws for
/// degenerate data or sizes.
Image render_line_plot(const LinePlot& spec);

}  // namespace subgoal::plot
