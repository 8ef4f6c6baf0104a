/// \file plot.cpp
/// Raster plotting for the paper's figures. Everything is drawn on the CPU into an RGB8 buffer:
/// lines and discs are anti-aliased by coverage of the pixel centre's distance to the shape,
/// text comes from stb_easy_font's axis-aligned quads scaled by an integer (so it stays crisp),
/// and PNG encoding is stb_image_write's, in memory, written through write_file_atomically.

#include "subgoal/figures/plot.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <limits>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "subgoal/error.hpp"
#include "subgoal/io.hpp"

// The stb headers are C code written for many compilers; our warning set is not theirs.
// STB_IMAGE_WRITE_STATIC keeps the implementation private to this file, so it cannot clash with
// the copy in Debian's libstb that the build also links.
#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wconversion"
#pragma GCC diagnostic ignored "-Wsign-conversion"
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#pragma GCC diagnostic ignored "-Wunused-function"
#endif
#define STB_IMAGE_WRITE_STATIC
#define STB_IMAGE_WRITE_IMPLEMENTATION
#include <stb/stb_easy_font.h>
#include <stb/stb_image_write.h>
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif

namespace subgoal::plot {
namespace {

constexpr Rgb text_color{30, 30, 30};
constexpr Rgb frame_color{70, 70, 70};
constexpr Rgb grid_line_color{232, 232, 232};
constexpr Rgb nan_color{128, 128, 128};

/// Rounds `v` down to an int clamped to [lo, hi]; NaN gives lo. Every double -> pixel index
/// conversion goes through here, so huge or NaN coordinates never overflow an int.
int clamp_floor(double v, int lo, int hi) noexcept {
  if (!(v >= lo)) return lo;  // also catches NaN
  if (v >= hi) return hi;
  return static_cast<int>(std::floor(v));
}

int clamp_ceil(double v, int lo, int hi) noexcept {
  if (!(v >= lo)) return lo;
  if (v >= hi) return hi;
  return static_cast<int>(std::ceil(v));
}

double clamp01(double v) noexcept { return v < 0.0 ? 0.0 : (v > 1.0 ? 1.0 : v); }

std::uint8_t to_byte(double v) noexcept { return static_cast<std::uint8_t>(std::lround(std::clamp(v, 0.0, 255.0))); }

Rgb mix(Rgb a, Rgb b, double t) noexcept {
  return {to_byte(a.r + (b.r - a.r) * t), to_byte(a.g + (b.g - a.g) * t), to_byte(a.b + (b.b - a.b) * t)};
}

/// Perceived brightness in [0, 255] (Rec. 601 weights), to pick dark or light marks on a cell.
double luminance(Rgb c) noexcept { return 0.299 * c.r + 0.587 * c.g + 0.114 * c.b; }

Rgb contrasting(Rgb background) noexcept { return luminance(background) > 140.0 ? Rgb{25, 25, 25} : white; }

bool finite(double v) noexcept { return std::isfinite(v); }

// ---------------------------------------------------------------------------------------------
// Text: stb_easy_font describes each glyph as horizontal and vertical 1-unit-wide segments
// (quads with integer corners). We ask for one character at a time, so the vertex buffer has a
// fixed small size and odd characters can be replaced before stb indexes its table with them.

/// stb_easy_font's line pitch and the glyph box height (capitals 0..7, descenders to 9).
constexpr int font_line_pitch = 12;
constexpr int font_box_height = 9;

char printable(char c) noexcept { return (c >= 32 && c <= 126) ? c : '?'; }

struct Quad {
  int x0, y0, x1, y1;  ///< font units, relative to the character's origin
};

/// The quads of one character; returns how many were written.
int glyph_quads(char c, std::array<Quad, 32>& out) noexcept {
  // 64 bytes per quad (4 vertices of x, y, z, rgba); no glyph has more than 16 quads.
  std::array<char, 64 * 32> buffer{};
  char text[2] = {printable(c), '\0'};
  const int n = stb_easy_font_print(0.0f, 0.0f, text, nullptr, buffer.data(), static_cast<int>(buffer.size()));
  const int count = std::clamp(n, 0, static_cast<int>(out.size()));
  for (int q = 0; q < count; ++q) {
    float a[2];
    float b[2];
    // Vertex 0 is the quad's top-left corner, vertex 2 its bottom-right.
    std::memcpy(a, buffer.data() + q * 64, sizeof a);
    std::memcpy(b, buffer.data() + q * 64 + 32, sizeof b);
    out[q] = {static_cast<int>(std::lround(a[0])), static_cast<int>(std::lround(a[1])),
              static_cast<int>(std::lround(b[0])), static_cast<int>(std::lround(b[1]))};
  }
  return count;
}

int glyph_advance(char c) noexcept { return stb_easy_font_charinfo[printable(c) - 32].advance & 15; }

/// Calls f(quad) for every quad of `text` in font units, lines stacked `font_line_pitch` apart.
template <class F>
void for_each_text_quad(const std::string& text, F&& f) noexcept {
  int pen_x = 0;
  int pen_y = 0;
  std::array<Quad, 32> quads{};
  for (char c : text) {
    if (c == '\n') {
      pen_x = 0;
      pen_y += font_line_pitch;
      continue;
    }
    const int n = glyph_quads(c, quads);
    for (int q = 0; q < n; ++q)
      f(Quad{pen_x + quads[q].x0, pen_y + quads[q].y0, pen_x + quads[q].x1, pen_y + quads[q].y1});
    pen_x += glyph_advance(c);
  }
}

/// Ink width of the widest line in font units: the last glyph's trailing spacing is not counted,
/// so centred and right-aligned text sits where it should.
int text_width_units(const std::string& text) noexcept {
  int widest = 0;
  int pen = 0;
  int line_right = 0;
  std::array<Quad, 32> quads{};
  for (char c : text) {
    if (c == '\n') {
      widest = std::max(widest, line_right);
      pen = 0;
      line_right = 0;
      continue;
    }
    const int n = glyph_quads(c, quads);
    int right = glyph_advance(c);  // a space (no quads) counts its full advance
    if (n > 0) {
      right = 0;
      for (int q = 0; q < n; ++q) right = std::max(right, quads[q].x1);
    }
    line_right = std::max(line_right, pen + right);
    pen += glyph_advance(c);
  }
  return std::max(widest, line_right);
}

int clamp_scale(int scale) noexcept { return std::clamp(scale, 1, 16); }

/// Figure titles: the text struck twice, one pixel apart, which reads as bold at scale >= 2.
void draw_bold_text(Image& img, int x, int y, const std::string& text, Rgb color, int scale) noexcept {
  img.draw_text(x, y, text, color, scale);
  if (scale >= 2) img.draw_text(x + 1, y, text, color, scale);
}

// ---------------------------------------------------------------------------------------------
// Shapes that need coverage sampling.

/// Calls cover(x, y, coverage) for every pixel of a `width` x `height` image near the segment
/// (x0,y0)-(x1,y1) drawn with round caps and half-width `half`. Coverage is 1 where the pixel
/// centre lies within `half` of the segment and falls off linearly over one pixel beyond that.
template <class Cover>
void stroke_segment(int width, int height, double x0, double y0, double x1, double y1, double half,
                    Cover&& cover) noexcept {
  if (!(finite(x0) && finite(y0) && finite(x1) && finite(y1))) return;
  const double dx = x1 - x0;
  const double dy = y1 - y0;
  if (!(finite(dx) && finite(dy))) return;
  // Clip to the image grown by the pen (Liang-Barsky), so far-away endpoints cost nothing and
  // the bounding box below stays small.
  const double margin = half + 2.0;
  double t0 = 0.0;
  double t1 = 1.0;
  auto clip = [&](double p, double q) {
    if (p == 0.0) return q >= 0.0;
    const double r = q / p;
    if (p < 0.0) {
      if (r > t1) return false;
      t0 = std::max(t0, r);
    } else {
      if (r < t0) return false;
      t1 = std::min(t1, r);
    }
    return true;
  };
  if (!clip(-dx, x0 + margin) || !clip(dx, width + margin - x0) || !clip(-dy, y0 + margin) ||
      !clip(dy, height + margin - y0))
    return;
  const double ax = x0 + t0 * dx;
  const double ay = y0 + t0 * dy;
  const double bx = x0 + t1 * dx;
  const double by = y0 + t1 * dy;
  const double len2 = (bx - ax) * (bx - ax) + (by - ay) * (by - ay);
  const int px0 = clamp_floor(std::min(ax, bx) - half - 1.0, 0, width);
  const int px1 = clamp_ceil(std::max(ax, bx) + half + 1.0, 0, width);
  const int py0 = clamp_floor(std::min(ay, by) - half - 1.0, 0, height);
  const int py1 = clamp_ceil(std::max(ay, by) + half + 1.0, 0, height);
  for (int y = py0; y < py1; ++y)
    for (int x = px0; x < px1; ++x) {
      const double cx = x + 0.5 - ax;
      const double cy = y + 0.5 - ay;
      const double s = len2 > 0.0 ? clamp01((cx * (bx - ax) + cy * (by - ay)) / len2) : 0.0;
      const double ex = cx - s * (bx - ax);
      const double ey = cy - s * (by - ay);
      const double coverage = std::min(1.0, half + 0.5 - std::sqrt(ex * ex + ey * ey));
      if (coverage > 0.0) cover(x, y, coverage);
    }
}

/// Fills the triangle abc, anti-aliased by 4x4 supersampling (arrow heads are a few pixels big).
void fill_triangle(Image& img, double ax, double ay, double bx, double by, double cx, double cy, Rgb color) noexcept {
  if (!(finite(ax) && finite(ay) && finite(bx) && finite(by) && finite(cx) && finite(cy))) return;
  const int x0 = clamp_floor(std::min({ax, bx, cx}), 0, img.width());
  const int x1 = clamp_ceil(std::max({ax, bx, cx}), 0, img.width());
  const int y0 = clamp_floor(std::min({ay, by, cy}), 0, img.height());
  const int y1 = clamp_ceil(std::max({ay, by, cy}), 0, img.height());
  const double area = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax);
  if (area == 0.0) return;
  const double sign = area > 0.0 ? 1.0 : -1.0;
  auto inside = [&](double px, double py) {
    const double e0 = ((bx - ax) * (py - ay) - (by - ay) * (px - ax)) * sign;
    const double e1 = ((cx - bx) * (py - by) - (cy - by) * (px - bx)) * sign;
    const double e2 = ((ax - cx) * (py - cy) - (ay - cy) * (px - cx)) * sign;
    return e0 >= 0.0 && e1 >= 0.0 && e2 >= 0.0;
  };
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) {
      int hits = 0;
      for (int sy = 0; sy < 4; ++sy)
        for (int sx = 0; sx < 4; ++sx) hits += inside(x + (sx + 0.5) / 4.0, y + (sy + 0.5) / 4.0) ? 1 : 0;
      if (hits > 0) img.blend(x, y, color, hits / 16.0);
    }
}

