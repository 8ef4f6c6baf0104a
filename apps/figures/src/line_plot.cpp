// Learning curves: axes, ticks, bands, lines, reference lines and an outside legend.
#include "subgoal/figures/line_plot.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>

#include "canvas.hpp"

namespace subgoal::figures {

namespace {

constexpr double margin = 6.0;
constexpr double title_size = 10.0;
constexpr double tick_size = 8.0;
constexpr double axis_label_size = 8.5;
constexpr double legend_size = 8.0;
constexpr double legend_row = 11.0;
constexpr double legend_line = 18.0;  // length of the line sample
constexpr Rgb grid_grey{225, 225, 225};
constexpr Rgb reference_grey{90, 90, 90};
constexpr double line_width = 1.3;

struct LegendItem {
  std::string label;
  SeriesStyle style;
  bool reference = false;
};

std::vector<LegendItem> legend_items(const std::vector<Series>& series, const std::vector<ReferenceLine>& refs) {
  std::vector<LegendItem> out;
  for (std::size_t i = 0; i < series.size(); ++i)
    if (!series[i].label.empty())
      out.push_back({series[i].label, series_style(series[i].style >= 0 ? series[i].style : static_cast<int>(i))});
  for (const auto& r : refs)
    if (!r.label.empty()) out.push_back({r.label, {reference_grey, 1}, true});
  return out;
}

void draw_sample(Canvas& c, const LegendItem& item, double x, double y) {
  cairo_t* cr = c.cr();
  if (!item.reference) {
    c.fill_rect(x, y - 3, legend_line, 6, item.style.color, 0.2);
  }
  c.color(item.style.color);
  c.line_width(item.reference ? 1.0 : line_width);
  c.dash(item.style.dash);
  cairo_move_to(cr, x, y);
  cairo_line_to(cr, x + legend_line, y);
  cairo_stroke(cr);
  c.dash(0);
}

struct LegendGrid {
  int columns = 1, rows = 0;
  double column_w = 0;
};

LegendGrid legend_grid(Canvas& c, const std::vector<LegendItem>& items, double max_width, double max_height) {
  LegendGrid g;
  if (items.empty()) return g;
  c.font(legend_size);
  double widest = 0;
  for (const auto& it : items) widest = std::max(widest, c.text_width(it.label));
  g.column_w = legend_line + 4 + widest + 10;
  const int n = static_cast<int>(items.size());
  const int by_height = std::max(1, static_cast<int>(max_height / legend_row));
  g.columns = std::max(1, (n + by_height - 1) / by_height);
  if (max_width > 0) g.columns = std::max(1, std::min(g.columns, static_cast<int>(max_width / g.column_w)));
  if (max_height <= 0) g.columns = std::max(1, std::min(n, static_cast<int>(max_width / g.column_w)));
  g.rows = (n + g.columns - 1) / g.columns;
  return g;
}

void draw_legend_grid(Canvas& c, const std::vector<LegendItem>& items, const LegendGrid& g, double x0, double y0) {
  for (std::size_t i = 0; i < items.size(); ++i) {
    const int col = static_cast<int>(i) / std::max(1, g.rows), row = static_cast<int>(i) % std::max(1, g.rows);
    const double x = x0 + col * g.column_w, y = y0 + (row + 0.5) * legend_row;
    draw_sample(c, items[i], x, y);
    c.font(legend_size);
    c.color(black);
    c.text(x + legend_line + 4, y, items[i].label, HAlign::left, VAlign::middle);
  }
}

double point_x(const Series& s, std::size_t i) { return s.x.empty() ? static_cast<double>(i + 1) : s.x[i]; }
std::size_t point_count(const Series& s) { return s.x.empty() ? s.y.size() : std::min(s.x.size(), s.y.size()); }
bool has_band(const Series& s) { return s.lo.size() == s.y.size() && s.hi.size() == s.y.size() && !s.y.empty(); }

struct Full {
  LinePlotLayout box;
  std::vector<double> xticks, yticks;
  std::vector<LegendItem> legend;
  LegendGrid grid;
};

Full full_layout(const LinePlot& s) {
  Full f;
  LinePlotLayout& L = f.box;
  const bool log = s.log_y;
  double xlo = std::numeric_limits<double>::infinity(), xhi = -xlo, ylo = xlo, yhi = -xlo;
  const auto take_y = [&](double v) {
    if (!std::isfinite(v) || (log && v <= 0)) return;
    ylo = std::min(ylo, v);
    yhi = std::max(yhi, v);
  };
  for (const Series& se : s.series) {
    const std::size_t n = point_count(se);
    const bool band = has_band(se);
    for (std::size_t i = 0; i < n; ++i) {
      const double x = point_x(se, i);
      if (!std::isfinite(x) || !std::isfinite(se.y[i]) || (log && se.y[i] <= 0)) continue;
      xlo = std::min(xlo, x);
      xhi = std::max(xhi, x);
      take_y(se.y[i]);
      if (band) {
        take_y(se.lo[i]);
        take_y(se.hi[i]);
      }
    }
  }
  for (const auto& r : s.references) take_y(r.y);
  if (!(xhi >= xlo)) xlo = 0, xhi = 1;
  if (!(yhi >= ylo)) ylo = log ? 1 : 0, yhi = log ? 10 : 1;
  if (xhi == xlo) xlo -= 0.5, xhi += 0.5;
  if (log) {
    double a = std::log10(ylo), b = std::log10(yhi);
    if (b - a < 1e-9) a -= 0.5, b += 0.5;
    const double pad = 0.04 * (b - a);
    ylo = std::pow(10.0, a - pad);
    yhi = std::pow(10.0, b + pad);
  } else {
    if (yhi == ylo) {
      const double d = ylo == 0 ? 1.0 : 0.1 * std::abs(ylo);
      ylo -= d, yhi += d;
    }
    const double pad = 0.04 * (yhi - ylo);
    ylo -= pad, yhi += pad;
  }
  L.x_lo = xlo, L.x_hi = xhi, L.y_lo = ylo, L.y_hi = yhi;
  f.xticks = linear_ticks(xlo, xhi, 5);
  f.yticks = log ? log_ticks(ylo, yhi) : linear_ticks(ylo, yhi, 5);

  Scratch scratch;
  Canvas& c = scratch.canvas();
  c.font(tick_size);
  double ytick_w = 0;
  for (double t : f.yticks) ytick_w = std::max(ytick_w, c.text_width(tick_text(t)));
  const double w = std::isfinite(s.width) ? std::clamp(s.width, 60.0, 4000.0) : 300.0;
  const double h = std::isfinite(s.height) ? std::clamp(s.height, 40.0, 4000.0) : 200.0;
  const double title_h = s.title.empty() ? 0.0 : title_size + 8;
  const double ylabel_w = s.y_label.empty() ? 0.0 : axis_label_size + 4;
  L.plot_x = margin + ylabel_w + ytick_w + 4;
  L.plot_y = margin + title_h + 4;
  L.plot_w = std::max(20.0, w - (L.plot_x - margin));
  const double bottom_h = tick_size + 4 + (s.x_label.empty() ? 0.0 : axis_label_size + 5);
  L.plot_h = std::max(20.0, h - title_h - bottom_h - 4);
  double right = L.plot_x + L.plot_w;
  // The last x tick label may stick out to the right of the axes.
  if (!f.xticks.empty()) right = std::max(right, L.plot_x + L.plot_w + c.text_width(tick_text(f.xticks.back())) / 2);
  if (s.legend) {
    f.legend = legend_items(s.series, s.references);
    if (!f.legend.empty()) {
      f.grid = legend_grid(c, f.legend, 0, L.plot_h);
      L.legend_x = L.plot_x + L.plot_w + 10;
      right = std::max(right, L.legend_x + f.grid.columns * f.grid.column_w);
    }
  }
  c.font(title_size, true);
  right = std::max(right, margin + c.text_width(s.title));
  L.width = right + margin;
  L.height = std::max(L.plot_y + L.plot_h + bottom_h, L.plot_y + f.grid.rows * legend_row) + margin;
  return f;
}

void draw_plot(Canvas& c, const LinePlot& s, const Full& f) {
  const LinePlotLayout& L = f.box;
  cairo_t* cr = c.cr();
  const bool log = s.log_y;
  const double ly0 = log ? std::log10(L.y_lo) : L.y_lo, ly1 = log ? std::log10(L.y_hi) : L.y_hi;
  const auto X = [&](double x) { return L.plot_x + (x - L.x_lo) / (L.x_hi - L.x_lo) * L.plot_w; };
  // Values below the axis (or <= 0 on a log axis) map to the axis bottom, above it to the top.
  const auto Y = [&](double y) {
    double v = log ? (y > 0 ? std::log10(y) : ly0) : y;
    v = std::clamp(v, ly0, ly1);
    return L.plot_y + L.plot_h * (1 - (v - ly0) / (ly1 - ly0));
  };
  // Grid and ticks.
  c.font(tick_size);
  for (double t : f.yticks) {
    const double y = Y(t);
    c.line(L.plot_x, y, L.plot_x + L.plot_w, y, grid_grey, 0.5);
    c.line(L.plot_x - 3, y, L.plot_x, y, black, 0.6);
    c.color(black);
    c.text(L.plot_x - 4, y, tick_text(t), HAlign::right, VAlign::middle);
  }
  for (double t : f.xticks) {
    const double x = X(t);
    c.line(x, L.plot_y, x, L.plot_y + L.plot_h, grid_grey, 0.5);
    c.line(x, L.plot_y + L.plot_h, x, L.plot_y + L.plot_h + 3, black, 0.6);
    c.color(black);
    c.text(x, L.plot_y + L.plot_h + 4, tick_text(t), HAlign::center, VAlign::top);
  }
  // Data, clipped to the axes.
  cairo_save(cr);
  cairo_rectangle(cr, L.plot_x, L.plot_y, L.plot_w, L.plot_h);
  cairo_clip(cr);
  // Bands fade as they multiply, so that overlapping bands do not hide the lines (0.2 up to four).
  const double band_alpha = std::min(0.2, 0.8 / static_cast<double>(std::max<std::size_t>(1, s.series.size())));
  for (std::size_t k = 0; k < s.series.size(); ++k) {
    const Series& se = s.series[k];
    if (!has_band(se)) continue;
    const SeriesStyle st = series_style(se.style >= 0 ? se.style : static_cast<int>(k));
    // One polygon per run of points with a finite mean and finite band ends.
    const std::size_t n = point_count(se);
    std::size_t i = 0;
    while (i < n) {
      const auto ok = [&](std::size_t j) {
        return std::isfinite(point_x(se, j)) && std::isfinite(se.y[j]) && !(log && se.y[j] <= 0) &&
               !std::isnan(se.lo[j]) && !std::isnan(se.hi[j]);
      };
      if (!ok(i)) {
        ++i;
        continue;
      }
      std::size_t j = i;
      while (j < n && ok(j)) ++j;
      cairo_new_path(cr);
      for (std::size_t q = i; q < j; ++q) cairo_line_to(cr, X(point_x(se, q)), Y(se.hi[q]));
      for (std::size_t q = j; q-- > i;) cairo_line_to(cr, X(point_x(se, q)), Y(se.lo[q]));
      cairo_close_path(cr);
      c.color(st.color, band_alpha);
      cairo_fill(cr);
      i = j;
    }
  }
  for (const auto& r : s.references) {
    if (!std::isfinite(r.y) || (log && r.y <= 0)) continue;
    c.color(reference_grey);
    c.line_width(1.0);
    c.dash(1);
    cairo_move_to(cr, L.plot_x, Y(r.y));
    cairo_line_to(cr, L.plot_x + L.plot_w, Y(r.y));
    cairo_stroke(cr);
    c.dash(0);
  }
  for (std::size_t k = 0; k < s.series.size(); ++k) {
    const Series& se = s.series[k];
    const SeriesStyle st = series_style(se.style >= 0 ? se.style : static_cast<int>(k));
    const std::size_t n = point_count(se);
    c.color(st.color);
    c.line_width(line_width);
    c.dash(st.dash);
    cairo_new_path(cr);
    bool open = false;
    for (std::size_t i = 0; i < n; ++i) {
      const double x = point_x(se, i), y = se.y[i];
      if (!std::isfinite(x) || !std::isfinite(y) || (log && y <= 0)) {
        open = false;
        continue;
      }
      const bool isolated = !open && (i + 1 >= n || !std::isfinite(se.y[i + 1]) || (log && se.y[i + 1] <= 0));
      if (isolated) {
        cairo_stroke(cr);
        c.circle(X(x), Y(y), 1.5, st.color, st.color, 0.01);
        c.line_width(line_width);
        c.dash(st.dash);
        continue;
      }
      if (open)
        cairo_line_to(cr, X(x), Y(y));
      else
        cairo_move_to(cr, X(x), Y(y));
      open = true;
    }
    cairo_stroke(cr);
    c.dash(0);
  }
  cairo_restore(cr);
  c.stroke_rect(L.plot_x, L.plot_y, L.plot_w, L.plot_h, black, 0.7);
  // Labels.
  if (!s.title.empty()) {
    c.font(title_size, true);
    c.color(black);
    c.text(margin, margin, s.title, HAlign::left, VAlign::top);
  }
  c.font(axis_label_size);
  c.color(black);
  if (!s.x_label.empty())
    c.text(L.plot_x + L.plot_w / 2, L.plot_y + L.plot_h + tick_size + 6, c.fit(s.x_label, L.plot_w), HAlign::center,
           VAlign::top);
  if (!s.y_label.empty())
    c.text(margin + axis_label_size / 2 + 1, L.plot_y + L.plot_h / 2, c.fit(s.y_label, L.plot_h), HAlign::center,
           VAlign::middle, -std::numbers::pi / 2);
  if (!f.legend.empty()) draw_legend_grid(c, f.legend, f.grid, L.legend_x, L.plot_y);
}

}  // namespace

LinePlotLayout line_plot_layout(const LinePlot& spec) { return full_layout(spec).box; }

Figure line_plot_figure(const LinePlot& spec) {
  auto layout = std::make_shared<const Full>(full_layout(spec));
  auto s = std::make_shared<const LinePlot>(spec);
  Figure f;
  f.width = layout->box.width;
  f.height = layout->box.height;
  f.title = spec.title;
  for (const auto& se : spec.series)
    if (!se.label.empty()) f.names.push_back(se.label);
  for (const auto& r : spec.references)
    if (!r.label.empty()) f.names.push_back(r.label);
  f.draw = [s, layout](Canvas& c) { draw_plot(c, *s, *layout); };
  return f;
}

Figure legend_figure(const std::vector<Series>& series, const std::vector<ReferenceLine>& references,
                     double max_width) {
  auto items = std::make_shared<const std::vector<LegendItem>>(legend_items(series, references));
  Scratch scratch;
  const double width = std::isfinite(max_width) && max_width > 60 ? max_width : 600.0;
  const LegendGrid g = legend_grid(scratch.canvas(), *items, width - 2 * margin, 0);
  Figure f;
  f.width = (items->empty() ? 0.0 : g.columns * g.column_w) + 2 * margin;
  f.height = g.rows * legend_row + 2 * margin;
  f.title = "legend";
  for (const auto& it : *items) f.names.push_back(it.label);
  f.draw = [items, g](Canvas& c) { draw_legend_grid(c, *items, g, margin, margin); };
  return f;
}

}  // namespace subgoal::figures
