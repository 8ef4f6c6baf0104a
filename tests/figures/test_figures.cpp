// Tests for subgoal::figures: palettes, formats, and every figure kind (heatmap, arena, line plot,
// grid) rendered through Cairo - pixels checked against the layout, SVG parsed by Python's
// xml.etree and checked to name every series, PDF and PNG signatures, determinism of the bytes.

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <string>
#include <vector>

#include <unistd.h>

#include "subgoal/error.hpp"
#include "subgoal/figures/figure.hpp"
#include "subgoal/figures/grid.hpp"
#include "subgoal/figures/heatmap.hpp"
#include "subgoal/figures/line_plot.hpp"

namespace fig = subgoal::figures;
using subgoal::Cell;

namespace {

constexpr double qnan = std::numeric_limits<double>::quiet_NaN();

int distance(fig::Rgb a, fig::Rgb b) {
  return std::max({std::abs(a.r - b.r), std::abs(a.g - b.g), std::abs(a.b - b.b)});
}

std::filesystem::path scratch_dir(const std::string& name) {
  auto dir = std::filesystem::temp_directory_path() /
             ("subgoal-figures-" + std::to_string(::getpid()) + "-" + name);  // two suites at once: own folders
  std::filesystem::create_directories(dir);
  return dir;
}

/// Writes the figure's SVG and runs tests/figures/check_svg.py on it with `names`.
bool svg_parses_and_names(const fig::Figure& f, const std::vector<std::string>& names, const std::string& stem) {
  const auto path = scratch_dir("svg") / (stem + ".svg");
  {
    std::ofstream out(path, std::ios::binary);
    out << fig::render(f, fig::Format::svg);
  }
  std::string command = "/usr/bin/python3 " SUBGOAL_SOURCE_DIR "/tests/figures/check_svg.py '" + path.string() + "'";
  for (const auto& n : names) command += " '" + n + "'";
  return std::system(command.c_str()) == 0;
}

fig::GridHeatmap ramp_heatmap() {
  // One row of 10 cells with values 0..9, a wall at the end.
  fig::GridHeatmap h;
  h.rows = 1;
  h.cols = 11;
  h.wall.assign(11, false);
  h.wall[10] = true;
  for (int c = 0; c < 10; ++c) h.value.push_back(c);
  h.value.push_back(qnan);
  h.cell_size = 20;
  h.title = "ramp";
  h.value_label = "visits";
  return h;
}

}  // namespace

TEST_CASE("palettes: viridis stops, clamping, NaN - 28 distinct series styles, Okabe-Ito colours") {
  const auto stops = fig::sequential_stops();
  REQUIRE(stops.size() == 10);
  CHECK(fig::sequential_color(0.0) == stops.front());
  CHECK(fig::sequential_color(1.0) == stops.back());
  CHECK(fig::sequential_color(-5.0) == stops.front());
  CHECK(fig::sequential_color(7.0) == stops.back());
  CHECK(fig::sequential_color(qnan) == fig::white);
  CHECK(fig::sequential_color(4.0 / 9.0) == stops[4]);
  // Midway between two stops: the rounded average.
  const fig::Rgb mid = fig::sequential_color(0.5 / 9.0);
  CHECK(mid.r == static_cast<int>(std::lround((stops[0].r + stops[1].r) / 2.0)));
  std::set<std::tuple<int, int, int, int>> styles;
  for (int i = 0; i < fig::distinct_series_styles; ++i) {
    const fig::SeriesStyle s = fig::series_style(i);
    styles.insert({s.color.r, s.color.g, s.color.b, s.dash});
  }
  CHECK(styles.size() == 28);
  CHECK(fig::series_style(0).color == fig::Rgb{0x00, 0x72, 0xb2});
  CHECK(fig::series_style(1).color == fig::Rgb{0xd5, 0x5e, 0x00});
  CHECK(fig::series_style(28).color == fig::series_style(0).color);
  CHECK(fig::series_style(-1).color == fig::series_style(27).color);
}