// ---------------------------------------------------------------------------------------------
// Numbers on axes and colour bars.

/// Formats `v` with `decimals` digits after the point, without a "-0".
std::string format_fixed(double v, int decimals) {
  if (v == 0.0) v = 0.0;  // turns -0.0 into 0.0
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", std::clamp(decimals, 0, 12), v);
  std::string s = buf;
  if (s.find_first_not_of("-0.") == std::string::npos && s[0] == '-') s.erase(0, 1);
  return s;
}

/// Compact "%g"-style formatting for colour-bar labels (3 significant digits).
std::string format_short(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  if (v == 0.0) return "0";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

struct Ticks {
  std::vector<double> at;  ///< positions in axis units (log10 of the value on a log axis)
  std::vector<std::string> labels;
};

/// About five ticks at multiples of a "nice" step (1, 2, 5 x 10^k; 2.5 when clearly better)
/// inside [lo, hi], labelled with as many decimals as the step needs.
Ticks nice_ticks(double lo, double hi) {
  Ticks t;
  const double span = hi - lo;
  if (!(span > 0.0) || !finite(span)) return t;
  const double base = std::pow(10.0, std::floor(std::log10(span)));
  double best_step = base;
  double best_score = std::numeric_limits<double>::infinity();
  for (double scale : {0.01, 0.1, 1.0}) {
    for (double m : {1.0, 2.0, 2.5, 5.0}) {
      const double step = m * base * scale;
      const double count = std::floor(hi / step) - std::ceil(lo / step) + 1.0;
      const double score = std::abs(count - 5.0) + (m == 2.5 ? 1.01 : 0.0);
      if (count >= 2.0 && score < best_score) {
        best_score = score;
        best_step = step;
      }
    }
  }
  const double step = best_step;
  const double first = std::ceil(lo / step);
  const double last = std::floor(hi / step);
  if (!(last - first < 50.0)) return t;
  const double mantissa = step / std::pow(10.0, std::floor(std::log10(step) + 1e-9));
  int decimals = std::max(0, -static_cast<int>(std::floor(std::log10(step) + 1e-9)));
  if (std::abs(mantissa - 2.5) < 1e-6) decimals += 1;
  const bool scientific = std::max(std::abs(lo), std::abs(hi)) >= 1e6 || step < 1e-4;
  for (double k = first; k <= last; k += 1.0) {
    double v = k * step;
    if (std::abs(v) < step * 1e-9) v = 0.0;
    t.at.push_back(v);
    t.labels.push_back(scientific ? format_short(v) : format_fixed(v, decimals));
  }
  return t;
}

/// Label of 10^k for a log axis.
std::string power_of_ten_label(int k) {
  if (k >= 0 && k <= 5) return format_fixed(std::pow(10.0, k), 0);
  if (k < 0 && k >= -4) return format_fixed(std::pow(10.0, k), -k);
  return "1e" + std::to_string(k);
}

/// Ticks for a log10 axis spanning [lo, hi] in log units: powers of ten when at least three
/// fit, else 1-3 or 1-2-5 multiples of them, else nice ticks of the values themselves placed at
/// their logarithms (an axis spanning less than a decade).
Ticks log_ticks(double lo, double hi) {
  Ticks t;
  const double span = hi - lo;
  if (!(span > 0.0) || !finite(span)) return t;
  const double first_decade = std::floor(lo);
  const double last_decade = std::floor(hi);
  if (last_decade - std::ceil(lo) + 1.0 >= 3.0) {
    const double step = std::max(1.0, std::ceil(span / 6.0));
    for (double k = std::ceil(lo / step) * step; k <= hi; k += step) {
      t.at.push_back(k);
      t.labels.push_back(power_of_ten_label(static_cast<int>(std::lround(k))));
    }
    return t;
  }
  const std::vector<std::vector<double>> mantissa_sets{{1.0, 3.0}, {1.0, 2.0, 5.0}};
  for (const auto& mantissas : mantissa_sets) {
    Ticks candidate;
    for (double k = first_decade; k <= last_decade; k += 1.0)
      for (double m : mantissas) {
        const double at = k + std::log10(m);
        if (at < lo || at > hi) continue;
        const double v = m * std::pow(10.0, k);
        candidate.at.push_back(at);
        candidate.labels.push_back(k >= 0.0 && k < 6.0    ? format_fixed(v, 0)
                                   : k < 0.0 && k >= -4.0 ? format_fixed(v, static_cast<int>(-k))
                                                          : format_short(v));
      }
    if (candidate.at.size() >= 3) return candidate;
  }
  const Ticks linear = nice_ticks(std::pow(10.0, lo), std::pow(10.0, hi));
  for (std::size_t i = 0; i < linear.at.size(); ++i) {
    if (!(linear.at[i] > 0.0)) continue;
    t.at.push_back(std::log10(linear.at[i]));
    t.labels.push_back(linear.labels[i]);
  }
  return t;
}

/// Largest finite magnitude we let into axis arithmetic, so hi - lo never overflows.
constexpr double axis_limit = 1e300;

struct Range {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  void add(double v) noexcept {
    if (!finite(v)) return;
    v = std::clamp(v, -axis_limit, axis_limit);
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  bool empty() const noexcept { return !(lo <= hi); }
};

/// The data range widened when degenerate and padded by 4% on both sides.
Range padded(Range r, bool log_axis) {
  if (r.empty()) return {0.0, 1.0};
  if (r.hi - r.lo <= std::abs(r.hi) * 1e-12 || r.hi == r.lo) {
    const double half = log_axis ? 0.5 : (r.lo == 0.0 ? 1.0 : std::abs(r.lo) * 0.1);
    r.lo -= half;
    r.hi += half;
  }
  const double pad = (r.hi - r.lo) * 0.04;
  return {r.lo - pad, r.hi + pad};
}

}  // namespace

// =============================================================================================
// Colours

Rgb sequential_color(double t) {
  if (std::isnan(t)) return nan_color;
  // R's viridis(10), equally spaced, linearly interpolated.
  static constexpr std::array<Rgb, 10> stops{{{68, 1, 84},
                                              {72, 40, 120},
                                              {62, 74, 137},
                                              {49, 104, 142},
                                              {38, 130, 142},
                                              {31, 158, 137},
                                              {53, 183, 121},
                                              {109, 205, 89},
                                              {180, 222, 44},
                                              {253, 231, 37}}};
  const double pos = clamp01(t) * static_cast<double>(stops.size() - 1);
  const std::size_t i = std::min(static_cast<std::size_t>(pos), stops.size() - 2);
  return mix(stops[i], stops[i + 1], pos - static_cast<double>(i));
}

Rgb series_color(int index) {
  // Tableau 10 (matplotlib's default cycle).
  static constexpr std::array<Rgb, 10> palette{{{31, 119, 180},
                                                {255, 127, 14},
                                                {44, 160, 44},
                                                {214, 39, 40},
                                                {148, 103, 189},
                                                {140, 86, 75},
                                                {227, 119, 194},
                                                {127, 127, 127},
                                                {188, 189, 34},
                                                {23, 190, 207}}};
  const int n = static_cast<int>(palette.size());
  return palette[static_cast<std::size_t>(((index % n) + n) % n)];
}

// =============================================================================================
// Image

Image::Image(int width, int height, Rgb background) : width_(std::max(width, 0)), height_(std::max(height, 0)) {
  if (width_ > max_side || height_ > max_side)
    throw Error("plot::Image: size " + std::to_string(width) + "x" + std::to_string(height) + " exceeds the limit of " +
                std::to_string(max_side) + " pixels per side");
  pixels_.resize(static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_) * 3);
  for (std::size_t i = 0; i < pixels_.size(); i += 3) {
    pixels_[i] = background.r;
    pixels_[i + 1] = background.g;
    pixels_[i + 2] = background.b;
  }
}

