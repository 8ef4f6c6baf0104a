// Comparison grids: panels in wrapped rows and pages, with labels, a title and footers.
#include "subgoal/figures/grid.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>

#include <fmt/format.h>

#include "canvas.hpp"

namespace subgoal::figures {

namespace {

constexpr double margin = 8.0;
constexpr double gap = 8.0;
constexpr double title_size = 12.0;
constexpr double label_size = 9.5;

struct VisualRow {
  std::size_t row = 0, begin = 0, end = 0;
};

struct Placed {
  const Figure* figure;
  double x, y;
};

/// Footers side by side, wrapping at the content width (or the widest footer).
struct FooterLayout {
  std::vector<std::pair<double, double>> at;  ///< offsets within the footer block
  double width = 0;
  double height = 0;
};

FooterLayout footer_layout(const Grid& g, double content_w) {
  FooterLayout out;
  double footer_wrap = content_w;
  for (const Figure& f : g.footers) footer_wrap = std::max(footer_wrap, f.width);
  double fx = 0, fy = 0, line_h = 0;
  for (const Figure& f : g.footers) {
    if (fx > 0 && fx + f.width > footer_wrap) {
      fx = 0;
      fy += line_h + 4;
      line_h = 0;
    }
    out.at.emplace_back(fx, fy);
    fx += f.width + gap;
    line_h = std::max(line_h, f.height);
    out.width = std::max(out.width, fx - gap);
  }
  out.height = g.footers.empty() ? 0.0 : fy + line_h + 4;
  return out;
}

/// The names a page shows (for the report's search and the tests): its panels', its row labels,
/// the column labels and the footers', each once, in that order.
std::vector<std::string> page_names(const Grid& g, const std::vector<VisualRow>& visual, std::size_t first,
                                    std::size_t last) {
  std::vector<std::string> names;
  const auto add = [&](const std::string& n) {
    if (std::find(names.begin(), names.end(), n) == names.end()) names.push_back(n);
  };
  for (std::size_t v = first; v < last; ++v) {
    const VisualRow& vr = visual[v];
    for (std::size_t c = vr.begin; c < vr.end; ++c)
      for (const auto& n : g.panels[vr.row][c].names) add(n);
    if (vr.row < g.row_labels.size() && !g.row_labels[vr.row].empty()) add(g.row_labels[vr.row]);
  }
  for (const auto& l : g.column_labels)
    if (!l.empty()) add(l);
  for (const Figure& foot : g.footers)
    for (const auto& n : foot.names) add(n);
  return names;
}

}  // namespace

std::vector<Figure> compose_grid(const Grid& g) {
  double cell_w = 0, cell_h = 0;
  std::size_t widest_row = 0;
  for (const auto& row : g.panels) {
    widest_row = std::max(widest_row, row.size());
    for (const Figure& p : row) {
      cell_w = std::max(cell_w, std::isfinite(p.width) ? p.width : 0.0);
      cell_h = std::max(cell_h, std::isfinite(p.height) ? p.height : 0.0);
    }
  }
  const std::size_t columns =
      g.max_columns > 0 ? std::min<std::size_t>(static_cast<std::size_t>(g.max_columns), widest_row) : widest_row;
  const bool wraps = columns < widest_row;
  const bool any_column_label =
      std::any_of(g.column_labels.begin(), g.column_labels.end(), [](const std::string& s) { return !s.empty(); });
  const bool captions = wraps && any_column_label;
  bool any_row_label = false;
  for (std::size_t r = 0; r < g.panels.size() && r < g.row_labels.size(); ++r)
    any_row_label = any_row_label || !g.row_labels[r].empty();

  std::vector<VisualRow> visual;
  for (std::size_t r = 0; r < g.panels.size(); ++r) {
    const std::size_t n = g.panels[r].size();
    if (n == 0) {
      visual.push_back({r, 0, 0});
      continue;
    }
    for (std::size_t b = 0; b < n; b += std::max<std::size_t>(columns, 1))
      visual.push_back({r, b, std::min(n, b + std::max<std::size_t>(columns, 1))});
  }

  Scratch scratch;
  Canvas& m = scratch.canvas();
  const double title_h = g.title.empty() ? 0.0 : title_size + 10;
  const double header_labels_h = any_column_label && !captions ? label_size + 8 : 0.0;
  const double caption_h = captions ? label_size + 6 : 0.0;
  const double row_label_w = any_row_label ? label_size + 8 : 0.0;
  const double row_h = caption_h + cell_h + gap;
  const double content_w =
      row_label_w + static_cast<double>(columns) * cell_w + static_cast<double>(columns > 0 ? columns - 1 : 0) * gap;

  const FooterLayout footers = footer_layout(g, content_w);
  const std::vector<std::pair<double, double>>& footer_at = footers.at;
  const double footer_w = footers.width, footer_h = footers.height;

  m.font(title_size, true);
  const double title_w = m.text_width(g.title);
  const double page_w = std::max({content_w, footer_w, title_w, 10.0}) + 2 * margin;
  const double fixed_h = 2 * margin + title_h + header_labels_h + footer_h;
  const double max_h = std::isfinite(g.max_page_height) ? g.max_page_height : 5000.0;
  const double fitting = std::floor((max_h - fixed_h) / std::max(row_h, 1.0));
  const std::size_t rows_per_page = fitting >= 1.0 ? static_cast<std::size_t>(std::min(fitting, 1e6)) : 1;
  const std::size_t pages = std::max<std::size_t>(1, (visual.size() + rows_per_page - 1) / rows_per_page);

  // Shared, immutable state of all pages.
  struct Shared {
    Grid grid;
    std::vector<VisualRow> visual;
    std::vector<std::pair<double, double>> footer_at;
  };
  auto shared = std::make_shared<Shared>(Shared{g, visual, footer_at});

  std::vector<Figure> out;
  for (std::size_t page = 0; page < pages; ++page) {
    const std::size_t first = page * rows_per_page;
    const std::size_t last = std::min(visual.size(), first + rows_per_page);
    Figure f;
    f.title = pages > 1 ? fmt::format("{} (page {} of {})", g.title, page + 1, pages) : g.title;
    f.width = page_w;
    f.height = fixed_h + static_cast<double>(last - first) * row_h - (last > first ? gap : 0.0);
    f.names = page_names(g, visual, first, last);
    const std::string title = f.title;
    f.draw = [=](Canvas& c) {
      const Grid& G = shared->grid;
      double y = margin;
      if (!title.empty()) {
        c.font(title_size, true);
        c.color(black);
        c.text(margin, y, title, HAlign::left, VAlign::top);
        y += title_h;
      }
      const double x0 = margin + row_label_w;
      const auto column_x = [&](std::size_t k) { return x0 + static_cast<double>(k) * (cell_w + gap); };
      if (header_labels_h > 0) {
        c.font(label_size, true);
        c.color(black);
        for (std::size_t k = 0; k < columns && k < G.column_labels.size(); ++k)
          c.text(column_x(k) + cell_w / 2, y + label_size / 2 + 2, c.fit(G.column_labels[k], cell_w), HAlign::center,
                 VAlign::middle);
        y += header_labels_h;
      }
      for (std::size_t v = first; v < last; ++v) {
        const VisualRow& vr = shared->visual[v];
        if (captions) {
          c.font(label_size, true);
          c.color(black);
          for (std::size_t col = vr.begin; col < vr.end; ++col)
            if (col < G.column_labels.size())
              c.text(column_x(col - vr.begin) + cell_w / 2, y + label_size / 2 + 1, c.fit(G.column_labels[col], cell_w),
                     HAlign::center, VAlign::middle);
          y += caption_h;
        }
        if (vr.row < G.row_labels.size() && !G.row_labels[vr.row].empty()) {
          c.font(label_size, true);
          c.color(black);
          c.text(margin + label_size / 2 + 1, y + cell_h / 2, c.fit(G.row_labels[vr.row], cell_h), HAlign::center,
                 VAlign::middle, -std::numbers::pi / 2);
        }
        for (std::size_t col = vr.begin; col < vr.end; ++col) {
          const Figure& p = G.panels[vr.row][col];
          const double px = column_x(col - vr.begin) + (cell_w - p.width) / 2, py = y + (cell_h - p.height) / 2;
          if (!p.draw) continue;
          c.push(px, py, p.width, p.height);
          p.draw(c);
          c.pop();
        }
        y += cell_h + gap;
      }
      if (last > first) y -= gap;
      y += 4;
      for (std::size_t k = 0; k < G.footers.size(); ++k) {
        const Figure& foot = G.footers[k];
        if (!foot.draw) continue;
        c.push(margin + shared->footer_at[k].first, y + shared->footer_at[k].second, foot.width, foot.height);
        foot.draw(c);
        c.pop();
      }
    };
    out.push_back(std::move(f));
  }
  return out;
}

}  // namespace subgoal::figures