TEST_CASE("formats: parse_formats keeps order, drops duplicates and names the parameter on errors") {
  CHECK(fig::parse_formats("png,svg") == std::vector<fig::Format>{fig::Format::png, fig::Format::svg});
  CHECK(fig::parse_formats("pdf,png,pdf") == std::vector<fig::Format>{fig::Format::pdf, fig::Format::png});
  CHECK_THROWS_AS(fig::parse_formats("png,jpg"), subgoal::ConfigError);
  CHECK_THROWS_AS(fig::parse_formats(""), subgoal::ConfigError);
  CHECK_THROWS_AS(fig::parse_formats("png,"), subgoal::ConfigError);
  try {
    fig::parse_formats("eps");
  } catch (const subgoal::ConfigError& e) {
    CHECK(std::string(e.what()).find("figure-format") != std::string::npos);
    CHECK(std::string(e.what()).find("eps") != std::string::npos);
  }
}

TEST_CASE("heatmap: cells take the colour bar's colour at their value - walls, NaN, markers") {
  fig::GridHeatmap h = ramp_heatmap();
  h.subgoals = {Cell{0, 3}};
  h.ground_truth = {Cell{0, 6}};
  const fig::HeatmapLayout L = fig::heatmap_layout(h);
  REQUIRE(L.colorbar);
  CHECK(L.lo == 0.0);
  CHECK(L.hi == 9.0);
  const double s = 2.0;
  const fig::Raster img = fig::rasterize(fig::heatmap_figure(h), s);
  CHECK(img.width == static_cast<int>(std::ceil(L.width * s)));
  const auto cell_pixel = [&](int c, double fx = 0.5, double fy = 0.5) {
    return img.at(static_cast<int>((L.grid_x + (c + fx) * L.cell) * s), static_cast<int>((L.grid_y + fy * L.cell) * s));
  };
  for (int c = 0; c < 10; ++c) {
    if (c == 3 || c == 6) continue;  // markers drawn over the centre
    const fig::Rgb cell = cell_pixel(c);
    CHECK(cell == fig::sequential_color(c / 9.0));
    // The bar at the same value (bottom = lo, top = hi), sampled in its middle column.
    const double y = L.bar_y + L.bar_h * (1 - c / 9.0);
    const int py = std::clamp(static_cast<int>(y * s), static_cast<int>(L.bar_y * s) + 2,
                              static_cast<int>((L.bar_y + L.bar_h) * s) - 3);
    const fig::Rgb bar = img.at(static_cast<int>((L.bar_x + L.bar_w / 2) * s), py);
    CAPTURE(c);
    // The bar at the sampled row's value is the cells' colour map, to rounding.
    const double t = 1 - ((py + 0.5) / s - L.bar_y) / L.bar_h;
    CHECK(distance(bar, fig::sequential_color(t)) <= 2);
    CHECK(distance(bar, cell) <= 16);  // and near this cell's colour (the ends are sampled 2-3 px inside the bar)
  }
  CHECK(cell_pixel(10) == fig::Rgb{64, 64, 64});       // the wall
  CHECK(cell_pixel(3) == fig::Rgb{0xd5, 0x5e, 0x00});  // the subgoal dot
  // The ground-truth outline: a black line (inset 0.02-0.10 of the cell), a white one (0.11-0.25), the
  // cell's own colour in the middle.
  CHECK(cell_pixel(6, 0.5, 0.06) == fig::black);
  CHECK(cell_pixel(6, 0.5, 0.18) == fig::white);
  CHECK(cell_pixel(6, 0.5, 0.5) == fig::sequential_color(6 / 9.0));
  // A NaN cell is white; show_values = false paints free cells white.
  h.value[2] = qnan;
  const fig::Raster nan_img = fig::rasterize(fig::heatmap_figure(h), s);
  CHECK(nan_img.at(static_cast<int>((L.grid_x + 2.5 * L.cell) * s), static_cast<int>((L.grid_y + 0.5 * L.cell) * s)) ==
        fig::white);
  h.show_values = false;
  CHECK_FALSE(fig::heatmap_layout(h).colorbar);
}