void Image::set(int x, int y, Rgb color) noexcept {
  if (x < 0 || y < 0 || x >= width_ || y >= height_) return;
  const std::size_t i = (static_cast<std::size_t>(y) * width_ + x) * 3;
  pixels_[i] = color.r;
  pixels_[i + 1] = color.g;
  pixels_[i + 2] = color.b;
}

Rgb Image::get(int x, int y) const {
  if (x < 0 || y < 0 || x >= width_ || y >= height_)
    throw std::out_of_range("plot::Image::get: (" + std::to_string(x) + ", " + std::to_string(y) + ") outside " +
                            std::to_string(width_) + "x" + std::to_string(height_));
  const std::size_t i = (static_cast<std::size_t>(y) * width_ + x) * 3;
  return {pixels_[i], pixels_[i + 1], pixels_[i + 2]};
}

void Image::blend(int x, int y, Rgb color, double alpha) noexcept {
  if (x < 0 || y < 0 || x >= width_ || y >= height_ || std::isnan(alpha)) return;
  const double a = clamp01(alpha);
  if (a <= 0.0) return;
  const std::size_t i = (static_cast<std::size_t>(y) * width_ + x) * 3;
  const Rgb old{pixels_[i], pixels_[i + 1], pixels_[i + 2]};
  const Rgb out = a >= 1.0 ? color : mix(old, color, a);
  pixels_[i] = out.r;
  pixels_[i + 1] = out.g;
  pixels_[i + 2] = out.b;
}

