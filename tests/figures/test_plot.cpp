// Tests for subgoal/figures/plot.hpp: pixel primitives, text, PNG round trips through stb_image, and the
// three figure renderers (heatmap, figure grid, line plot), including degenerate inputs.

#include <doctest/doctest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <iterator>
#include <limits>
#include <string>
#include <vector>

#include "subgoal/error.hpp"
#include "subgoal/figures/plot.hpp"

#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wconversion"
#pragma GCC diagnostic ignored "-Wsign-conversion"
#pragma GCC diagnostic ignored "-Wunused-function"
#endif
#define STB_IMAGE_STATIC
#define STB_IMAGE_IMPLEMENTATION
#include <stb/stb_image.h>
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif

using subgoal::Cell;
using namespace subgoal::plot;

namespace {

constexpr double qnan = std::numeric_limits<double>::quiet_NaN();
constexpr double infty = std::numeric_limits<double>::infinity();

/// Pixels in [x, x+w) x [y, y+h) (clipped) for which pred(colour) holds.
template <class Pred>
int count_pixels(const Image& img, int x, int y, int w, int h, Pred pred) {
  int n = 0;
  for (int yy = std::max(y, 0); yy < std::min(y + h, img.height()); ++yy)
    for (int xx = std::max(x, 0); xx < std::min(x + w, img.width()); ++xx)
      if (pred(img.get(xx, yy))) ++n;
  return n;
}

int count_color(const Image& img, Rgb c) {
  return count_pixels(img, 0, 0, img.width(), img.height(), [&](Rgb p) { return p == c; });
}

int count_not(const Image& img, Rgb c) {
  return count_pixels(img, 0, 0, img.width(), img.height(), [&](Rgb p) { return !(p == c); });
}

double luminance(Rgb c) { return 0.299 * c.r + 0.587 * c.g + 0.114 * c.b; }

struct Decoded {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;
};

Decoded decode(const std::vector<std::uint8_t>& png) {
  Decoded d;
  int channels = 0;
  unsigned char* data =
      stbi_load_from_memory(png.data(), static_cast<int>(png.size()), &d.width, &d.height, &channels, 3);
  REQUIRE(data != nullptr);
  d.rgb.assign(data, data + static_cast<std::size_t>(d.width) * d.height * 3);
  stbi_image_free(data);
  return d;
}

/// A 3x4 grid:     col 0     col 1     col 2     col 3
///        row 0    wall      0         5 (half)  10 (max)
///        row 1    NaN       goal      subgoal   ground truth
///        row 2    start     highlight 0         0
GridHeatmap small_spec() {
  GridHeatmap h;
  h.rows = 3;
  h.cols = 4;
  h.wall = {true, false, false, false, false, false, false, false, false, false, false, false};
  h.value = {0, 0, 5, 10, qnan, 0, 0, 0, 0, 0, 0, 0};
  h.start = Cell{2, 0};
  h.goal = Cell{1, 1};
  h.subgoals = {Cell{1, 2}};
  h.ground_truth = {Cell{1, 3}};
  h.highlight = {Cell{2, 1}};
  h.cell_pixels = 20;
  h.colorbar = false;
  return h;
}

/// Top-left pixel of cell (r, c) under `l`.
int cell_left(const HeatmapLayout& l, int c) { return l.grid_x + c * l.cell_pixels; }
int cell_top(const HeatmapLayout& l, int r) { return l.grid_y + r * l.cell_pixels; }

}  // namespace

TEST_CASE("plot: sequential_color runs dark to light, clamps, and is grey for NaN") {
  CHECK(sequential_color(-3.0) == sequential_color(0.0));
  CHECK(sequential_color(7.0) == sequential_color(1.0));
  CHECK(sequential_color(qnan) == Rgb{128, 128, 128});
  CHECK(sequential_color(0.0) == Rgb{68, 1, 84});  // viridis ends
  CHECK(sequential_color(1.0) == Rgb{253, 231, 37});
  double previous = -1.0;
  for (int i = 0; i <= 20; ++i) {
    const double l = luminance(sequential_color(i / 20.0));
    CHECK(l > previous);
    previous = l;
  }
}

TEST_CASE("plot: series_color gives ten distinct colours and cycles") {
  for (int i = 0; i < 10; ++i)
    for (int j = i + 1; j < 10; ++j) CHECK_FALSE(series_color(i) == series_color(j));
  CHECK(series_color(10) == series_color(0));
  CHECK(series_color(-1) == series_color(9));
  CHECK_FALSE(series_color(0) == white);
}