TEST_CASE("heatmap: equal colours share one path - every cell keeps its colour") {
  // 12 x 15 cells: border walls, four distinct values and a NaN block. Runs of one colour in a row are one
  // rectangle and one colour is one fill, so the SVG has a path per colour, not per cell (180 cells).
  fig::GridHeatmap h;
  h.rows = 12;
  h.cols = 15;
  h.cell_size = 10;
  h.title = "runs";
  h.value_label = "score";
  for (int r = 0; r < h.rows; ++r)
    for (int c = 0; c < h.cols; ++c) {
      const bool wall = r == 0 || c == 0 || r == h.rows - 1 || c == h.cols - 1;
      h.wall.push_back(wall);
      h.value.push_back(wall ? qnan : (r >= 3 && r <= 5 && c >= 4 && c <= 8) ? qnan : double((r * c) % 4));
    }
  const fig::HeatmapLayout L = fig::heatmap_layout(h);
  const double s = 2.0;
  const fig::Raster img = fig::rasterize(fig::heatmap_figure(h), s);
  for (int r = 0; r < h.rows; ++r)
    for (int c = 0; c < h.cols; ++c) {
      const std::size_t k = static_cast<std::size_t>(r * h.cols + c);
      const fig::Rgb expected = h.wall[k]                ? fig::Rgb{64, 64, 64}
                                : std::isnan(h.value[k]) ? fig::white
                                                         : fig::sequential_color(h.value[k] / 3.0);
      CAPTURE(r);
      CAPTURE(c);
      CHECK(img.at(static_cast<int>((L.grid_x + (c + 0.5) * L.cell) * s),
                   static_cast<int>((L.grid_y + (r + 0.5) * L.cell) * s)) == expected);
    }
  const std::string svg = fig::render(fig::heatmap_figure(h), fig::Format::svg);
  std::size_t paths = 0;
  for (auto at = svg.find("<path style=\" stroke:none;fill-rule"); at != std::string::npos;
       at = svg.find("<path style=\" stroke:none;fill-rule", at + 1))
    ++paths;
  CHECK(paths >= 6);   // walls, white, four values
  CHECK(paths <= 12);  // plus the few fills of the colour bar and frame, far below the 180 cells
}