void Image::fill_rect(int x, int y, int w, int h, Rgb color) noexcept {
  if (w <= 0 || h <= 0) return;
  // 64-bit ends: x + w may overflow an int.
  const int x0 = std::max(x, 0);
  const int y0 = std::max(y, 0);
  const int x1 = static_cast<int>(std::min<long long>(static_cast<long long>(x) + w, width_));
  const int y1 = static_cast<int>(std::min<long long>(static_cast<long long>(y) + h, height_));
  for (int yy = y0; yy < y1; ++yy) {
    std::uint8_t* row = pixels_.data() + (static_cast<std::size_t>(yy) * width_) * 3;
    for (int xx = x0; xx < x1; ++xx) {
      row[xx * 3] = color.r;
      row[xx * 3 + 1] = color.g;
      row[xx * 3 + 2] = color.b;
    }
  }
}

void Image::draw_rect(int x, int y, int w, int h, Rgb color, int thickness) noexcept {
  if (w <= 0 || h <= 0) return;
  const int t = std::max(thickness, 1);
  if (2LL * t >= w || 2LL * t >= h) {
    fill_rect(x, y, w, h, color);
    return;
  }
  fill_rect(x, y, w, t, color);
  fill_rect(x,
            static_cast<int>(std::clamp<long long>(static_cast<long long>(y) + h - t, std::numeric_limits<int>::min(),
                                                   std::numeric_limits<int>::max())),
            w, t, color);
  fill_rect(x, y + t, t, h - 2 * t, color);
  fill_rect(static_cast<int>(std::clamp<long long>(static_cast<long long>(x) + w - t, std::numeric_limits<int>::min(),
                                                   std::numeric_limits<int>::max())),
            y + t, t, h - 2 * t, color);
}

void Image::draw_line(double x0, double y0, double x1, double y1, Rgb color, int thickness) noexcept {
  stroke_segment(width_, height_, x0, y0, x1, y1, std::max(thickness, 1) / 2.0,
                 [&](int x, int y, double coverage) { blend(x, y, color, coverage); });
}

void Image::draw_polyline(const std::vector<double>& xs, const std::vector<double>& ys, Rgb color,
                          int thickness) noexcept {
  const std::size_t n = std::min(xs.size(), ys.size());
  if (n == 0 || width_ == 0 || height_ == 0) return;
  // Coverage is the maximum over the segments, blended once: blending each segment separately
  // would darken every joint, where round caps overlap.
  std::vector<float> coverage;
  try {
    coverage.assign(static_cast<std::size_t>(width_) * height_, 0.0f);
  } catch (...) {
    return;
  }
  const double half = std::max(thickness, 1) / 2.0;
  auto ok = [&](std::size_t i) { return i < n && finite(xs[i]) && finite(ys[i]); };
  auto keep_max = [&](int x, int y, double c) {
    float& slot = coverage[static_cast<std::size_t>(y) * width_ + x];
    slot = std::max(slot, static_cast<float>(c));
  };
  for (std::size_t i = 0; i < n; ++i) {
    if (!ok(i)) continue;
    if (ok(i + 1))
      stroke_segment(width_, height_, xs[i], ys[i], xs[i + 1], ys[i + 1], half, keep_max);
    else if (i == 0 || !ok(i - 1))
      stroke_segment(width_, height_, xs[i], ys[i], xs[i], ys[i], half + 0.5, keep_max);
  }
  for (int y = 0; y < height_; ++y)
    for (int x = 0; x < width_; ++x) {
      const float c = coverage[static_cast<std::size_t>(y) * width_ + x];
      if (c > 0.0f) blend(x, y, color, c);
    }
}

void Image::fill_circle(double cx, double cy, double radius, Rgb color) noexcept {
  if (!(finite(cx) && finite(cy) && radius > 0.0)) return;
  const int x0 = clamp_floor(cx - radius - 1.0, 0, width_);
  const int x1 = clamp_ceil(cx + radius + 1.0, 0, width_);
  const int y0 = clamp_floor(cy - radius - 1.0, 0, height_);
  const int y1 = clamp_ceil(cy + radius + 1.0, 0, height_);
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) {
      const double coverage = radius + 0.5 - std::hypot(x + 0.5 - cx, y + 0.5 - cy);
      if (coverage > 0.0) blend(x, y, color, coverage);
    }
}

void Image::draw_arrow(double x0, double y0, double x1, double y1, Rgb color, int thickness) noexcept {
  if (!(finite(x0) && finite(y0) && finite(x1) && finite(y1))) return;
  const double dx = x1 - x0;
  const double dy = y1 - y0;
  const double len = std::hypot(dx, dy);
  if (!(len > 0.0) || !finite(len)) return;
  const double ux = dx / len;
  const double uy = dy / len;
  const int t = std::max(thickness, 1);
  const double head = std::min(len * 0.45, 4.0 + 2.5 * t);
  const double half_width = head * 0.6;
  // The shaft stops inside the head so its round cap does not poke out of the tip.
  draw_line(x0, y0, x1 - ux * head * 0.7, y1 - uy * head * 0.7, color, t);
  const double bx = x1 - ux * head;
  const double by = y1 - uy * head;
  fill_triangle(*this, x1, y1, bx - uy * half_width, by + ux * half_width, bx + uy * half_width, by - ux * half_width,
                color);
}

void Image::draw_text(int x, int y, const std::string& text, Rgb color, int scale) noexcept {
  const int s = clamp_scale(scale);
  for_each_text_quad(text, [&](const Quad& q) noexcept {
    fill_rect(x + q.x0 * s, y + q.y0 * s, (q.x1 - q.x0) * s, (q.y1 - q.y0) * s, color);
  });
}

void Image::draw_text_vertical(int x, int y, const std::string& text, Rgb color, int scale) noexcept {
  const int s = clamp_scale(scale);
  // Rotating by 90 degrees counter-clockwise maps text point (u, v) to (x + v, y + W - u).
  const int w = text_width_units(text) * s;
  for_each_text_quad(text, [&](const Quad& q) noexcept {
    fill_rect(x + q.y0 * s, y + w - q.x1 * s, (q.y1 - q.y0) * s, (q.x1 - q.x0) * s, color);
  });
}

int Image::text_width(const std::string& text, int scale) noexcept {
  return text_width_units(text) * clamp_scale(scale);
}

int Image::text_height(int scale) noexcept { return font_box_height * clamp_scale(scale); }

void Image::blit(const Image& other, int x, int y) noexcept {
  if (&other == this) {
    // Rows would be overwritten before they are read: copy first.
    try {
      const Image copy = other;
      blit(copy, x, y);
    } catch (...) {
      // Out of memory: nothing is drawn.
    }
    return;
  }
  const int x0 = std::max(x, 0);
  const int x1 = static_cast<int>(std::min<long long>(static_cast<long long>(x) + other.width_, width_));
  if (x1 <= x0) return;
  const int y0 = std::max(y, 0);
  const int y1 = static_cast<int>(std::min<long long>(static_cast<long long>(y) + other.height_, height_));
  for (int yy = y0; yy < y1; ++yy) {
    const std::size_t src = ((static_cast<std::size_t>(yy - y)) * other.width_ + (x0 - x)) * 3;
    const std::size_t dst = (static_cast<std::size_t>(yy) * width_ + x0) * 3;
    std::memcpy(pixels_.data() + dst, other.pixels_.data() + src, static_cast<std::size_t>(x1 - x0) * 3);
  }
}