TEST_CASE("plot: Image set, get, sizes and bounds") {
  Image img(5, 4, Rgb{1, 2, 3});
  CHECK(img.width() == 5);
  CHECK(img.height() == 4);
  CHECK(img.pixels().size() == 5u * 4u * 3u);
  CHECK(img.get(4, 3) == Rgb{1, 2, 3});
  img.set(2, 1, Rgb{9, 8, 7});
  CHECK(img.get(2, 1) == Rgb{9, 8, 7});
  CHECK(img.pixels()[(1 * 5 + 2) * 3] == 9);  // row-major, 3 bytes per pixel
  // Out-of-bounds writes are ignored, reads throw.
  img.set(-1, 0, black);
  img.set(5, 0, black);
  img.set(0, 4, black);
  CHECK(count_color(img, black) == 0);
  CHECK_THROWS_AS(img.get(5, 0), std::out_of_range);
  CHECK_THROWS_AS(img.get(0, -1), std::out_of_range);

  const Image empty(-3, 2);
  CHECK(empty.width() == 0);
  CHECK(empty.pixels().empty());
  CHECK_THROWS_AS(Image(Image::max_side + 1, 1), subgoal::Error);
}

TEST_CASE("plot: blend mixes by alpha and ignores bad input") {
  Image img(2, 1, white);
  img.blend(0, 0, black, 0.5);
  CHECK(img.get(0, 0) == Rgb{128, 128, 128});
  img.blend(1, 0, black, qnan);
  img.blend(1, 0, black, -1.0);
  img.blend(7, 0, black, 1.0);
  CHECK(img.get(1, 0) == white);
  img.blend(1, 0, black, 5.0);  // clamped to 1
  CHECK(img.get(1, 0) == black);
}

TEST_CASE("plot: fill_rect fills exactly its rectangle and clips") {
  Image img(10, 8);
  const Rgb red{255, 0, 0};
  img.fill_rect(2, 3, 4, 5, red);
  CHECK(count_color(img, red) == 20);
  CHECK(img.get(2, 3) == red);
  CHECK(img.get(5, 7) == red);
  CHECK(img.get(1, 3) == white);
  CHECK(img.get(6, 3) == white);
  CHECK(img.get(2, 2) == white);

  Image clip(10, 8);
  clip.fill_rect(-5, -5, 7, 8, red);  // covers x 0..1, y 0..2
  CHECK(count_color(clip, red) == 6);
  clip.fill_rect(8, 6, std::numeric_limits<int>::max(), std::numeric_limits<int>::max(), red);
  CHECK(count_color(clip, red) == 6 + 4);
  clip.fill_rect(3, 3, 0, 5, black);
  clip.fill_rect(3, 3, 5, -1, black);
  clip.fill_rect(20, 20, 5, 5, black);
  CHECK(count_color(clip, black) == 0);
}

TEST_CASE("plot: draw_rect draws a border inside the rectangle") {
  Image img(12, 12);
  img.draw_rect(1, 1, 10, 8, black, 2);
  CHECK(count_color(img, black) == 10 * 8 - 6 * 4);
  CHECK(img.get(1, 1) == black);
  CHECK(img.get(10, 8) == black);
  CHECK(img.get(3, 3) == white);
  CHECK(img.get(11, 9) == white);
  Image thick(6, 6);
  thick.draw_rect(0, 0, 4, 4, black, 5);  // thicker than half the rectangle: filled
  CHECK(count_color(thick, black) == 16);
}