TEST_CASE("heatmap: a map above 65536 cells is one embedded image with the cells' colours") {
  // 300 x 300 cells (90,000): the SVG holds one image instead of a path per colour; pixels keep the
  // cells' colours (nearest filter): a wall column and values that change from cell to cell.
  fig::GridHeatmap h;
  h.rows = 300;
  h.cols = 300;
  h.cell_size = 2;
  h.title = "large";
  h.value_label = "score";
  for (int r = 0; r < h.rows; ++r)
    for (int c = 0; c < h.cols; ++c) {
      h.wall.push_back(c == 150);
      h.value.push_back(c == 150 ? qnan : double((r + c) % 10));
    }
  const fig::HeatmapLayout L = fig::heatmap_layout(h);
  const double s = 2.0;
  const fig::Raster img = fig::rasterize(fig::heatmap_figure(h), s);
  for (int r : {0, 7, 123, 299})
    for (int c : {0, 149, 150, 151, 299}) {
      const fig::Rgb expected = c == 150 ? fig::Rgb{64, 64, 64} : fig::sequential_color(((r + c) % 10) / 9.0);
      CAPTURE(r);
      CAPTURE(c);
      CHECK(img.at(static_cast<int>((L.grid_x + (c + 0.5) * L.cell) * s),
                   static_cast<int>((L.grid_y + (r + 0.5) * L.cell) * s)) == expected);
    }
  const std::string svg = fig::render(fig::heatmap_figure(h), fig::Format::svg);
  std::size_t images = 0;
  for (auto at = svg.find("<image"); at != std::string::npos; at = svg.find("<image", at + 1)) ++images;
  CHECK(images == 1);
  CHECK(svg.size() < 200000);  // as rectangles: ~90,000 runs of one cell, several MB

  // Markers: a second image, a ground-truth cell black, a subgoal vermillion (a subgoal on a
  // ground-truth cell shows as a subgoal); 20,000 of each keep the SVG small.
  for (int k = 0; k < 20000; ++k) {
    h.ground_truth.push_back({k / 100, k % 100});
    h.subgoals.push_back({k / 100, 100 + k % 50});
  }
  h.subgoals.push_back({0, 0});
  const fig::Raster marked = fig::rasterize(fig::heatmap_figure(h), s);
  const auto pixel = [&](int r, int c) {
    return marked.at(static_cast<int>((L.grid_x + (c + 0.5) * L.cell) * s),
                     static_cast<int>((L.grid_y + (r + 0.5) * L.cell) * s));
  };
  CHECK(pixel(5, 7) == fig::black);
  const fig::Rgb vermillion{0xd5, 0x5e, 0x00};  // the subgoal colour of heatmap.cpp
  CHECK(pixel(5, 120) == vermillion);
  CHECK(pixel(0, 0) == vermillion);
  CHECK(pixel(250, 250) == fig::sequential_color(((250 + 250) % 10) / 9.0));  // no marker
  const std::string marked_svg = fig::render(fig::heatmap_figure(h), fig::Format::svg);
  images = 0;
  for (auto at = marked_svg.find("<image"); at != std::string::npos; at = marked_svg.find("<image", at + 1)) ++images;
  CHECK(images == 2);
  CHECK(marked_svg.size() < 400000);  // as vector markers: 40,000 shapes, about 10 MB
}

TEST_CASE("heatmap: negative values extend the scale below 0 - a constant map uses the scale's bottom") {
  fig::GridHeatmap h = ramp_heatmap();
  h.value[0] = -9;
  const fig::HeatmapLayout L = fig::heatmap_layout(h);
  CHECK(L.lo == -9.0);
  CHECK(L.hi == 9.0);
  fig::GridHeatmap flat = ramp_heatmap();
  std::fill(flat.value.begin(), flat.value.begin() + 10, 0.0);
  const fig::HeatmapLayout F = fig::heatmap_layout(flat);
  CHECK(F.lo == F.hi);
  const fig::Raster img = fig::rasterize(fig::heatmap_figure(flat), 1.0);
  CHECK(img.at(static_cast<int>(F.grid_x + 0.5 * F.cell), static_cast<int>(F.grid_y + 0.5 * F.cell)) ==
        fig::sequential_color(0.0));
  CHECK_THROWS_AS(fig::heatmap_layout([] {
                    fig::GridHeatmap bad;
                    bad.rows = -1;
                    bad.cols = 3;
                    return bad;
                  }()),
                  subgoal::Error);
  // Degenerate specs render without throwing.
  CHECK_NOTHROW(fig::render(fig::heatmap_figure(fig::GridHeatmap{}), fig::Format::png));
}

TEST_CASE("heatmap: the initiation set's boundary is drawn on its edges only, not tinted into the cells") {
  fig::GridHeatmap h;
  h.rows = 3;
  h.cols = 3;
  h.value.assign(9, 1.0);
  h.highlight = {Cell{1, 1}};
  h.cell_size = 30;
  const fig::HeatmapLayout L = fig::heatmap_layout(h);
  const fig::Raster img = fig::rasterize(fig::heatmap_figure(h), 2.0);
  const auto px = [&](double cx, double cy) {
    return img.at(static_cast<int>((L.grid_x + cx * L.cell) * 2), static_cast<int>((L.grid_y + cy * L.cell) * 2));
  };
  CHECK(px(1.5, 1.5) == fig::sequential_color(1.0));  // the highlighted cell keeps its colour bar colour
  CHECK(px(0.5, 0.5) == fig::sequential_color(1.0));
  // On the boundary (x = 1 cell) the mark is black or white, never the cell colour.
  bool mark = false;
  for (double y = 1.05; y < 1.95; y += 0.05) mark = mark || px(1.0, y) == fig::black;
  CHECK(mark);
}