// =============================================================================================
// PNG

std::vector<std::uint8_t> encode_png(const Image& image) {
  if (image.width() <= 0 || image.height() <= 0)
    throw Error("encode_png: cannot encode an empty image (" + std::to_string(image.width()) + "x" +
                std::to_string(image.height()) + ")");
  struct Sink {
    std::vector<std::uint8_t> bytes;
    bool failed = false;
  } sink;
  // stb calls back from C code: an exception must not cross it, so a failed append is recorded.
  auto append = [](void* context, void* data, int size) {
    auto* out = static_cast<Sink*>(context);
    if (out->failed || size <= 0) return;
    try {
      const auto* p = static_cast<const std::uint8_t*>(data);
      out->bytes.insert(out->bytes.end(), p, p + size);
    } catch (...) {
      out->failed = true;
    }
  };
  const int ok =
      stbi_write_png_to_func(append, &sink, image.width(), image.height(), 3, image.pixels().data(), image.width() * 3);
  if (ok == 0 || sink.failed || sink.bytes.empty())
    throw Error("encode_png: PNG encoding of a " + std::to_string(image.width()) + "x" +
                std::to_string(image.height()) + " image failed");
  return std::move(sink.bytes);
}

void write_png(const Image& image, const std::string& path) {
  std::vector<std::uint8_t> bytes;
  try {
    bytes = encode_png(image);
  } catch (const Error& e) {
    throw Error("write_png: '" + path + "': " + e.what());
  }
  try {
    write_file_atomically(path, std::span<const std::uint8_t>(bytes));
  } catch (const Error&) {
    throw;  // already names the path
  } catch (const std::exception& e) {
    throw Error("write_png: cannot write '" + path + "': " + e.what());
  }
}

// =============================================================================================
// Grid heatmap

namespace {

constexpr int heatmap_margin = 8;
constexpr int bar_gap = 12;
constexpr int bar_thickness = 14;
constexpr int bar_label_gap = 4;
/// Grids are drawn at most this many pixels per side unless that would need cells under 1 px.
constexpr int heatmap_max_grid_side = 8192;

int title_scale_for(int cell_pixels) noexcept { return cell_pixels >= 16 ? 2 : 1; }

struct CellGrid {
  int rows = 0;
  int cols = 0;
  std::size_t count() const noexcept { return static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols); }
  bool contains(Cell c) const noexcept { return c.row >= 0 && c.col >= 0 && c.row < rows && c.col < cols; }
  std::size_t index(Cell c) const noexcept {
    return static_cast<std::size_t>(c.row) * static_cast<std::size_t>(cols) + static_cast<std::size_t>(c.col);
  }
};

CellGrid grid_of(const GridHeatmap& spec) {
  const CellGrid g{std::max(spec.rows, 0), std::max(spec.cols, 0)};
  if (g.rows > Image::max_side / 2 || g.cols > Image::max_side / 2)
    throw Error("render_grid_heatmap: grid " + std::to_string(spec.rows) + "x" + std::to_string(spec.cols) +
                " is too large to draw (at most " + std::to_string(Image::max_side / 2) + " cells per side)");
  return g;
}

bool is_wall(const GridHeatmap& spec, std::size_t i) noexcept { return i < spec.wall.size() && spec.wall[i]; }

double value_at(const GridHeatmap& spec, std::size_t i) noexcept {
  return i < spec.value.size() ? spec.value[i] : std::numeric_limits<double>::quiet_NaN();
}

/// [lo, hi] = [min(0, min v), max(0, max v)] over finite values of non-wall cells.
Range heatmap_range(const GridHeatmap& spec, const CellGrid& g) {
  Range r;
  for (std::size_t i = 0; i < g.count(); ++i)
    if (!is_wall(spec, i)) r.add(value_at(spec, i));
  if (r.empty()) return r;
  return {std::min(r.lo, 0.0), std::max(r.hi, 0.0)};
}

/// The position on the colour map of `v`; halves avoid overflow when hi - lo exceeds DBL_MAX.
double normalised(double v, const Range& r) noexcept {
  const double span = r.hi / 2.0 - r.lo / 2.0;
  if (!(span > 0.0)) return 0.0;
  return clamp01((v / 2.0 - r.lo / 2.0) / span);
}

}  // namespace

HeatmapLayout heatmap_layout(const GridHeatmap& spec) {
  const CellGrid g = grid_of(spec);
  HeatmapLayout l;
  int cp = std::clamp(spec.cell_pixels, 1, 256);
  const int longest = std::max(g.rows, g.cols);
  if (longest > 0 && static_cast<long long>(longest) * cp > heatmap_max_grid_side)
    cp = std::max(1, heatmap_max_grid_side / longest);
  l.cell_pixels = cp;
  const int grid_w = g.cols * cp;
  const int grid_h = g.rows * cp;

  const Range range = heatmap_range(spec, g);
  l.colorbar = spec.colorbar && !range.empty();
  int content_w = grid_w;
  int content_h = grid_h;
  int label_w = 0;
  if (l.colorbar) {
    label_w = std::max(Image::text_width(format_short(range.lo)), Image::text_width(format_short(range.hi)));
    l.bar_width = bar_thickness;
    l.bar_height = std::max(grid_h, 2 * Image::text_height() + 8);
    content_w = grid_w + bar_gap + bar_thickness + bar_label_gap + label_w;
    content_h = std::max(grid_h, l.bar_height);
  }
  const int ts = title_scale_for(cp);
  const int title_w = Image::text_width(spec.title, ts);
  const int title_h = spec.title.empty() ? 0 : Image::text_height(ts) + heatmap_margin;
  const int inner_w = std::max(content_w, title_w);
  l.width = 2 * heatmap_margin + inner_w;
  l.height = 2 * heatmap_margin + title_h + content_h;
  l.grid_x = heatmap_margin + (inner_w - content_w) / 2;
  l.grid_y = heatmap_margin + title_h;
  l.bar_x = l.grid_x + grid_w + bar_gap;
  l.bar_y = l.grid_y;
  return l;
}