TEST_CASE("plot: lines, discs and arrows are clipped, anti-aliased and ignore NaN") {
  SUBCASE("a horizontal line through pixel centres is exact") {
    Image img(20, 10);
    img.draw_line(2.5, 4.5, 12.5, 4.5, black);
    for (int x = 2; x <= 12; ++x) CHECK(img.get(x, 4) == black);
    CHECK(img.get(1, 4) == white);
    CHECK(img.get(13, 4) == white);
    CHECK(img.get(7, 3) == white);
    CHECK(img.get(7, 5) == white);
  }
  SUBCASE("thickness widens the line") {
    Image img(20, 10);
    img.draw_line(2.5, 5.0, 12.5, 5.0, black, 2);
    CHECK(img.get(7, 4) == black);
    CHECK(img.get(7, 5) == black);
    CHECK(img.get(7, 3) == white);
  }
  SUBCASE("far-away and non-finite endpoints") {
    Image img(20, 10);
    img.draw_line(-1e9, 5.5, 1e9, 5.5, black);
    for (int x = 0; x < 20; ++x) CHECK(img.get(x, 5) == black);
    Image untouched(20, 10);
    untouched.draw_line(qnan, 1, 5, 5, black);
    untouched.draw_line(1, 1, infty, 5, black);
    untouched.draw_line(-1e308, 1, 1e308, 1, black);
    untouched.draw_line(100, 100, 200, 300, black);
    untouched.fill_circle(qnan, 5, 3, black);
    untouched.fill_circle(5, 5, -1, black);
    untouched.fill_circle(5, 5, qnan, black);
    untouched.draw_arrow(5, 5, 5, 5, black);
    untouched.draw_arrow(5, 5, qnan, 5, black);
    CHECK(count_not(untouched, white) == 0);
  }
  SUBCASE("discs") {
    Image img(21, 21);
    img.fill_circle(10.5, 10.5, 5.0, black);
    CHECK(img.get(10, 10) == black);
    CHECK(img.get(10, 6) == black);
    CHECK(img.get(10, 2) == white);
    CHECK(img.get(14, 14) == white);  // outside the disc, inside its bounding box
    Image huge(8, 8);
    huge.fill_circle(4, 4, 1e12, black);
    CHECK(count_color(huge, black) == 64);
  }
  SUBCASE("an arrow's head is at its tip") {
    Image img(30, 30);
    img.draw_arrow(15, 26, 15, 4, black, 2);  // pointing up
    const auto ink = [](Rgb p) { return !(p == white); };
    const int top = count_pixels(img, 0, 0, 30, 12, ink);
    const int bottom = count_pixels(img, 0, 18, 30, 12, ink);
    CHECK(top > bottom);
    CHECK(count_pixels(img, 0, 0, 30, 3, ink) == 0);  // nothing beyond the tip
  }
}

TEST_CASE("plot: draw_polyline blends each pixel once and breaks at NaN") {
  // A line on a pixel boundary covers the rows above and below by half.
  Image poly(30, 10);
  poly.draw_polyline({0.5, 10.5, 20.5}, {5.0, 5.0, 5.0}, black);
  const Rgb half = poly.get(3, 4);
  CHECK(half == Rgb{128, 128, 128});
  CHECK(poly.get(10, 4) == half);  // the joint: not darker than the rest
  // Two separate draw_line calls would darken the joint; the polyline exists to avoid that.
  Image separate(30, 10);
  separate.draw_line(0.5, 5.0, 10.5, 5.0, black);
  separate.draw_line(10.5, 5.0, 20.5, 5.0, black);
  CHECK(luminance(separate.get(10, 4)) < luminance(half));

  Image gap(30, 10);
  gap.draw_polyline({2.5, 8.5, qnan, 20.5, 26.5}, {4.5, 4.5, 4.5, 4.5, 4.5}, black);
  CHECK(gap.get(5, 4) == black);
  CHECK(gap.get(14, 4) == white);  // no segment across the NaN
  CHECK(gap.get(23, 4) == black);
  Image dot(10, 10);
  dot.draw_polyline({qnan, 4.5, qnan}, {1.0, 4.5, 2.0}, black, 2);  // isolated point: a dot
  CHECK(dot.get(4, 4) == black);
  dot.draw_polyline({}, {}, black);
  dot.draw_polyline({1.0, 2.0}, {1.0}, black);  // mismatched sizes: first min(sizes) points
}

