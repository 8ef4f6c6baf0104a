// Map figures: grid-world heatmaps and continuous arenas, with their colour bars and legends.
#include "subgoal/figures/heatmap.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <numbers>
#include <unordered_map>

#include <fmt/format.h>

#include "canvas.hpp"
#include "subgoal/error.hpp"

namespace subgoal::figures {

namespace {

constexpr double margin = 6.0;
constexpr double title_size = 10.5;
constexpr double label_size = 8.0;
constexpr Rgb wall_grey{64, 64, 64};
constexpr Rgb vermillion{0xd5, 0x5e, 0x00};
constexpr Rgb goal_green{0x00, 0x9e, 0x73};
constexpr Rgb door_blue{0x00, 0x72, 0xb2};
constexpr double max_grid_side = 560.0;

/// One legend entry: a marker kind and its text.
enum class Marker { ground_truth, subgoal, highlight, start, goal, doorway, goal_region, arena_subgoal };
struct LegendEntry {
  Marker marker;
  std::string text;
};

constexpr double legend_symbol = 9.0;
constexpr double legend_row = 12.0;

double entry_width(Canvas& c, const LegendEntry& e) { return legend_symbol + 3 + c.text_width(e.text) + 10; }

/// Wraps entries into rows no wider than `max_width`; returns the number of rows.
int legend_rows(Canvas& c, const std::vector<LegendEntry>& entries, double max_width) {
  c.font(label_size);
  int rows = entries.empty() ? 0 : 1;
  double x = 0;
  for (const auto& e : entries) {
    const double w = entry_width(c, e);
    if (x > 0 && x + w > max_width) {
      ++rows;
      x = 0;
    }
    x += w;
  }
  return rows;
}

double legend_width(Canvas& c, const std::vector<LegendEntry>& entries, double max_width) {
  c.font(label_size);
  double x = 0, widest = 0;
  for (const auto& e : entries) {
    const double w = entry_width(c, e);
    if (x > 0 && x + w > max_width) x = 0;
    x += w;
    widest = std::max(widest, x);
  }
  return widest;
}

void draw_marker(Canvas& c, Marker m, double x, double y, double s) {
  cairo_t* cr = c.cr();
  switch (m) {
    case Marker::ground_truth:
      c.fill_rect(x, y, s, s, Rgb{200, 200, 200});
      c.stroke_rect(x + 0.18 * s, y + 0.18 * s, 0.64 * s, 0.64 * s, white, 0.14 * s);
      c.stroke_rect(x + 0.06 * s, y + 0.06 * s, 0.88 * s, 0.88 * s, black, 0.08 * s);
      break;
    case Marker::subgoal:
      c.circle(x + s / 2, y + s / 2, 0.3 * s, vermillion, white, 0.08 * s);
      break;
    case Marker::arena_subgoal:
      c.circle(x + s / 2, y + s / 2, 0.25 * s, black, black, 0.01);
      break;
    case Marker::highlight:
      c.line(x, y + s / 2, x + s, y + s / 2, white, 0.3 * s);
      c.color(black);
      c.line_width(0.14 * s);
      c.dash(1);
      cairo_move_to(cr, x, y + s / 2);
      cairo_line_to(cr, x + s, y + s / 2);
      cairo_stroke(cr);
      c.dash(0);
      break;
    case Marker::start:
    case Marker::goal:
      c.fill_rect(x, y, s, s, white);
      c.stroke_rect(x, y, s, s, black, 0.5);
      c.color(black);
      c.font(0.8 * s, true);
      c.text(x + s / 2, y + s / 2, m == Marker::start ? "S" : "G", HAlign::center, VAlign::middle);
      c.font(label_size);
      break;
    case Marker::doorway:
      c.stroke_rect(x + 1, y + 1, s - 2, s - 2, door_blue, 1.5);
      break;
    case Marker::goal_region:
      c.stroke_rect(x + 1, y + 1, s - 2, s - 2, goal_green, 2);
      break;
  }
}

void draw_legend(Canvas& c, const std::vector<LegendEntry>& entries, double x0, double y0, double max_width) {
  double x = 0, y = 0;
  for (const auto& e : entries) {
    c.font(label_size);
    const double w = entry_width(c, e);
    if (x > 0 && x + w > max_width) {
      x = 0;
      y += legend_row;
    }
    draw_marker(c, e.marker, x0 + x, y0 + y + (legend_row - legend_symbol) / 2, legend_symbol);
    c.font(label_size);
    c.color(black);
    c.text(x0 + x + legend_symbol + 3, y0 + y + legend_row / 2, e.text, HAlign::left, VAlign::middle);
    x += w;
  }
}

/// Ticks for a colour bar over [lo, hi]: nice values, or the two ends when fewer than two fit.
std::vector<double> bar_ticks(double lo, double hi) {
  if (!(hi > lo)) return {lo};
  std::vector<double> t = linear_ticks(lo, hi, 4);
  if (t.size() < 2) t = {lo, hi};
  return t;
}

/// A gradient with the viridis stops from (x0, y0) (t = 0) to (x1, y1) (t = 1).
cairo_pattern_t* viridis_gradient(double x0, double y0, double x1, double y1) {
  cairo_pattern_t* p = cairo_pattern_create_linear(x0, y0, x1, y1);
  const auto stops = sequential_stops();
  for (std::size_t k = 0; k < stops.size(); ++k)
    cairo_pattern_add_color_stop_rgb(p, static_cast<double>(k) / static_cast<double>(stops.size() - 1),
                                     stops[k].r / 255.0, stops[k].g / 255.0, stops[k].b / 255.0);
  return p;
}

constexpr Rgb arena_dark{178, 24, 43};

cairo_pattern_t* arena_gradient(double x0, double y0, double x1, double y1) {
  cairo_pattern_t* p = cairo_pattern_create_linear(x0, y0, x1, y1);
  cairo_pattern_add_color_stop_rgb(p, 0, 1, 1, 1);
  cairo_pattern_add_color_stop_rgb(p, 1, arena_dark.r / 255.0, arena_dark.g / 255.0, arena_dark.b / 255.0);
  return p;
}

double tick_label_width(Canvas& c, const std::vector<double>& ticks) {
  c.font(label_size);
  double w = 0;
  for (double t : ticks) w = std::max(w, c.text_width(tick_text(t)));
  return w;
}

struct Scale {
  double lo = 0, hi = 0;
  bool any = false;
};

Scale value_scale(const GridHeatmap& s) {
  Scale sc;
  if (!s.show_values) return sc;
  const std::size_t n = static_cast<std::size_t>(s.rows) * static_cast<std::size_t>(s.cols);
  for (std::size_t k = 0; k < std::min(n, s.value.size()); ++k) {
    if (k < s.wall.size() && s.wall[k]) continue;
    const double v = s.value[k];
    if (!std::isfinite(v)) continue;
    sc.lo = std::min(sc.lo, v);
    sc.hi = std::max(sc.hi, v);
    sc.any = true;
  }
  return sc;
}

bool inside(const GridHeatmap& s, Cell c) { return c.row >= 0 && c.col >= 0 && c.row < s.rows && c.col < s.cols; }

std::vector<LegendEntry> heatmap_legend(const GridHeatmap& s) {
  std::vector<LegendEntry> out;
  if (!s.legend) return out;
  const auto any_inside = [&](const std::vector<Cell>& v) {
    return std::any_of(v.begin(), v.end(), [&](Cell c) { return inside(s, c); });
  };
  if (any_inside(s.ground_truth)) out.push_back({Marker::ground_truth, "ground-truth bottleneck"});
  if (any_inside(s.subgoals)) out.push_back({Marker::subgoal, "detected subgoal"});
  if (any_inside(s.highlight)) out.push_back({Marker::highlight, "initiation set boundary"});
  if (s.start && inside(s, *s.start)) out.push_back({Marker::start, "start"});
  if (s.goal && inside(s, *s.goal)) out.push_back({Marker::goal, "goal"});
  return out;
}

struct FullLayout {
  HeatmapLayout box;
  std::vector<double> ticks;
  std::vector<LegendEntry> legend;
  double legend_max_width = 0;
};

FullLayout full_heatmap_layout(const GridHeatmap& s) {
  if (s.rows < 0 || s.cols < 0 || s.rows > 4096 || s.cols > 4096)
    throw Error(
        fmt::format("heatmap: a {} x {} grid is not drawable (each side must be in [0, 4096])", s.rows, s.cols));
  Scratch scratch;
  Canvas& c = scratch.canvas();
  FullLayout f;
  HeatmapLayout& L = f.box;
  const double requested = std::isfinite(s.cell_size) && s.cell_size > 0 ? s.cell_size : 12.0;
  L.cell = std::min({requested, max_grid_side / std::max(1, s.cols), max_grid_side / std::max(1, s.rows)});
  const double grid_w = L.cell * s.cols, grid_h = L.cell * s.rows;
  const double title_h = s.title.empty() ? 0.0 : title_size + 8;
  L.grid_x = margin;
  L.grid_y = margin + title_h;
  const Scale sc = value_scale(s);
  L.lo = sc.lo;
  L.hi = sc.hi;
  L.colorbar = s.colorbar && sc.any;
  double right = L.grid_x + grid_w;
  if (L.colorbar) {
    f.ticks = bar_ticks(L.lo, L.hi);
    L.bar_x = right + 8;
    L.bar_w = 9;
    L.bar_h = std::max(60.0, grid_h);
    L.bar_y = L.grid_y + (grid_h - L.bar_h) / 2;
    if (L.bar_y < L.grid_y) L.bar_y = L.grid_y;
    right = L.bar_x + L.bar_w + 3 + tick_label_width(c, f.ticks) + 4 + label_size + 2;
  }
  double bottom = L.grid_y + std::max(grid_h, L.colorbar ? L.bar_h : 0.0);
  f.legend = heatmap_legend(s);
  f.legend_max_width = std::max(right - margin, 180.0);
  if (!f.legend.empty()) {
    L.legend_y = bottom + 6;
    bottom = L.legend_y + legend_row * legend_rows(c, f.legend, f.legend_max_width);
    right = std::max(right, margin + legend_width(c, f.legend, f.legend_max_width));
  }
  c.font(title_size, true);
  right = std::max(right, margin + c.text_width(s.title));
  L.width = right + margin;
  L.height = bottom + margin;
  return f;
}

void draw_colorbar_vertical(Canvas& c, const HeatmapLayout& L, const std::vector<double>& ticks,
                            const std::string& label) {
  cairo_t* cr = c.cr();
  cairo_pattern_t* p = viridis_gradient(0, L.bar_y + L.bar_h, 0, L.bar_y);
  cairo_rectangle(cr, L.bar_x, L.bar_y, L.bar_w, L.bar_h);
  cairo_set_source(cr, p);
  cairo_fill(cr);
  cairo_pattern_destroy(p);
  c.stroke_rect(L.bar_x, L.bar_y, L.bar_w, L.bar_h, black, 0.5);
  c.font(label_size);
  double widest = 0;
  for (double t : ticks) {
    const double y = L.hi > L.lo ? L.bar_y + L.bar_h * (1 - (t - L.lo) / (L.hi - L.lo)) : L.bar_y + L.bar_h;
    c.line(L.bar_x + L.bar_w, y, L.bar_x + L.bar_w + 2, y, black, 0.5);
    c.color(black);
    c.text(L.bar_x + L.bar_w + 3, y, tick_text(t), HAlign::left, VAlign::middle);
    widest = std::max(widest, c.text_width(tick_text(t)));
  }
  const double lx = L.bar_x + L.bar_w + 3 + widest + 4 + label_size / 2;
  c.text(lx + 3, L.bar_y + L.bar_h / 2, c.fit(label, L.bar_h), HAlign::center, VAlign::middle, -std::numbers::pi / 2);
}

/// Above this many cells a heatmap's cells are one embedded image (one pixel per cell, scaled with
/// the nearest filter) instead of vector rectangles: a million-cell map's SVG would otherwise hold up
/// to a million paths (229 MB, and Cairo keeps the whole document in memory while writing it).
constexpr std::size_t raster_cells = 65536;

std::uint32_t packed(Rgb c) { return (std::uint32_t{c.r} << 16) | (std::uint32_t{c.g} << 8) | c.b; }

/// Paints `pixels` (row-major, rows x cols, Cairo's packed 0xAARRGGBB: opaque or fully transparent)
/// as an image over the grid, one pixel per cell; false if Cairo cannot make the image (a side
/// beyond its 32767-pixel limit), so the caller draws vector shapes instead.
bool paint_cells_as_image(cairo_t* cr, const HeatmapLayout& L, int rows, int cols,
                          const std::vector<std::uint32_t>& pixels, cairo_format_t format) {
  cairo_surface_t* image = cairo_image_surface_create(format, cols, rows);
  if (cairo_surface_status(image) != CAIRO_STATUS_SUCCESS) {
    cairo_surface_destroy(image);
    return false;
  }
  cairo_surface_flush(image);
  unsigned char* data = cairo_image_surface_get_data(image);
  const int stride = cairo_image_surface_get_stride(image);
  for (int r = 0; r < rows; ++r) {
    auto* row = reinterpret_cast<std::uint32_t*>(data + static_cast<std::ptrdiff_t>(r) * stride);
    for (int col = 0; col < cols; ++col)
      row[col] = pixels[static_cast<std::size_t>(r) * static_cast<std::size_t>(cols) + col];
  }
  cairo_surface_mark_dirty(image);
  cairo_save(cr);
  cairo_translate(cr, L.grid_x, L.grid_y);
  cairo_scale(cr, L.cell, L.cell);
  cairo_set_source_surface(cr, image, 0, 0);
  cairo_pattern_set_filter(cairo_get_source(cr), CAIRO_FILTER_NEAREST);
  cairo_rectangle(cr, 0, 0, cols, rows);
  cairo_fill(cr);
  cairo_restore(cr);
  cairo_surface_destroy(image);
  return true;
}

/// Paints the cells' colours and returns whether they went in as one image (a large map).
bool paint_cells(Canvas& c, const HeatmapLayout& L, const GridHeatmap& s, const std::vector<Rgb>& fill) {
  cairo_t* cr = c.cr();
  const std::size_t n = fill.size();
  const auto idx = [&](int r, int col) { return static_cast<std::size_t>(r) * static_cast<std::size_t>(s.cols) + col; };
  const double cs = L.cell;
  // Cells without anti-aliasing, so neighbouring cells meet without seams. Large maps: one image.
  // Otherwise runs of equal colour along a row become one rectangle, and all rectangles of one colour
  // one fill: the same pixels, and an SVG with one path per colour instead of one per cell (walls and
  // unvisited cells share a colour), which keeps the HTML report small.
  cairo_set_antialias(cr, CAIRO_ANTIALIAS_NONE);
  bool raster = false;
  if (n > raster_cells) {
    std::vector<std::uint32_t> pixels(n);
    std::transform(fill.begin(), fill.end(), pixels.begin(), packed);
    raster = paint_cells_as_image(cr, L, s.rows, s.cols, pixels, CAIRO_FORMAT_RGB24);
  }
  if (!raster) {
    std::vector<Rgb> colours;  // in order of first appearance, so the output is deterministic
    std::unordered_map<std::uint32_t, std::size_t> slot_of;  // packed colour -> index in `colours`
    std::vector<std::vector<std::array<int, 3>>> runs;       // per colour: (row, first col, length)
    for (int r = 0; r < s.rows; ++r)
      for (int col = 0; col < s.cols;) {
        const Rgb colour = fill[idx(r, col)];
        int end = col + 1;
        while (end < s.cols && fill[idx(r, end)] == colour) ++end;
        const auto [it, added] = slot_of.try_emplace(packed(colour), colours.size());
        if (added) {
          colours.push_back(colour);
          runs.emplace_back();
        }
        runs[it->second].push_back({r, col, end - col});
        col = end;
      }
    for (std::size_t k = 0; k < colours.size(); ++k) {
      for (const auto& [r, col, length] : runs[k])
        cairo_rectangle(cr, L.grid_x + col * cs, L.grid_y + r * cs, length * cs, cs);
      c.color(colours[k]);
      cairo_fill(cr);
    }
  }
  return raster;
}

void draw_heatmap(Canvas& c, const GridHeatmap& s, const FullLayout& f) {
  const HeatmapLayout& L = f.box;
  cairo_t* cr = c.cr();
  const std::size_t n = static_cast<std::size_t>(s.rows) * static_cast<std::size_t>(s.cols);
  const auto idx = [&](int r, int col) { return static_cast<std::size_t>(r) * static_cast<std::size_t>(s.cols) + col; };
  const auto is_wall = [&](std::size_t k) { return k < s.wall.size() && s.wall[k]; };
  const double cs = L.cell;
  std::vector<Rgb> fill(n, white);
  for (int r = 0; r < s.rows; ++r)
    for (int col = 0; col < s.cols; ++col) {
      const std::size_t k = idx(r, col);
      if (is_wall(k)) {
        fill[k] = wall_grey;
        continue;
      }
      const double v = k < s.value.size() ? s.value[k] : std::numeric_limits<double>::quiet_NaN();
      if (!s.show_values || std::isnan(v)) continue;
      fill[k] = sequential_color(L.hi > L.lo ? (v - L.lo) / (L.hi - L.lo) : 0.0);
    }
  if (s.goal && inside(s, *s.goal)) fill[idx(s.goal->row, s.goal->col)] = white;
  const bool raster = paint_cells(c, L, s, fill);
  cairo_set_antialias(cr, CAIRO_ANTIALIAS_DEFAULT);
  c.stroke_rect(L.grid_x, L.grid_y, cs * s.cols, cs * s.rows, black, 0.6);

  const auto cx = [&](int col) { return L.grid_x + (col + 0.5) * cs; };
  const auto cy = [&](int r) { return L.grid_y + (r + 0.5) * cs; };
  const auto ink = [&](std::size_t k) { return luminance(fill[k]) > 0.45 ? black : white; };
  std::vector<bool> marked(n, false);
  for (Cell g : s.subgoals)
    if (inside(s, g)) marked[idx(g.row, g.col)] = true;
  if (s.start && inside(s, *s.start)) marked[idx(s.start->row, s.start->col)] = true;
  if (s.goal && inside(s, *s.goal)) marked[idx(s.goal->row, s.goal->col)] = true;
  for (int r = 0; r < s.rows; ++r)
    for (int col = 0; col < s.cols; ++col) {
      const std::size_t k = idx(r, col);
      if (k >= s.arrows.size() || s.arrows[k] < 0 || marked[k] || is_wall(k)) continue;
      const int a = s.arrows[k];
      const Rgb color = ink(k);
      if (a == 4) {
        c.circle(cx(col), cy(r), 0.08 * cs, color, color, 0.01);
        continue;
      }
      const double dx = a == 2 ? -1 : (a == 3 ? 1 : 0), dy = a == 0 ? -1 : (a == 1 ? 1 : 0);
      const double len = 0.32 * cs;
      const double x0 = cx(col) - dx * len, y0 = cy(r) - dy * len, x1 = cx(col) + dx * len, y1 = cy(r) + dy * len;
      c.line(x0, y0, x1 - dx * 0.12 * cs, y1 - dy * 0.12 * cs, color, 0.07 * cs);
      c.color(color);
      cairo_move_to(cr, x1, y1);
      cairo_line_to(cr, x1 - dx * 0.22 * cs - dy * 0.14 * cs, y1 - dy * 0.22 * cs - dx * 0.14 * cs);
      cairo_line_to(cr, x1 - dx * 0.22 * cs + dy * 0.14 * cs, y1 - dy * 0.22 * cs + dx * 0.14 * cs);
      cairo_close_path(cr);
      cairo_fill(cr);
    }
  // Initiation-set boundary: the edges between highlighted and other cells.
  std::vector<bool> lit(n, false);
  for (Cell h : s.highlight)
    if (inside(s, h)) lit[idx(h.row, h.col)] = true;
  const auto boundary = [&](bool under) {
    for (int r = 0; r < s.rows; ++r)
      for (int col = 0; col < s.cols; ++col) {
        if (!lit[idx(r, col)]) continue;
        const double x = L.grid_x + col * cs, y = L.grid_y + r * cs;
        const auto edge = [&](bool other, double x0, double y0, double x1, double y1) {
          if (other) return;
          cairo_move_to(cr, x0, y0);
          cairo_line_to(cr, x1, y1);
        };
        edge(r > 0 && lit[idx(r - 1, col)], x, y, x + cs, y);
        edge(r + 1 < s.rows && lit[idx(r + 1, col)], x, y + cs, x + cs, y + cs);
        edge(col > 0 && lit[idx(r, col - 1)], x, y, x, y + cs);
        edge(col + 1 < s.cols && lit[idx(r, col + 1)], x + cs, y, x + cs, y + cs);
      }
    c.color(under ? white : black);
    c.line_width(under ? 0.3 * cs : 0.14 * cs);
    c.dash(under ? 0 : 1);
    cairo_set_line_cap(cr, under ? CAIRO_LINE_CAP_SQUARE : CAIRO_LINE_CAP_BUTT);
    cairo_stroke(cr);
    c.dash(0);
    cairo_set_line_cap(cr, CAIRO_LINE_CAP_BUTT);
  };
  if (std::find(lit.begin(), lit.end(), true) != lit.end()) {
    boundary(true);
    boundary(false);
  }
  const auto letter = [&](Cell at, const char* text) {
    const std::size_t k = idx(at.row, at.col);
    c.font(0.75 * cs, true);
    c.color(ink(k));
    c.text(cx(at.col), cy(at.row), text, HAlign::center, VAlign::middle);
  };
  if (s.start && inside(s, *s.start)) letter(*s.start, "S");
  if (s.goal && inside(s, *s.goal)) letter(*s.goal, "G");
  // With the cells as an image, the markers are one too: a ground-truth cell a black pixel, a
  // subgoal a vermillion one. A 10^6-state map has 24,000 doorway cells (and the oracle as many
  // subgoals), far below a pixel each, which as vector shapes made an 86 MB SVG.
  bool raster_markers = false;
  if (raster && !(s.ground_truth.empty() && s.subgoals.empty())) {
    std::vector<std::uint32_t> overlay(n, 0);  // transparent
    for (Cell g : s.ground_truth)
      if (inside(s, g)) overlay[idx(g.row, g.col)] = 0xff000000u | packed(black);
    for (Cell g : s.subgoals)
      if (inside(s, g)) overlay[idx(g.row, g.col)] = 0xff000000u | packed(vermillion);
    raster_markers = paint_cells_as_image(cr, L, s.rows, s.cols, overlay, CAIRO_FORMAT_ARGB32);
  }
  if (!raster_markers) {
    for (Cell g : s.ground_truth) {
      if (!inside(s, g)) continue;
      const double x = L.grid_x + g.col * cs, y = L.grid_y + g.row * cs;
      c.stroke_rect(x + 0.18 * cs, y + 0.18 * cs, 0.64 * cs, 0.64 * cs, white, 0.14 * cs);
      c.stroke_rect(x + 0.06 * cs, y + 0.06 * cs, 0.88 * cs, 0.88 * cs, black, 0.08 * cs);
    }
    for (Cell g : s.subgoals)
      if (inside(s, g)) c.circle(cx(g.col), cy(g.row), 0.27 * cs, vermillion, white, 0.08 * cs);
  }
  if (!s.title.empty()) {
    c.font(title_size, true);
    c.color(black);
    c.text(margin, margin, s.title, HAlign::left, VAlign::top);
  }
  if (L.colorbar) draw_colorbar_vertical(c, L, f.ticks, s.value_label);
  if (!f.legend.empty()) draw_legend(c, f.legend, margin, L.legend_y, f.legend_max_width);
}

}  // namespace

HeatmapLayout heatmap_layout(const GridHeatmap& spec) { return full_heatmap_layout(spec).box; }

Figure heatmap_figure(const GridHeatmap& spec) {
  auto layout = std::make_shared<const FullLayout>(full_heatmap_layout(spec));
  auto s = std::make_shared<const GridHeatmap>(spec);
  Figure f;
  f.width = layout->box.width;
  f.height = layout->box.height;
  f.title = spec.title;
  if (layout->box.colorbar) f.names.push_back("colour bar: " + spec.value_label);
  for (const auto& e : layout->legend) f.names.push_back(e.text);
  f.draw = [s, layout](Canvas& c) { draw_heatmap(c, *s, *layout); };
  return f;
}

Figure colorbar_figure(const std::string& label, double lo, double hi, double length) {
  if (!std::isfinite(lo)) lo = 0;
  if (!std::isfinite(hi) || hi < lo) hi = lo;
  length = std::isfinite(length) ? std::clamp(length, 40.0, 2000.0) : 200.0;
  Scratch scratch;
  scratch.canvas().font(label_size);
  const double label_w = scratch.canvas().text_width(label);
  const double ticks_w = tick_label_width(scratch.canvas(), bar_ticks(lo, hi));
  Figure f;
  f.width = margin + label_w + 8 + length + ticks_w / 2 + margin + 4;
  f.height = margin + 9 + 3 + label_size + margin;
  f.title = label;
  f.names = {"colour bar: " + label};
  f.draw = [=](Canvas& c) {
    const double x0 = margin + label_w + 8, y0 = margin;
    c.font(label_size);
    c.color(black);
    c.text(margin, y0 + 4.5, label, HAlign::left, VAlign::middle);
    cairo_pattern_t* p = viridis_gradient(x0, 0, x0 + length, 0);
    cairo_rectangle(c.cr(), x0, y0, length, 9);
    cairo_set_source(c.cr(), p);
    cairo_fill(c.cr());
    cairo_pattern_destroy(p);
    c.stroke_rect(x0, y0, length, 9, black, 0.5);
    for (double t : bar_ticks(lo, hi)) {
      const double x = hi > lo ? x0 + length * (t - lo) / (hi - lo) : x0;
      c.line(x, y0 + 9, x, y0 + 11, black, 0.5);
      c.color(black);
      c.text(x, y0 + 12, tick_text(t), HAlign::center, VAlign::top);
    }
  };
  return f;
}

Figure marker_legend_figure(bool ground_truth, bool subgoals, bool highlight, double max_width) {
  std::vector<LegendEntry> entries;
  if (ground_truth) entries.push_back({Marker::ground_truth, "ground-truth bottleneck"});
  if (subgoals) entries.push_back({Marker::subgoal, "detected subgoal"});
  if (highlight) entries.push_back({Marker::highlight, "initiation set boundary"});
  entries.push_back({Marker::start, "start"});
  entries.push_back({Marker::goal, "goal"});
  Scratch scratch;
  const double w = legend_width(scratch.canvas(), entries, max_width);
  const int rows = legend_rows(scratch.canvas(), entries, max_width);
  Figure f;
  f.width = w + 2 * margin;
  f.height = rows * legend_row + 2 * margin;
  f.title = "legend";
  for (const auto& e : entries) f.names.push_back(e.text);
  f.draw = [entries, max_width](Canvas& c) { draw_legend(c, entries, margin, margin, max_width); };
  return f;
}

// ---------------------------------------------------------------------------------------------
// Continuous arenas

Rgb arena_color(double t) {
  if (std::isnan(t)) return white;
  t = std::clamp(t, 0.0, 1.0);
  const auto mix = [t](std::uint8_t a) { return static_cast<std::uint8_t>(std::lround(255.0 + t * (a - 255.0))); };
  return {mix(arena_dark.r), mix(arena_dark.g), mix(arena_dark.b)};
}

namespace {
struct ArenaFull {
  ArenaLayout box;
  std::vector<LegendEntry> legend;
  double legend_y = 0, legend_w = 0;
  std::vector<double> ticks;
};

ArenaFull full_arena_layout(const ArenaMap& s) {
  ArenaFull f;
  ArenaLayout& L = f.box;
  const double w = std::isfinite(s.width) && s.width > 0 ? s.width : 1.0;
  const double h = std::isfinite(s.height) && s.height > 0 ? s.height : 1.0;
  const double ppu = std::isfinite(s.points_per_unit) && s.points_per_unit > 0 ? s.points_per_unit : 150.0;
  L.scale = std::min({ppu, 600.0 / w, 600.0 / h});
  const double title_h = s.title.empty() ? 0.0 : title_size + 8;
  L.arena_x = margin + 2;
  L.arena_y = margin + title_h + 2;
  for (double v : s.bin_values)
    if (std::isfinite(v)) L.max_value = std::max(L.max_value, v);
  Scratch scratch;
  Canvas& c = scratch.canvas();
  c.font(label_size);
  f.ticks = bar_ticks(0, L.max_value);
  const double label_w = c.text_width(s.value_label);
  L.bar_x = margin + label_w + 8;
  L.bar_y = L.arena_y + h * L.scale + 2 + 8;
  L.bar_w = std::max(60.0, std::min(200.0, w * L.scale - label_w - 8));
  L.bar_h = 9;
  double right = std::max(L.arena_x + w * L.scale + 2, L.bar_x + L.bar_w + tick_label_width(c, f.ticks) / 2 + 2);
  double bottom = L.bar_y + L.bar_h + 3 + label_size + 2;
  if (s.goal) f.legend.push_back({Marker::goal_region, "goal region"});
  if (!s.doorways.empty()) f.legend.push_back({Marker::doorway, "ground-truth doorway"});
  if (!s.subgoals.empty()) f.legend.push_back({Marker::arena_subgoal, "detected subgoal"});
  f.legend_w = std::max(right - margin, 180.0);
  if (!f.legend.empty()) {
    f.legend_y = bottom + 4;
    bottom = f.legend_y + legend_row * legend_rows(c, f.legend, f.legend_w);
    right = std::max(right, margin + legend_width(c, f.legend, f.legend_w));
  }
  c.font(title_size, true);
  right = std::max(right, margin + c.text_width(s.title));
  L.width = right + margin;
  L.height = bottom + margin;
  return f;
}

void draw_arena(Canvas& c, const ArenaMap& s, const ArenaFull& f) {
  const ArenaLayout& L = f.box;
  cairo_t* cr = c.cr();
  const double H = std::isfinite(s.height) && s.height > 0 ? s.height : 1.0;
  const double W = std::isfinite(s.width) && s.width > 0 ? s.width : 1.0;
  const auto px = [&](double x) { return L.arena_x + std::clamp(x, 0.0, W) * L.scale; };
  const auto py = [&](double y) { return L.arena_y + (H - std::clamp(y, 0.0, H)) * L.scale; };
  const auto box_path = [&](const Box& b) {
    cairo_rectangle(cr, px(b.x0), py(b.y1), px(b.x1) - px(b.x0), py(b.y0) - py(b.y1));
  };
  cairo_set_antialias(cr, CAIRO_ANTIALIAS_NONE);
  for (std::size_t i = 0; i < s.bins.size() && i < s.bin_values.size(); ++i) {
    const double v = s.bin_values[i];
    if (!(v > 0) || !(L.max_value > 0)) continue;
    c.color(arena_color(v / L.max_value));
    box_path(s.bins[i]);
    cairo_fill(cr);
  }
  cairo_set_antialias(cr, CAIRO_ANTIALIAS_DEFAULT);
  for (const Box& w : s.wall_boxes) {
    c.color(wall_grey);
    box_path(w);
    cairo_fill(cr);
  }
  if (s.goal) {
    c.color(goal_green);
    c.line_width(2.5);
    box_path(*s.goal);
    cairo_stroke(cr);
  }
  for (const Box& d : s.doorways) {
    c.color(door_blue);
    c.line_width(1.6);
    box_path(d);
    cairo_stroke(cr);
  }
  for (const Box& w : s.wall_segments) c.line(px(w.x0), py(w.y0), px(w.x1), py(w.y1), black, 3.0);
  c.stroke_rect(L.arena_x - 1, L.arena_y - 1, W * L.scale + 2, H * L.scale + 2, black, 2.0);
  c.font(label_size, true);
  for (const auto& [x, y] : s.starts) {
    c.color(Rgb{0, 0, 160});
    c.text(px(x), py(y), "S", HAlign::center, VAlign::middle);
  }
  const double r = std::max(1.5, s.subgoal_radius * L.scale);
  for (const auto& [x, y] : s.subgoals) c.circle(px(x), py(y), r, black, black, 0.01);
  if (!s.title.empty()) {
    c.font(title_size, true);
    c.color(black);
    c.text(margin, margin, s.title, HAlign::left, VAlign::top);
  }
  // Colour bar: 0 (white) to the maximum (dark red), the same ramp as the bins.
  c.font(label_size);
  c.color(black);
  c.text(margin, L.bar_y + L.bar_h / 2, s.value_label, HAlign::left, VAlign::middle);
  cairo_pattern_t* p = arena_gradient(L.bar_x, 0, L.bar_x + L.bar_w, 0);
  cairo_rectangle(cr, L.bar_x, L.bar_y, L.bar_w, L.bar_h);
  cairo_set_source(cr, p);
  cairo_fill(cr);
  cairo_pattern_destroy(p);
  c.stroke_rect(L.bar_x, L.bar_y, L.bar_w, L.bar_h, black, 0.5);
  for (double t : f.ticks) {
    const double x = L.max_value > 0 ? L.bar_x + L.bar_w * t / L.max_value : L.bar_x;
    c.line(x, L.bar_y + L.bar_h, x, L.bar_y + L.bar_h + 2, black, 0.5);
    c.color(black);
    c.text(x, L.bar_y + L.bar_h + 3, tick_text(t), HAlign::center, VAlign::top);
  }
  if (!f.legend.empty()) draw_legend(c, f.legend, margin, f.legend_y, f.legend_w);
}
}  // namespace

ArenaLayout arena_layout(const ArenaMap& spec) { return full_arena_layout(spec).box; }

Figure arena_figure(const ArenaMap& spec) {
  auto layout = std::make_shared<const ArenaFull>(full_arena_layout(spec));
  auto s = std::make_shared<const ArenaMap>(spec);
  Figure f;
  f.width = layout->box.width;
  f.height = layout->box.height;
  f.title = spec.title;
  f.names.push_back("colour bar: " + spec.value_label);
  for (const auto& e : layout->legend) f.names.push_back(e.text);
  f.draw = [s, layout](Canvas& c) { draw_arena(c, *s, *layout); };
  return f;
}

}  // namespace subgoal::figures
