#include "cli/figures.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace subgoal::cli {

namespace {
/// A value with four significant digits, for figure labels.
std::string number_text(double v) {
  std::ostringstream s;
  s.precision(4);
  s << v;
  return s.str();
}
}  // namespace

plot::Image render_score_map(const GridMap& map, std::span<const double> scores, const SubgoalList& subgoals,
                             const std::string& title, bool show_values, int cell_pixels) {
  plot::GridHeatmap spec;
  spec.rows = map.rows();
  spec.cols = map.cols();
  spec.wall.assign(static_cast<std::size_t>(map.rows() * map.cols()), true);
  spec.value.assign(spec.wall.size(), std::numeric_limits<double>::quiet_NaN());
  for (StateId s = 0; s < map.num_states(); ++s) {
    const Cell c = map.cell(s);
    const auto k = static_cast<std::size_t>(c.row * map.cols() + c.col);
    spec.wall[k] = false;
    spec.value[k] = show_values ? scores[static_cast<std::size_t>(s)] : 0.0;
  }
  spec.start = map.cell(map.start());
  spec.goal = map.cell(map.goal());
  for (const auto& group : map.bottleneck_groups())
    for (StateId s : group) spec.ground_truth.push_back(map.cell(s));
  for (StateId s : subgoals) spec.subgoals.push_back(map.cell(s));
  spec.title = title;
  spec.cell_pixels = cell_pixels;
  spec.colorbar = show_values;
  return plot::render_grid_heatmap(spec);
}

plot::Image render_binned_map(const continuous::RoomsGeometry& g, const continuous::BinGrid& bins,
                              std::span<const double> values, std::span<const Cell> subgoals, const std::string& title,
                              int pixels_per_unit) {
  using namespace continuous;
  const double scale = std::max(10, pixels_per_unit);
  const int margin = 12;
  const int title_h = plot::Image::text_height(2) + 10;
  const int arena_w = static_cast<int>(std::lround(g.width * scale));
  const int arena_h = static_cast<int>(std::lround(g.height * scale));
  const int bar_h = 36;
  plot::Image img(arena_w + 2 * margin, title_h + arena_h + 2 * margin + bar_h);
  const int top = title_h + margin;
  const auto px = [&](double x) { return margin + x * scale; };
  const auto py = [&](double y) { return top + (g.height - y) * scale; };
  const auto red = [](double t) {
    t = std::clamp(t, 0.0, 1.0);
    const auto fade = static_cast<std::uint8_t>(std::lround(255.0 * (1.0 - t)));
    return plot::Rgb{255, fade, fade};
  };

  double max_value = 0.0;
  for (const double v : values) max_value = std::max(max_value, v);
  for (int r = 0; r < bins.rows; ++r) {
    for (int c = 0; c < bins.cols; ++c) {
      const double v = values[static_cast<std::size_t>(bins.index(Cell{r, c}))];
      if (!(v > 0.0) || max_value <= 0.0) continue;
      const Rect b = bins.rect(Cell{r, c});
      const double x1 = std::min(b.x1, g.width);
      const double y1 = std::min(b.y1, g.height);
      const int x = static_cast<int>(std::lround(px(b.x0)));
      const int y = static_cast<int>(std::lround(py(y1)));
      img.fill_rect(x, y, static_cast<int>(std::lround(px(x1))) - x, static_cast<int>(std::lround(py(b.y0))) - y,
                    red(v / max_value));
    }
  }
  const plot::Rgb wall_grey{70, 70, 70};
  for (const Rect& w : g.wall_rects) {
    const int x = static_cast<int>(std::lround(px(w.x0)));
    const int y = static_cast<int>(std::lround(py(w.y1)));
    img.fill_rect(x, y, static_cast<int>(std::lround(px(w.x1))) - x, static_cast<int>(std::lround(py(w.y0))) - y,
                  wall_grey);
  }
  const auto outline = [&](const Rect& r, plot::Rgb color, int thickness) {
    const int x = static_cast<int>(std::lround(px(r.x0)));
    const int y = static_cast<int>(std::lround(py(r.y1)));
    img.draw_rect(x, y, static_cast<int>(std::lround(px(r.x1))) - x + 1,
                  static_cast<int>(std::lround(py(r.y0))) - y + 1, color, thickness);
  };
  outline(g.goal, plot::Rgb{0, 160, 60}, 3);
  for (const Rect& d : g.doorways) outline(d, plot::Rgb{30, 90, 220}, 2);
  for (const Segment& w : g.wall_segments) img.draw_line(px(w.a.x), py(w.a.y), px(w.b.x), py(w.b.y), plot::black, 4);
  img.draw_rect(margin - 2, top - 2, arena_w + 4, arena_h + 4, plot::black, 2);
  for (const Vec2 s : g.starts) {
    const int x = static_cast<int>(std::lround(px(s.x)));
    const int y = static_cast<int>(std::lround(py(s.y)));
    img.draw_text(x - 3, y - 4, "S", plot::Rgb{0, 0, 160});
  }
  const double dot = std::max(2.0, 0.22 * bins.bin_size * scale);
  for (const Cell c : subgoals) {
    const Vec2 m = bins.rect(c).center();
    img.fill_circle(px(m.x), py(m.y), dot, plot::black);
  }
  img.draw_text(margin, 6, title, plot::black, 2);
  // Colour bar: white (0) to red (max).
  const int bar_y = top + arena_h + margin;
  const int bar_w = std::min(200, arena_w / 2);
  for (int i = 0; i < bar_w; ++i)
    img.fill_rect(margin + 30 + i, bar_y, 1, 12, red(static_cast<double>(i) / (bar_w - 1)));
  img.draw_rect(margin + 30, bar_y, bar_w, 12, plot::black);
  img.draw_text(margin, bar_y + 2, "0", plot::black);
  img.draw_text(margin + 36 + bar_w, bar_y + 2, "max " + number_text(max_value), plot::black);
  return img;
}

}  // namespace subgoal::cli