TEST_CASE("plot: text has ink inside its box and a predictable size") {
  CHECK(Image::text_width("") == 0);
  CHECK(Image::text_height() == 9);
  CHECK(Image::text_height(2) == 18);
  CHECK(Image::text_height(0) == 9);  // scale clamped to >= 1
  const int w1 = Image::text_width("Hello 42");
  CHECK(w1 > 30);
  CHECK(w1 < 60);
  CHECK(Image::text_width("Hello 42", 2) == 2 * w1);
  CHECK(Image::text_width("ab\nlonger line") == Image::text_width("longer line"));
  CHECK(Image::text_width("a b") > Image::text_width("ab"));

  for (int scale : {1, 2}) {
    Image img(120, 40);
    img.draw_text(10, 10, "Hello 42", black, scale);
    const int w = Image::text_width("Hello 42", scale);
    const int h = Image::text_height(scale);
    const int ink = count_color(img, black);
    CHECK(ink > 20 * scale * scale);
    CHECK(count_pixels(img, 10, 10, w, h, [](Rgb p) { return p == black; }) == ink);
    // The first and last columns of the box carry ink (tight width).
    CHECK(count_pixels(img, 10, 10, 1, h, [](Rgb p) { return p == black; }) > 0);
    CHECK(count_pixels(img, 10 + w - 1, 10, 1, h, [](Rgb p) { return p == black; }) > 0);
  }
  SUBCASE("vertical text occupies the rotated box") {
    Image img(40, 80);
    img.draw_text_vertical(5, 5, "label", black);
    const int w = Image::text_width("label");
    const int ink = count_color(img, black);
    CHECK(ink > 10);
    CHECK(count_pixels(img, 5, 5, Image::text_height(), w, [](Rgb p) { return p == black; }) == ink);
  }
  SUBCASE("odd characters and clipping do not crash") {
    Image img(20, 10);
    img.draw_text(-5, -3, std::string("\x01\x7f\xff\xe9 ok\t"), black, 3);
    img.draw_text(15, 8, "clipped text", black, 100);
    CHECK(Image::text_width(std::string("\xff")) == Image::text_width("?"));
  }
}

TEST_CASE("plot: blit copies a clipped image") {
  Image dst(6, 6);
  Image src(3, 3, Rgb{0, 0, 255});
  src.set(0, 0, Rgb{255, 0, 0});
  src.set(2, 2, Rgb{0, 255, 0});
  dst.blit(src, 1, 2);
  CHECK(dst.get(1, 2) == Rgb{255, 0, 0});
  CHECK(dst.get(3, 4) == Rgb{0, 255, 0});
  CHECK(count_color(dst, white) == 36 - 9);
  Image corner(6, 6);
  corner.blit(src, -2, -2);  // only src (2, 2) lands, at (0, 0)
  CHECK(corner.get(0, 0) == Rgb{0, 255, 0});
  CHECK(count_color(corner, white) == 35);
  corner.blit(src, 6, 0);
  corner.blit(src, -3, 0);
  corner.blit(Image(0, 0), 1, 1);
  CHECK(count_color(corner, white) == 35);

  Image self(3, 3);  // onto itself: reads the original, not rows already overwritten
  self.set(0, 0, black);
  self.blit(self, 0, 1);
  CHECK(self.get(0, 1) == black);
  CHECK(self.get(0, 2) == white);
}

TEST_CASE("plot: encode_png round-trips through stb_image") {
  Image img(7, 5);
  for (int y = 0; y < 5; ++y)
    for (int x = 0; x < 7; ++x)
      img.set(x, y,
              Rgb{static_cast<std::uint8_t>(x * 36), static_cast<std::uint8_t>(y * 60),
                  static_cast<std::uint8_t>((x * 7 + y * 13) % 256)});
  const std::vector<std::uint8_t> png = encode_png(img);
  REQUIRE(png.size() > 8);
  CHECK(png[0] == 0x89);
  CHECK(png[1] == 'P');
  CHECK(png[2] == 'N');
  CHECK(png[3] == 'G');
  const Decoded d = decode(png);
  CHECK(d.width == 7);
  CHECK(d.height == 5);
  CHECK(d.rgb == img.pixels());
  CHECK_THROWS_AS(encode_png(Image(0, 3)), subgoal::Error);
}