Image render_grid_heatmap(const GridHeatmap& spec) {
  const CellGrid g = grid_of(spec);
  const HeatmapLayout l = heatmap_layout(spec);
  const HeatmapStyle& style = spec.style;
  const int cp = l.cell_pixels;
  Image img(l.width, l.height, white);
  const Range range = heatmap_range(spec, g);

  auto cell_x = [&](int col) { return l.grid_x + col * cp; };
  auto cell_y = [&](int row) { return l.grid_y + row * cp; };
  auto centre_x = [&](int col) { return cell_x(col) + cp / 2.0; };
  auto centre_y = [&](int row) { return cell_y(row) + cp / 2.0; };

  // Cell colours: the paper's Figures 3/5 colour a state by its count relative to the maximum.
  std::vector<Rgb> fill(g.count(), white);
  for (int r = 0; r < g.rows; ++r)
    for (int c = 0; c < g.cols; ++c) {
      const std::size_t i = g.index({r, c});
      const double v = value_at(spec, i);
      Rgb color = white;
      if (is_wall(spec, i))
        color = style.wall;
      else if (!std::isnan(v))
        color = sequential_color(normalised(v, range));
      fill[i] = color;
    }
  if (spec.goal && g.contains(*spec.goal) && !is_wall(spec, g.index(*spec.goal)))
    fill[g.index(*spec.goal)] = style.goal;
  for (const Cell& h : spec.highlight)
    if (g.contains(h) && !is_wall(spec, g.index(h)))
      fill[g.index(h)] = mix(fill[g.index(h)], style.highlight, clamp01(style.highlight_alpha));
  for (int r = 0; r < g.rows; ++r)
    for (int c = 0; c < g.cols; ++c) img.fill_rect(cell_x(c), cell_y(r), cp, cp, fill[g.index({r, c})]);

  // Policy arrows, in a colour that stands out from the cell beneath. Cells showing "S", "G" or
  // a subgoal dot keep those marks instead.
  std::vector<bool> marked(g.count(), false);
  if (spec.start && g.contains(*spec.start)) marked[g.index(*spec.start)] = true;
  if (spec.goal && g.contains(*spec.goal)) marked[g.index(*spec.goal)] = true;
  for (const Cell& c : spec.subgoals)
    if (g.contains(c)) marked[g.index(c)] = true;
  if (cp >= 6) {
    const int thickness = std::max(1, cp / 12);
    const double reach = cp * 0.34;
    for (int r = 0; r < g.rows; ++r)
      for (int c = 0; c < g.cols; ++c) {
        const std::size_t i = g.index({r, c});
        if (i >= spec.arrows.size() || is_wall(spec, i) || marked[i]) continue;
        const int a = spec.arrows[i];
        const Rgb ink = contrasting(fill[i]);
        const double x = centre_x(c);
        const double y = centre_y(r);
        static constexpr int ax[] = {0, 0, -1, 1};
        static constexpr int ay[] = {-1, 1, 0, 0};
        if (a >= 0 && a <= 3)
          img.draw_arrow(x - ax[a] * reach, y - ay[a] * reach, x + ax[a] * reach, y + ay[a] * reach, ink, thickness);
        else if (a == 4)
          img.fill_circle(x, y, std::max(1.0, cp * 0.1), ink);
      }
  }

  // "S" and "G", centred on the capital height (7 font units).
  const int letter_scale = std::clamp(cp / 12, 1, 3);
  auto letter = [&](Cell at, const char* text) {
    if (!g.contains(at) || cp < 6) return;
    const Rgb ink = contrasting(fill[g.index(at)]);
    const int w = Image::text_width(text, letter_scale);
    img.draw_text(static_cast<int>(std::lround(centre_x(at.col) - w / 2.0)),
                  static_cast<int>(std::lround(centre_y(at.row) - 3.5 * letter_scale)), text, ink, letter_scale);
  };
  if (spec.start) letter(*spec.start, "S");
  if (spec.goal) letter(*spec.goal, "G");

  // Ground-truth bottlenecks: a thick outline inside the cell, drawn after every fill so
  // neighbouring outlines are not painted over.
  const int outline = cp >= 6 ? std::max(2, cp / 8) : 1;
  for (const Cell& c : spec.ground_truth)
    if (g.contains(c)) img.draw_rect(cell_x(c.col), cell_y(c.row), cp, cp, style.ground_truth, outline);

  // Detected subgoals: a filled dot with a dark rim, on top of everything else in the cell.
  for (const Cell& c : spec.subgoals) {
    if (!g.contains(c)) continue;
    const double radius = cp >= 6 ? cp * 0.3 : cp / 2.0;
    const double rim = cp >= 6 ? std::max(2.0, cp / 12.0) : 0.0;
    if (rim > 0.0) img.fill_circle(centre_x(c.col), centre_y(c.row), radius, style.subgoal_border);
    img.fill_circle(centre_x(c.col), centre_y(c.row), radius - rim, style.subgoal);
  }

  if (g.rows > 0 && g.cols > 0)
    img.draw_rect(l.grid_x - 1, l.grid_y - 1, g.cols * cp + 2, g.rows * cp + 2, frame_color);

  if (!spec.title.empty()) {
    const int ts = title_scale_for(cp);
    const int w = Image::text_width(spec.title, ts);
    const int grid_centre = l.grid_x + g.cols * cp / 2;
    const int x =
        std::clamp(grid_centre - w / 2, heatmap_margin, std::max(heatmap_margin, l.width - heatmap_margin - w));
    img.draw_text(x, heatmap_margin, spec.title, text_color, ts);
  }

  if (l.colorbar) {
    // Top is hi, bottom is lo; one colour per pixel row.
    for (int y = 0; y < l.bar_height; ++y) {
      const double t = l.bar_height > 1 ? 1.0 - y / static_cast<double>(l.bar_height - 1) : 1.0;
      img.fill_rect(l.bar_x, l.bar_y + y, l.bar_width, 1, sequential_color(t));
    }
    img.draw_rect(l.bar_x - 1, l.bar_y - 1, l.bar_width + 2, l.bar_height + 2, frame_color);
    const int label_x = l.bar_x + l.bar_width + bar_label_gap;
    img.draw_text(label_x, l.bar_y, format_short(range.hi), text_color);
    img.draw_text(label_x, l.bar_y + l.bar_height - 7, format_short(range.lo), text_color);
  }
  return img;
}

// =============================================================================================
// Figure grid

namespace {

constexpr int compose_margin = 10;
constexpr int compose_gap = 10;
constexpr int compose_label_scale = 2;
constexpr int compose_title_scale = 2;

int checked_side(long long v, const char* what) {
  if (v > Image::max_side)
    throw Error(std::string("compose_grid: the figure's ") + what + " (" + std::to_string(v) + " px) exceeds " +
                std::to_string(Image::max_side) + " px");
  return static_cast<int>(std::max(v, 0LL));
}

}  // namespace