TEST_CASE("line plot: legend outside the data, bands inside the axes on a log axis, an optimum line") {
  fig::LinePlot p;
  p.title = "curves";
  p.x_label = "episode";
  p.y_label = "steps";
  p.log_y = true;
  fig::Series a{"primitives", {}, {}, {}, {}};
  for (int e = 0; e < 50; ++e) {
    a.y.push_back(100.0 / (1 + e) + 10);
    a.lo.push_back(-5.0);  // a band end outside a log axis: drawn at the axis bottom
    a.hi.push_back(500.0);
  }
  fig::Series b{"free-energy", {}, {}, {}, {}};
  for (int e = 0; e < 50; ++e) b.y.push_back(60.0 / (1 + e) + 12);
  p.series = {a, b};
  p.references = {{11.0, "optimal expected steps"}};
  const fig::LinePlotLayout L = fig::line_plot_layout(p);
  CHECK(L.legend_x > L.plot_x + L.plot_w);  // the legend is right of the axes
  CHECK(L.y_lo > 0);
  CHECK(L.y_hi >= 500.0);
  CHECK(L.y_lo <= 10.0);
  const double s = 2.0;
  const fig::Raster img = fig::rasterize(fig::line_plot_figure(p), s);
  // Nothing of the band's colour (20% blue over white) above or below the axes.
  const fig::Rgb band{204, 227, 240};
  int outside = 0, inside = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = static_cast<int>(L.plot_x * s) + 2; x < static_cast<int>((L.plot_x + L.plot_w) * s) - 2; ++x) {
      const bool in = y > L.plot_y * s + 1 && y < (L.plot_y + L.plot_h) * s - 1;
      if (distance(img.at(x, y), band) <= 6) (in ? inside : outside) += 1;
    }
  CHECK(inside > 1000);
  CHECK(outside == 0);
  // The optimum line: grey dashes at y = 11.
  const double yy =
      L.plot_y + L.plot_h * (1 - (std::log10(11.0) - std::log10(L.y_lo)) / (std::log10(L.y_hi) - std::log10(L.y_lo)));
  int grey = 0;
  for (int x = static_cast<int>(L.plot_x * s); x < static_cast<int>((L.plot_x + L.plot_w) * s); ++x)
    grey += distance(img.at(x, static_cast<int>(yy * s)), fig::Rgb{90, 90, 90}) <= 40;
  CHECK(grey > 20);
  // Degenerate data and sizes do not throw.
  fig::LinePlot empty;
  CHECK_NOTHROW(fig::render(fig::line_plot_figure(empty), fig::Format::png));
  fig::LinePlot weird;
  weird.width = qnan;
  weird.series = {{"nan", {qnan, 1}, {qnan, qnan}, {}, {}}};
  CHECK_NOTHROW(fig::render(fig::line_plot_figure(weird), fig::Format::svg));
}