TEST_CASE("plot: write_png writes a decodable file, and throws subgoal::Error when it cannot") {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("subgoal-test-plot-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string path = (dir / "figure.png").string();
  Image img(9, 4, Rgb{10, 200, 30});
  img.set(8, 3, black);
  write_png(img, path);
  int w = 0, h = 0, channels = 0;
  unsigned char* data = stbi_load(path.c_str(), &w, &h, &channels, 3);
  REQUIRE(data != nullptr);
  CHECK(w == 9);
  CHECK(h == 4);
  CHECK(std::vector<std::uint8_t>(data, data + 9 * 4 * 3) == img.pixels());
  stbi_image_free(data);
  // No temporary file is left beside the result.
  CHECK(std::distance(fs::directory_iterator(dir), fs::directory_iterator()) == 1);
  fs::remove_all(dir);

  const std::string bad = "/nonexistent-subgoal-dir/sub/figure.png";
  CHECK_THROWS_AS(write_png(img, bad), subgoal::Error);
  try {
    write_png(img, bad);
  } catch (const subgoal::Error& e) {
    CHECK(std::string(e.what()).find(bad) != std::string::npos);
  }
  CHECK_THROWS_AS(write_png(Image(0, 0), (fs::temp_directory_path() / "empty.png").string()), subgoal::Error);
}

TEST_CASE("plot: heatmap size is the grid plus margins, title and colour bar") {
  GridHeatmap h = small_spec();
  HeatmapLayout l = heatmap_layout(h);
  Image img = render_grid_heatmap(h);
  CHECK(l.cell_pixels == 20);
  CHECK(img.width() == 4 * 20 + 2 * 8);
  CHECK(img.height() == 3 * 20 + 2 * 8);
  CHECK(l.width == img.width());
  CHECK(l.height == img.height());
  CHECK(l.grid_x == 8);
  CHECK(l.grid_y == 8);
  CHECK_FALSE(l.colorbar);

  h.title = std::string("T");  // not = "T": GCC 12 warns (bogus -Wrestrict) on one-character literals
  l = heatmap_layout(h);
  CHECK(render_grid_heatmap(h).height() == 3 * 20 + 2 * 8 + Image::text_height(2) + 8);
  CHECK(l.grid_y == 8 + Image::text_height(2) + 8);

  h.colorbar = true;
  l = heatmap_layout(h);
  img = render_grid_heatmap(h);
  REQUIRE(l.colorbar);
  CHECK(img.width() == l.width);
  CHECK(l.width == 2 * 8 + 4 * 20 + 12 + 14 + 4 + Image::text_width("10"));
  CHECK(l.bar_x == l.grid_x + 4 * 20 + 12);
  // The bar runs from the top colour (max) to the bottom colour (0).
  CHECK(img.get(l.bar_x + 7, l.bar_y) == sequential_color(1.0));
  CHECK(img.get(l.bar_x + 7, l.bar_y + l.bar_height - 1) == sequential_color(0.0));

  h.title = std::string(60, 'W');  // a title wider than the grid widens the image
  l = heatmap_layout(h);
  CHECK(l.width == 2 * 8 + Image::text_width(h.title, 2));
  CHECK(l.grid_x > 8);
}

TEST_CASE("plot: heatmap colours walls, goal, values and overlays") {
  const GridHeatmap h = small_spec();
  const HeatmapLayout l = heatmap_layout(h);
  const Image img = render_grid_heatmap(h);
  const int cp = l.cell_pixels;
  // A pixel near the cell's corner, clear of letters, dots and arrows.
  auto corner = [&](int r, int c) { return img.get(cell_left(l, c) + 1, cell_top(l, r) + 1); };
  auto centre = [&](int r, int c) { return img.get(cell_left(l, c) + cp / 2, cell_top(l, r) + cp / 2); };

  CHECK(corner(0, 0) == h.style.wall);
  CHECK(corner(0, 1) == sequential_color(0.0));  // zero
  CHECK(corner(0, 2) == sequential_color(0.5));  // half the max
  CHECK(corner(0, 3) == sequential_color(1.0));  // the max
  CHECK_FALSE(corner(0, 3) == corner(0, 1));
  CHECK(corner(1, 0) == white);  // NaN: no value
  CHECK(corner(1, 1) == h.style.goal);

  // "G" and "S" put ink of a contrasting colour in their cells.
  auto ink_in = [&](int r, int c, Rgb background) {
    return count_pixels(img, cell_left(l, c), cell_top(l, r), cp, cp, [&](Rgb p) { return !(p == background); });
  };
  CHECK(ink_in(1, 1, h.style.goal) > 5);
  CHECK(ink_in(2, 0, sequential_color(0.0)) > 5);
  CHECK(ink_in(2, 3, sequential_color(0.0)) == 0);  // a plain cell has none

  // Subgoal: a dot of the subgoal colour with a dark rim.
  CHECK(centre(1, 2) == h.style.subgoal);
  CHECK(count_pixels(img, cell_left(l, 2), cell_top(l, 1), cp, cp, [&](Rgb p) { return p == h.style.subgoal_border; }) >
        10);
  CHECK(corner(1, 2) == sequential_color(0.0));

  // Ground truth: an outline along the cell's edge, its centre untouched.
  CHECK(img.get(cell_left(l, 3), cell_top(l, 1)) == h.style.ground_truth);
  CHECK(img.get(cell_left(l, 3) + cp - 1, cell_top(l, 1) + cp / 2) == h.style.ground_truth);
  CHECK(centre(1, 3) == sequential_color(0.0));

  // Highlight: the cell colour tinted towards the highlight colour.
  const Rgb tinted = corner(2, 1);
  CHECK_FALSE(tinted == sequential_color(0.0));
  const Rgb base = sequential_color(0.0);
  const Rgb hl = h.style.highlight;
  CHECK(std::abs(tinted.r - hl.r) < std::abs(base.r - hl.r));
  CHECK(std::abs(tinted.g - hl.g) <= std::abs(base.g - hl.g));

  // The frame around the grid sits in the margin, just outside cell (0, 0).
  CHECK_FALSE(img.get(l.grid_x - 1, l.grid_y - 1) == white);
  CHECK(img.get(0, 0) == white);
}

TEST_CASE("plot: heatmap arrows point the way the policy says") {
  for (int direction : {0, 1}) {
    GridHeatmap h;
    h.rows = 1;
    h.cols = 1;
    h.value = {0.0};
    h.arrows = {direction};
    h.cell_pixels = 30;
    h.colorbar = false;
    const HeatmapLayout l = heatmap_layout(h);
    const Image img = render_grid_heatmap(h);
    const Rgb background = sequential_color(0.0);
    const auto ink = [&](Rgb p) { return !(p == background); };
    const int top = count_pixels(img, l.grid_x, l.grid_y, 30, 12, ink);
    const int bottom = count_pixels(img, l.grid_x, l.grid_y + 18, 30, 12, ink);
    if (direction == 0)
      CHECK(top > bottom);
    else
      CHECK(bottom > top);
  }
}

TEST_CASE("plot: heatmap survives all-zero, all-NaN, empty, mismatched and extreme input") {
  SUBCASE("all zero: one colour, no division by zero") {
    GridHeatmap h;
    h.rows = 2;
    h.cols = 3;
    h.value.assign(6, 0.0);
    h.cell_pixels = 10;
    const HeatmapLayout l = heatmap_layout(h);
    const Image img = render_grid_heatmap(h);
    CHECK(l.colorbar);
    CHECK(count_pixels(img, l.grid_x, l.grid_y, 30, 20, [](Rgb p) { return p == sequential_color(0.0); }) == 600);
  }
  SUBCASE("all NaN: white cells and no colour bar") {
    GridHeatmap h;
    h.rows = 2;
    h.cols = 2;
    h.value.assign(4, qnan);
    h.cell_pixels = 10;
    const HeatmapLayout l = heatmap_layout(h);
    const Image img = render_grid_heatmap(h);
    CHECK_FALSE(l.colorbar);
    CHECK(img.width() == 2 * 10 + 16);
    CHECK(count_pixels(img, l.grid_x, l.grid_y, 20, 20, [](Rgb p) { return p == white; }) == 400);
  }
  SUBCASE("no cells") {
    GridHeatmap h;
    const Image img = render_grid_heatmap(h);
    CHECK(img.width() == 16);
    CHECK(img.height() == 16);
    h.rows = -4;
    h.cols = 3;
    h.title = "empty";
    CHECK(render_grid_heatmap(h).width() > 16);
  }
  SUBCASE("short vectors, cells outside the grid, odd arrows and cell sizes") {
    GridHeatmap h;
    h.rows = 3;
    h.cols = 3;
    h.wall = {true};
    h.value = {1.0, 2.0};
    h.arrows = {0, 9, -7};
    h.start = Cell{-1, 0};
    h.goal = Cell{3, 3};
    h.subgoals = {Cell{0, 5}, Cell{100, -100}};
    h.ground_truth = {Cell{-1, -1}};
    h.highlight = {Cell{3, 0}};
    for (int cp : {-5, 0, 1, 2, 5, 24, 100000}) {
      h.cell_pixels = cp;
      const HeatmapLayout l = heatmap_layout(h);
      const Image img = render_grid_heatmap(h);
      CHECK(img.width() == l.width);
      CHECK(l.cell_pixels >= 1);
      CHECK(l.cell_pixels <= 256);
    }
  }
  SUBCASE("huge and infinite values") {
    GridHeatmap h;
    h.rows = 1;
    h.cols = 4;
    h.value = {-1e308, 1e308, infty, -infty};
    h.cell_pixels = 10;
    const HeatmapLayout l = heatmap_layout(h);
    const Image img = render_grid_heatmap(h);
    CHECK(img.get(l.grid_x + 15, l.grid_y + 5) == sequential_color(1.0));
    CHECK(img.get(l.grid_x + 5, l.grid_y + 5) == sequential_color(0.0));
    CHECK(img.get(l.grid_x + 25, l.grid_y + 5) == sequential_color(1.0));
  }
  SUBCASE("big grids shrink their cells; absurd ones throw") {
    GridHeatmap h;
    h.rows = 1000;
    h.cols = 10;
    h.colorbar = false;
    const HeatmapLayout l = heatmap_layout(h);
    CHECK(l.cell_pixels == 8);
    CHECK(render_grid_heatmap(h).height() == 1000 * 8 + 16);
    h.rows = 1'000'000;
    CHECK_THROWS_AS(heatmap_layout(h), subgoal::Error);
    CHECK_THROWS_AS(render_grid_heatmap(h), subgoal::Error);
  }
}

TEST_CASE("plot: compose_grid lays panels out with labels and title") {
  const Rgb red{220, 0, 0};
  const Rgb blue{0, 0, 220};
  const Rgb green{0, 160, 0};
  std::vector<std::vector<Image>> panels{{Image(20, 10, red), Image(30, 15, blue)}, {Image(20, 10, green)}};
  const Image bare = compose_grid(panels);
  // Cells of 30x15 (the largest panel), a 10 px gap, 10 px margins.
  CHECK(bare.width() == 2 * 10 + 2 * 30 + 10);
  CHECK(bare.height() == 2 * 10 + 2 * 15 + 10);
  // Panels are centred in their cells.
  CHECK(bare.get(10 + 15, 10 + 7) == red);
  CHECK(bare.get(10, 10 + 7) == white);  // the red panel is narrower than its cell
  CHECK(bare.get(10 + 5, 10 + 2) == red);
  CHECK(bare.get(10 + 40 + 15, 10 + 7) == blue);
  CHECK(bare.get(10 + 40, 10) == blue);
  CHECK(bare.get(10 + 15, 10 + 25 + 7) == green);
  CHECK(bare.get(10 + 40 + 15, 10 + 25 + 7) == white);  // ragged row: empty cell

  const Image labelled = compose_grid(panels, {"row A", "row B"}, {"one", "two"}, "Title");
  const int row_label_w = std::max(Image::text_width("row A", 2), Image::text_width("row B", 2));
  CHECK(labelled.width() == bare.width() + row_label_w + 10);
  CHECK(labelled.height() == bare.height() + (Image::text_height(2) + 5) + (Image::text_height(2) + 10));
  CHECK(count_color(labelled, red) == 200);
  CHECK(count_color(labelled, blue) == 450);
  // Label ink: there is dark text left of the panels and above them.
  const auto dark = [](Rgb p) { return luminance(p) < 100 && p.b < 100 && p.g < 100; };
  CHECK(count_pixels(labelled, 0, 0, row_label_w + 10, labelled.height(), dark) > 20);
  CHECK(count_pixels(labelled, 0, 0, labelled.width(), 10 + Image::text_height(2), dark) > 20);

  const Image none = compose_grid({});
  CHECK(none.width() == 20);
  CHECK(none.height() == 20);
  CHECK(compose_grid({{}, {}}, {"a", "b", "c"}, {"x"}, "t").width() > 20);
}

TEST_CASE("plot: line plot draws its series inside the plot area") {
  LinePlot p;
  p.title = "Steps";
  p.x_label = "episode";
  p.y_label = "steps";
  Series a;
  a.label = "a";
  Series b;
  b.label = "b";
  for (int i = 0; i <= 20; ++i) {
    a.x.push_back(i);
    a.y.push_back(i * i);
    a.lo.push_back(i * i - 20.0);
    a.hi.push_back(i * i + 20.0);
    b.x.push_back(i);
    b.y.push_back(400.0 - i * 10.0);
  }
  p.series = {a, b};
  const Image img = render_line_plot(p);
  CHECK(img.width() == 640);
  CHECK(img.height() == 420);
  for (int k = 0; k < 2; ++k) {
    const Rgb c = series_color(k);
    int min_x = img.width(), max_x = -1, min_y = img.height(), max_y = -1, n = 0;
    for (int y = 0; y < img.height(); ++y)
      for (int x = 0; x < img.width(); ++x)
        if (img.get(x, y) == c) {
          ++n;
          min_x = std::min(min_x, x);
          max_x = std::max(max_x, x);
          min_y = std::min(min_y, y);
          max_y = std::max(max_y, y);
        }
    CAPTURE(k);
    CHECK(n > 300);  // a 2-px line across most of the width
    CHECK(max_x - min_x > 400);
    CHECK(min_x > 30);  // inside the axes, clear of the tick labels
    CHECK(min_y > 20);
    CHECK(max_y < img.height() - 30);
  }
  // Series a's band: its colour at 20% over white.
  const Rgb c0 = series_color(0);
  const auto band = [&](Rgb q) {
    return std::abs(q.r - (255 + (c0.r - 255) * 0.2)) <= 1 && std::abs(q.g - (255 + (c0.g - 255) * 0.2)) <= 1 &&
           std::abs(q.b - (255 + (c0.b - 255) * 0.2)) <= 1;
  };
  CHECK(count_pixels(img, 0, 0, img.width(), img.height(), band) > 500);
  // The centre of the figure has non-background pixels (grid lines, series).
  CHECK(count_pixels(img, 160, 105, 320, 210, [](Rgb q) { return !(q == white); }) > 500);

  // The same data on a log axis still lands inside the figure.
  p.log_y = true;
  const Image log_img = render_line_plot(p);
  CHECK(count_color(log_img, series_color(1)) > 300);
}

TEST_CASE("plot: line plot survives empty, NaN, mismatched and extreme input") {
  LinePlot p;
  p.width = 300;
  p.height = 200;
  SUBCASE("no series") {
    const Image img = render_line_plot(p);
    CHECK(img.width() == 300);
    CHECK(count_not(img, white) > 0);  // the axes are there
  }
  SUBCASE("empty, NaN-only and mismatched series") {
    Series empty;
    empty.label = "empty";
    Series nans;
    nans.y = {qnan, qnan, infty};
    Series mismatched;
    mismatched.x = {1, 2, 3, 4, 5};
    mismatched.y = {1, 2};
    mismatched.lo = {0};  // wrong size: no band
    mismatched.hi = {3, 4};
    Series indexed;  // no x: plotted against 0, 1, 2, ...
    indexed.y = {3, qnan, 5, 6};
    p.series = {empty, nans, mismatched, indexed};
    const Image img = render_line_plot(p);
    CHECK(img.height() == 200);
    CHECK(count_color(img, series_color(3)) > 0);
  }
  SUBCASE("constant, huge and log-axis non-positive values") {
    Series constant;
    constant.y = {5, 5, 5};
    Series huge;
    huge.x = {-1e308, 1e308};
    huge.y = {1e308, -1e308};
    Series nonpositive;
    nonpositive.y = {0, -1, 10, 100};
    p.series = {constant};
    CHECK(count_color(render_line_plot(p), series_color(0)) > 100);  // a flat line, not nothing
    p.series = {constant, huge, nonpositive};
    CHECK(render_line_plot(p).width() == 300);
    p.log_y = true;
    CHECK(render_line_plot(p).width() == 300);
    p.series = {nonpositive};
    p.series[0].y = {0, -5};
    CHECK(render_line_plot(p).width() == 300);
  }
  SUBCASE("degenerate sizes") {
    Series s;
    s.y = {1, 2, 3};
    s.label = "a series with a long label";
    p.series = {s};
    p.title = "title";
    for (auto [w, h] : {std::pair{1, 1}, std::pair{0, -5}, std::pair{40, 30}, std::pair{2000, 20}}) {
      p.width = w;
      p.height = h;
      const Image img = render_line_plot(p);
      CHECK(img.width() == std::max(w, 1));
      CHECK(img.height() == std::max(h, 1));
    }
    p.width = 10'000'000;
    CHECK(render_line_plot(p).width() == Image::max_side);
  }
}