Image compose_grid(const std::vector<std::vector<Image>>& panels, const std::vector<std::string>& row_labels,
                   const std::vector<std::string>& column_labels, const std::string& title) {
  const std::size_t rows = panels.size();
  std::size_t cols = 0;
  int cell_w = 0;
  int cell_h = 0;
  for (const auto& row : panels) {
    cols = std::max(cols, row.size());
    for (const Image& p : row) {
      cell_w = std::max(cell_w, p.width());
      cell_h = std::max(cell_h, p.height());
    }
  }
  const int ls = compose_label_scale;
  int row_label_w = 0;
  for (std::size_t r = 0; r < std::min(rows, row_labels.size()); ++r)
    row_label_w = std::max(row_label_w, Image::text_width(row_labels[r], ls));
  if (row_label_w > 0) row_label_w += compose_gap;
  bool any_column_label = false;
  for (std::size_t c = 0; c < std::min(cols, column_labels.size()); ++c)
    any_column_label = any_column_label || !column_labels[c].empty();
  const int column_label_h = any_column_label ? Image::text_height(ls) + compose_gap / 2 : 0;
  const int title_h = title.empty() ? 0 : Image::text_height(compose_title_scale) + compose_gap;

  const long long n_cols = static_cast<long long>(cols);
  const long long n_rows = static_cast<long long>(rows);
  const long long grid_w = n_cols > 0 ? n_cols * cell_w + (n_cols - 1) * compose_gap : 0;
  const long long grid_h = n_rows > 0 ? n_rows * cell_h + (n_rows - 1) * compose_gap : 0;
  const long long title_w = Image::text_width(title, compose_title_scale);
  const long long inner_w = std::max(row_label_w + grid_w, title_w);
  const int width = checked_side(2LL * compose_margin + inner_w, "width");
  const int height = checked_side(2LL * compose_margin + title_h + column_label_h + grid_h, "height");
  Image img(width, height, white);

  const int grid_x = compose_margin + row_label_w;
  const int grid_y = compose_margin + title_h + column_label_h;
  if (!title.empty()) {
    const int centre = static_cast<int>(grid_x + grid_w / 2);
    const int w = static_cast<int>(title_w);
    draw_bold_text(img,
                   std::clamp(centre - w / 2, compose_margin, std::max(compose_margin, width - compose_margin - w)),
                   compose_margin, title, text_color, compose_title_scale);
  }
  for (std::size_t c = 0; c < std::min(cols, column_labels.size()); ++c) {
    const int left = grid_x + static_cast<int>(c) * (cell_w + compose_gap);
    const int w = Image::text_width(column_labels[c], ls);
    img.draw_text(left + (cell_w - w) / 2, compose_margin + title_h, column_labels[c], text_color, ls);
  }
  for (std::size_t r = 0; r < rows; ++r) {
    const int top = grid_y + static_cast<int>(r) * (cell_h + compose_gap);
    if (r < row_labels.size()) {
      const int w = Image::text_width(row_labels[r], ls);
      img.draw_text(grid_x - compose_gap - w, top + (cell_h - 7 * ls) / 2, row_labels[r], text_color, ls);
    }
    for (std::size_t c = 0; c < panels[r].size(); ++c) {
      const Image& p = panels[r][c];
      const int left = grid_x + static_cast<int>(c) * (cell_w + compose_gap);
      img.blit(p, left + (cell_w - p.width()) / 2, top + (cell_h - p.height()) / 2);
    }
  }
  return img;
}

// =============================================================================================
// Line plot

namespace {

constexpr int plot_margin = 10;
constexpr int tick_length = 4;
constexpr double band_alpha = 0.2;

/// A point of a series in axis units (y already log10 on a log axis); NaN marks a gap.
struct Point {
  double x;
  double y;
};

double axis_y(double v, bool log_y) noexcept {
  if (!finite(v)) return std::numeric_limits<double>::quiet_NaN();
  if (log_y) return v > 0.0 ? std::log10(v) : std::numeric_limits<double>::quiet_NaN();
  return std::clamp(v, -axis_limit, axis_limit);
}

double axis_x(const Series& s, std::size_t i) noexcept {
  const double v = s.x.empty() ? static_cast<double>(i) : s.x[i];
  return finite(v) ? std::clamp(v, -axis_limit, axis_limit) : std::numeric_limits<double>::quiet_NaN();
}

std::size_t point_count(const Series& s) noexcept {
  return s.x.empty() ? s.y.size() : std::min(s.x.size(), s.y.size());
}

bool has_band(const Series& s) noexcept {
  return !s.lo.empty() && s.lo.size() == s.y.size() && s.hi.size() == s.y.size();
}

}  // namespace

