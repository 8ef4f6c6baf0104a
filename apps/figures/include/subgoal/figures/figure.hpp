#pragma once
/// \file figure.hpp
/// A figure is a function that draws on a Cairo surface of a given size in points (1/72 inch).
/// The same drawing is written as PNG (rasterised), SVG and PDF (vector), so the bytes of every
/// format depend only on the figure's data. The figure kinds (heatmap.hpp, line_plot.hpp,
/// grid.hpp) build Figures; this header holds what they share: colours, formats and output.

#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace subgoal::figures {

class Canvas;  // the drawing context (Cairo), private to the figures library

struct Rgb {
  std::uint8_t r = 0, g = 0, b = 0;
  friend constexpr bool operator==(Rgb, Rgb) = default;
};
inline constexpr Rgb white{255, 255, 255};
inline constexpr Rgb black{0, 0, 0};

/// Viridis (matplotlib's perceptually uniform, colour-blind-safe map) for t in [0, 1]: linear
/// interpolation in sRGB between its ten stops at t = k/9. t is clamped; NaN gives white. Colour
/// bars use the same stops, so a bar matches the cells it labels.
Rgb sequential_color(double t);
/// The viridis stops (ten colours at t = 0, 1/9, ..., 1).
std::span<const Rgb> sequential_stops();

/// The colour and dash pattern of series `index`: the seven Okabe-Ito colours (colour-blind safe;
/// yellow left out, too light on white) crossed with four dash patterns (solid, dashed, dotted,
/// dash-dot), so 28 series are distinct; beyond that the styles repeat.
struct SeriesStyle {
  Rgb color;
  int dash = 0;  ///< 0 solid, 1 dashed, 2 dotted, 3 dash-dot
};
SeriesStyle series_style(int index);
/// Number of distinct series styles.
inline constexpr int distinct_series_styles = 28;

/// Something drawable: `draw` paints the figure in [0, width] x [0, height] points.
struct Figure {
  double width = 0.0;
  double height = 0.0;
  std::string title;               ///< the SVG's <title> (and the report's caption)
  std::vector<std::string> names;  ///< series, sources or panels the figure shows: listed in the SVG's <desc>
  std::function<void(Canvas&)> draw;
};

enum class Format { png, svg, pdf };
/// "png", "svg" or "pdf".
std::string_view format_extension(Format format);
/// A comma-separated list of formats ("png,svg,pdf"); throws subgoal::ConfigError naming
/// `parameter` for an unknown or empty entry. Duplicates are kept once, in the order given.
std::vector<Format> parse_formats(std::string_view list, const std::string& parameter = "figure-format");

/// Pixels per point of PNG output (2: a 400 pt wide figure is 800 px wide, ~144 dpi). A figure
/// whose side would exceed 32000 px is rasterised at the largest scale that fits.
inline constexpr double png_pixels_per_point = 2.0;

/// The figure encoded in `format`. SVG: Cairo's output with a <title> and a <desc> naming the
/// figure's names inserted, and surface ids numbered from 1 (so the bytes do not depend on what
/// else the process drew). PDF: a fixed creation date, for the same reason. Never throws for
/// degenerate figures (a side below 1 pt is drawn as 1 pt).
std::string render(const Figure& figure, Format format);
/// `s` with &, <, > and " replaced by their XML entities (for SVG and HTML text and attributes).
std::string xml_escape(const std::string& s);
/// Writes `path_stem` + "." + extension for each format, atomically. Throws subgoal::Error naming
/// the path on failure.
void write_figure(const Figure& figure, const std::string& path_stem, std::span<const Format> formats);

/// An RGB raster of a figure, for tests and pixel checks.
struct Raster {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;  ///< row-major, 3 bytes per pixel
  Rgb at(int x, int y) const;     ///< throws std::out_of_range outside the raster
};
/// Rasterises at `pixels_per_point` (as the PNG output, without encoding).
Raster rasterize(const Figure& figure, double pixels_per_point = png_pixels_per_point);
/// Decodes PNG bytes (as written by render) into a raster. Throws subgoal::Error if they are not a PNG.
Raster decode_png(std::string_view png);

}  // namespace subgoal::figures