TEST_CASE("every figure kind: the SVG parses and names every series - PNG and PDF signatures") {
  fig::GridHeatmap h = ramp_heatmap();
  h.subgoals = {Cell{0, 3}};
  h.ground_truth = {Cell{0, 6}};
  h.start = Cell{0, 0};
  h.goal = Cell{0, 9};
  CHECK(svg_parses_and_names(fig::heatmap_figure(h), {"ramp", "colour bar: visits", "detected subgoal", "goal"},
                             "heatmap"));
  fig::ArenaMap arena;
  arena.bins = {{0, 0, 0.5, 0.5}, {0.5, 0, 1, 0.5}};
  arena.bin_values = {1, 3};
  arena.goal = fig::Box{0.8, 0, 1, 0.2};
  arena.doorways = {{0.45, 0.4, 0.55, 0.6}};
  arena.subgoals = {{0.5, 0.5}};
  arena.title = "arena & <co>";
  arena.value_label = "model changes";
  CHECK(svg_parses_and_names(fig::arena_figure(arena),
                             {"arena & <co>", "colour bar: model changes", "ground-truth doorway", "goal region"},
                             "arena"));
  fig::LinePlot p;
  p.title = "three";
  for (const char* name : {"primitives", "free-energy", "ground-truth"})
    p.series.push_back({name, {}, {1, 2, 3}, {}, {}});
  p.references = {{2.0, "optimal"}};
  const fig::Figure plot = fig::line_plot_figure(p);
  CHECK(svg_parses_and_names(plot, {"three", "primitives", "free-energy", "ground-truth", "optimal"}, "plot"));
  fig::Grid g;
  g.title = "grid";
  g.panels = {{plot, fig::heatmap_figure(h)}};
  g.row_labels = {"intra-option-q"};
  g.column_labels = {"task a", "task b"};
  g.footers = {fig::legend_figure(p.series, p.references)};
  const std::vector<fig::Figure> pages = fig::compose_grid(g);
  REQUIRE(pages.size() == 1);
  CHECK(svg_parses_and_names(pages[0], {"grid", "primitives", "ground-truth", "intra-option-q", "task b"}, "grid"));
  const std::string png = fig::render(pages[0], fig::Format::png);
  CHECK(png.substr(1, 3) == "PNG");
  const fig::Raster back = fig::decode_png(png);
  CHECK(back.width == static_cast<int>(std::ceil(pages[0].width * fig::png_pixels_per_point)));
  CHECK(fig::render(pages[0], fig::Format::pdf).substr(0, 5) == "%PDF-");
  CHECK_THROWS_AS(fig::decode_png("not a png"), subgoal::Error);
}

TEST_CASE("figure bytes depend on the figure only: repeated renders and renders after others are identical") {
  fig::LinePlot p;
  p.series = {{"a", {}, {1, 3, 2}, {0.5, 2, 1}, {1.5, 4, 3}}};
  const fig::Figure f = fig::line_plot_figure(p);
  for (fig::Format format : {fig::Format::png, fig::Format::svg, fig::Format::pdf}) {
    const std::string first = fig::render(f, format);
    (void)fig::render(fig::heatmap_figure(ramp_heatmap()), format);  // something else in between
    CHECK(fig::render(f, format) == first);
  }
}

TEST_CASE("grid: long rows wrap, tall grids continue on pages, every page within the page height") {
  fig::LinePlot p;
  p.series = {{"a", {}, {1, 2}, {}, {}}};
  p.legend = false;
  const fig::Figure panel = fig::line_plot_figure(p);
  fig::Grid g;
  g.title = "many";
  g.max_columns = 4;
  g.max_page_height = 2000;
  g.panels.emplace_back(100, panel);
  for (int i = 0; i < 100; ++i) g.column_labels.push_back("task " + std::to_string(i));
  const std::vector<fig::Figure> pages = fig::compose_grid(g);
  CHECK(pages.size() > 1);
  for (const fig::Figure& page : pages) {
    CHECK(page.height <= 2000.0);
    CHECK(page.width < 5 * panel.width + 100);
  }
  CHECK(pages[1].title.find("page 2 of") != std::string::npos);
  CHECK(std::find(pages.back().names.begin(), pages.back().names.end(), "task 99") != pages.back().names.end());
  CHECK(fig::rasterize(pages.back(), 0.5).width > 0);
  // A panel taller than the page still gets a page of its own.
  g.max_page_height = 10;
  CHECK(fig::compose_grid(g).size() == 25);
  // No panels at all.
  CHECK(fig::compose_grid(fig::Grid{}).size() == 1);
}