Image render_line_plot(const LinePlot& spec) {
  const int width = std::clamp(spec.width, 1, Image::max_side);
  const int height = std::clamp(spec.height, 1, Image::max_side);
  const int s = std::clamp(spec.text_scale, 1, 8);
  const int ts = s + 1;
  Image img(width, height, white);

  // Data in axis units.
  std::vector<std::vector<Point>> lines(spec.series.size());
  std::vector<std::vector<Point>> lows(spec.series.size());
  std::vector<std::vector<Point>> highs(spec.series.size());
  Range xr;
  Range yr;
  for (std::size_t k = 0; k < spec.series.size(); ++k) {
    const Series& series = spec.series[k];
    const std::size_t n = point_count(series);
    const bool band = has_band(series);
    for (std::size_t i = 0; i < n; ++i) {
      const double x = axis_x(series, i);
      const double y = axis_y(series.y[i], spec.log_y);
      lines[k].push_back({x, y});
      if (finite(x) && finite(y)) {
        xr.add(x);
        yr.add(y);
      }
      if (band) {
        const double lo = axis_y(series.lo[i], spec.log_y);
        const double hi = axis_y(series.hi[i], spec.log_y);
        lows[k].push_back({x, lo});
        highs[k].push_back({x, hi});
        if (finite(x) && finite(lo) && finite(hi)) {
          xr.add(x);
          yr.add(lo);
          yr.add(hi);
        }
      }
    }
  }
  const Range x_axis = padded(xr, false);
  const Range y_axis = padded(yr, spec.log_y);
  const Ticks x_ticks = nice_ticks(x_axis.lo, x_axis.hi);
  const Ticks y_ticks = spec.log_y ? log_ticks(y_axis.lo, y_axis.hi) : nice_ticks(y_axis.lo, y_axis.hi);

  // Layout, outside in: margins, title, y label, tick labels, then the plot area.
  const int th = Image::text_height(s);
  int y_tick_w = 0;
  for (const std::string& label : y_ticks.labels) y_tick_w = std::max(y_tick_w, Image::text_width(label, s));
  const int last_x_label_w = x_ticks.labels.empty() ? 0 : Image::text_width(x_ticks.labels.back(), s);
  const int title_h = spec.title.empty() ? 0 : Image::text_height(ts) + 8;
  const int y_label_w = spec.y_label.empty() ? 0 : th + 8;
  const int left = plot_margin + y_label_w + y_tick_w + tick_length + 4;
  const int right = plot_margin + last_x_label_w / 2;
  const int top = plot_margin + title_h + th / 2;
  const int bottom = plot_margin + tick_length + 4 + th + (spec.x_label.empty() ? 0 : th + 8);
  const int pw = std::max(1, width - left - right);
  const int ph = std::max(1, height - top - bottom);

  auto px = [&](double x) { return (x - x_axis.lo) / (x_axis.hi - x_axis.lo) * pw; };
  auto py = [&](double y) { return (1.0 - (y - y_axis.lo) / (y_axis.hi - y_axis.lo)) * ph; };

  // The plot area is drawn on its own image, which clips lines and bands to it for free.
  Image area(pw, ph, white);
  for (double t : x_ticks.at) area.fill_rect(clamp_floor(px(t), -1, pw), 0, 1, ph, grid_line_color);
  for (double t : y_ticks.at) area.fill_rect(0, clamp_floor(py(t), -1, ph), pw, 1, grid_line_color);

  // Bands, column by column: each pixel column whose centre lies in a segment's x-range gets
  // the vertical span between the interpolated lo and hi, so adjacent segments never overlap.
  for (std::size_t k = 0; k < spec.series.size(); ++k) {
    const Rgb color = series_color(static_cast<int>(k));
    for (std::size_t i = 0; i + 1 < lows[k].size(); ++i) {
      const Point a_lo = lows[k][i], b_lo = lows[k][i + 1];
      const Point a_hi = highs[k][i], b_hi = highs[k][i + 1];
      if (!(finite(a_lo.x) && finite(b_lo.x) && finite(a_lo.y) && finite(b_lo.y) && finite(a_hi.y) && finite(b_hi.y)))
        continue;
      double x0 = px(a_lo.x);
      double x1 = px(b_lo.x);
      double lo0 = py(a_lo.y), lo1 = py(b_lo.y), hi0 = py(a_hi.y), hi1 = py(b_hi.y);
      if (x1 < x0) {
        std::swap(x0, x1);
        std::swap(lo0, lo1);
        std::swap(hi0, hi1);
      }
      if (!(x1 > x0)) continue;
      const int c0 = clamp_ceil(x0 - 0.5, 0, pw);
      const int c1 = clamp_ceil(x1 - 0.5, 0, pw);
      for (int c = c0; c < c1; ++c) {
        const double f = (c + 0.5 - x0) / (x1 - x0);
        const double ya = lo0 + (lo1 - lo0) * f;
        const double yb = hi0 + (hi1 - hi0) * f;
        const int r0 = clamp_ceil(std::min(ya, yb) - 0.5, 0, ph);
        const int r1 = clamp_floor(std::max(ya, yb) - 0.5, -1, ph - 1);
        for (int r = r0; r <= r1; ++r) area.blend(c, r, color, band_alpha);
      }
    }
  }
  // Lines break at skipped points; a point with no drawable neighbour becomes a dot.
  const int line_thickness = s + 1;
  for (std::size_t k = 0; k < spec.series.size(); ++k) {
    std::vector<double> xs;
    std::vector<double> ys;
    for (const Point& p : lines[k]) {
      xs.push_back(px(p.x));
      ys.push_back(py(p.y));
    }
    area.draw_polyline(xs, ys, series_color(static_cast<int>(k)), line_thickness);
  }
  img.blit(area, left, top);
  img.draw_rect(left - 1, top - 1, pw + 2, ph + 2, frame_color);

  // Ticks and their labels.
  for (std::size_t i = 0; i < x_ticks.at.size(); ++i) {
    const int x = left + clamp_floor(px(x_ticks.at[i]), -1, pw);
    img.fill_rect(x, top + ph + 1, 1, tick_length, frame_color);
    const int w = Image::text_width(x_ticks.labels[i], s);
    img.draw_text(x - w / 2, top + ph + 1 + tick_length + 3, x_ticks.labels[i], text_color, s);
  }
  for (std::size_t i = 0; i < y_ticks.at.size(); ++i) {
    const int y = top + clamp_floor(py(y_ticks.at[i]), -1, ph);
    img.fill_rect(left - 1 - tick_length, y, tick_length, 1, frame_color);
    const int w = Image::text_width(y_ticks.labels[i], s);
    img.draw_text(left - 1 - tick_length - 3 - w, y - (7 * s) / 2, y_ticks.labels[i], text_color, s);
  }

  if (!spec.title.empty()) {
    const int w = Image::text_width(spec.title, ts);
    draw_bold_text(img, std::clamp(left + (pw - w) / 2, plot_margin, std::max(plot_margin, width - plot_margin - w)),
                   plot_margin, spec.title, text_color, ts);
  }
  if (!spec.x_label.empty()) {
    const int w = Image::text_width(spec.x_label, s);
    img.draw_text(left + (pw - w) / 2, height - plot_margin - th, spec.x_label, text_color, s);
  }
  if (!spec.y_label.empty()) {
    const int h = Image::text_width(spec.y_label, s);
    img.draw_text_vertical(plot_margin, top + (ph - h) / 2, spec.y_label, text_color, s);
  }

  // Legend: in whichever corner of the plot area covers the fewest data points.
  std::vector<std::size_t> entries;
  int label_w = 0;
  for (std::size_t k = 0; k < spec.series.size(); ++k)
    if (!spec.series[k].label.empty()) {
      entries.push_back(k);
      label_w = std::max(label_w, Image::text_width(spec.series[k].label, s));
    }
  if (!entries.empty()) {
    const int pad = 6 * s;
    const int sample = 18 * s;
    const int pitch = th + 5 * s;
    const int box_w = pad + sample + pad + label_w + pad;
    const int box_h = pad + static_cast<int>(entries.size()) * pitch - 5 * s + pad;
    const int inset = 8;
    const std::array<std::array<int, 2>, 4> corners{{{pw - inset - box_w, inset},
                                                     {inset, inset},
                                                     {pw - inset - box_w, ph - inset - box_h},
                                                     {inset, ph - inset - box_h}}};
    std::size_t best = 0;
    std::size_t best_hits = std::numeric_limits<std::size_t>::max();
    for (std::size_t c = 0; c < corners.size(); ++c) {
      std::size_t hits = 0;
      for (const auto& pts : lines)
        for (const Point& p : pts) {
          if (!(finite(p.x) && finite(p.y))) continue;
          const double x = px(p.x), y = py(p.y);
          if (x >= corners[c][0] && x <= corners[c][0] + box_w && y >= corners[c][1] && y <= corners[c][1] + box_h)
            ++hits;
        }
      if (hits < best_hits) {
        best_hits = hits;
        best = c;
      }
    }
    const int bx = left + corners[best][0];
    const int by = top + corners[best][1];
    img.fill_rect(bx, by, box_w, box_h, white);
    img.draw_rect(bx, by, box_w, box_h, Rgb{200, 200, 200});
    for (std::size_t e = 0; e < entries.size(); ++e) {
      const int y = by + pad + static_cast<int>(e) * pitch;
      const Rgb color = series_color(static_cast<int>(entries[e]));
      const double mid = y + 3.5 * s;
      img.draw_line(bx + pad, mid, bx + pad + sample, mid, color, line_thickness);
      img.draw_text(bx + pad + sample + pad, y, spec.series[entries[e]].label, text_color, s);
    }
  }
  return img;
}

}  // namespace subgoal::plot
