// Figure output through Cairo (PNG image surface, SVG and PDF vector surfaces), the palettes and
// the canvas helpers every figure kind uses.
#include "subgoal/figures/figure.hpp"

#include <cairo-pdf.h>
#include <cairo-svg.h>
#include <cairo.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <map>
#include <numbers>
#include <stdexcept>

#include <fmt/format.h>

#include "canvas.hpp"
#include "subgoal/error.hpp"
#include "subgoal/io.hpp"

namespace subgoal::figures {

namespace {

// matplotlib's viridis at t = k/9, k = 0..9.
constexpr std::array<Rgb, 10> viridis = {{{0x44, 0x01, 0x54},
                                          {0x48, 0x28, 0x78},
                                          {0x3e, 0x49, 0x89},
                                          {0x31, 0x68, 0x8e},
                                          {0x26, 0x82, 0x8e},
                                          {0x1f, 0x9e, 0x89},
                                          {0x35, 0xb7, 0x79},
                                          {0x6e, 0xce, 0x58},
                                          {0xb5, 0xde, 0x2b},
                                          {0xfd, 0xe7, 0x25}}};

// Okabe & Ito (2008), "Color Universal Design", without yellow.
constexpr std::array<Rgb, 7> okabe_ito = {{{0x00, 0x72, 0xb2},
                                           {0xd5, 0x5e, 0x00},
                                           {0x00, 0x9e, 0x73},
                                           {0xcc, 0x79, 0xa7},
                                           {0xe6, 0x9f, 0x00},
                                           {0x56, 0xb4, 0xe9},
                                           {0x00, 0x00, 0x00}}};

constexpr double max_png_side = 32000.0;

cairo_status_t append_to_string(void* closure, const unsigned char* data, unsigned int length) {
  static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), length);
  return CAIRO_STATUS_SUCCESS;
}

double side(double v) { return std::isfinite(v) ? std::clamp(v, 1.0, 1.0e6) : 1.0; }

void paint(const Figure& f, cairo_surface_t* surface, double scale) {
  cairo_t* cr = cairo_create(surface);
  cairo_scale(cr, scale, scale);
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  if (f.draw) {
    Canvas canvas(cr);
    f.draw(canvas);
  }
  cairo_destroy(cr);
}

double png_scale(const Figure& f) {
  const double longest = std::max(side(f.width), side(f.height));
  return std::min(png_pixels_per_point, max_png_side / longest);
}

cairo_surface_t* image_surface(const Figure& f, double scale) {
  const int w = std::max(1, static_cast<int>(std::ceil(side(f.width) * scale)));
  const int h = std::max(1, static_cast<int>(std::ceil(side(f.height) * scale)));
  return cairo_image_surface_create(CAIRO_FORMAT_RGB24, w, h);
}

// Cairo names the top-level group of an SVG "surfaceN" with a process-wide counter; renumber such
// ids by first appearance so that the bytes depend on the figure only.
std::string renumber_surfaces(const std::string& svg) {
  std::map<std::string, int> ids;
  std::string out;
  out.reserve(svg.size());
  std::size_t i = 0;
  const std::string key = "surface";
  while (i < svg.size()) {
    const std::size_t k = svg.find(key, i);
    if (k == std::string::npos) {
      out.append(svg, i, std::string::npos);
      break;
    }
    std::size_t e = k + key.size();
    while (e < svg.size() && std::isdigit(static_cast<unsigned char>(svg[e]))) ++e;
    out.append(svg, i, k - i);
    if (e == k + key.size()) {
      out += key;
    } else {
      const std::string number = svg.substr(k + key.size(), e - k - key.size());
      const auto [it, added] = ids.try_emplace(number, static_cast<int>(ids.size()) + 1);
      out += key + std::to_string(it->second);
    }
    i = e;
  }
  return out;
}

}  // namespace

std::string xml_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

Rgb sequential_color(double t) {
  if (std::isnan(t)) return white;
  t = std::clamp(t, 0.0, 1.0) * 9.0;
  const int k = std::min(8, static_cast<int>(t));
  const double u = t - k;
  const auto mix = [u](std::uint8_t a, std::uint8_t b) {
    return static_cast<std::uint8_t>(std::lround(a + u * (static_cast<double>(b) - a)));
  };
  const Rgb a = viridis[static_cast<std::size_t>(k)], b = viridis[static_cast<std::size_t>(k + 1)];
  return {mix(a.r, b.r), mix(a.g, b.g), mix(a.b, b.b)};
}

std::span<const Rgb> sequential_stops() { return viridis; }

SeriesStyle series_style(int index) {
  const int i = ((index % distinct_series_styles) + distinct_series_styles) % distinct_series_styles;
  return {okabe_ito[static_cast<std::size_t>(i % 7)], i / 7};
}

std::string_view format_extension(Format format) {
  switch (format) {
    case Format::png:
      return "png";
    case Format::svg:
      return "svg";
    case Format::pdf:
      return "pdf";
  }
  return "png";
}

std::vector<Format> parse_formats(std::string_view list, const std::string& parameter) {
  std::vector<Format> out;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = list.find(',', start);
    const std::string_view item = list.substr(start, comma == std::string_view::npos ? list.npos : comma - start);
    Format f;
    if (item == "png")
      f = Format::png;
    else if (item == "svg")
      f = Format::svg;
    else if (item == "pdf")
      f = Format::pdf;
    else
      throw ConfigError(parameter, fmt::format("'{}' is not a figure format (allowed: a comma-separated list of png, "
                                               "svg, pdf)",
                                               item));
    if (std::find(out.begin(), out.end(), f) == out.end()) out.push_back(f);
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return out;
}

std::string render(const Figure& f, Format format) {
  std::string bytes;
  if (format == Format::png) {
    cairo_surface_t* s = image_surface(f, png_scale(f));
    paint(f, s, png_scale(f));
    cairo_surface_write_to_png_stream(s, append_to_string, &bytes);
    cairo_surface_destroy(s);
    return bytes;
  }
  if (format == Format::svg) {
    cairo_surface_t* s = cairo_svg_surface_create_for_stream(append_to_string, &bytes, side(f.width), side(f.height));
    cairo_svg_surface_restrict_to_version(s, CAIRO_SVG_VERSION_1_1);
    paint(f, s, 1.0);
    cairo_surface_finish(s);
    cairo_surface_destroy(s);
    // An accessible title and description naming what the figure shows.
    const std::size_t open = bytes.find("<svg");
    const std::size_t end = open == std::string::npos ? open : bytes.find('>', open);
    if (end != std::string::npos) {
      std::string meta = "\n<title>" + xml_escape(f.title) + "</title>\n<desc>";
      for (std::size_t i = 0; i < f.names.size(); ++i) meta += (i ? "; " : "") + xml_escape(f.names[i]);
      meta += "</desc>";
      bytes.insert(end + 1, meta);
    }
    return renumber_surfaces(bytes);
  }
  cairo_surface_t* s = cairo_pdf_surface_create_for_stream(append_to_string, &bytes, side(f.width), side(f.height));
  cairo_pdf_surface_set_metadata(s, CAIRO_PDF_METADATA_CREATE_DATE, "2000-01-01T00:00:00Z");
  cairo_pdf_surface_set_metadata(s, CAIRO_PDF_METADATA_TITLE, f.title.c_str());
  cairo_pdf_surface_set_metadata(s, CAIRO_PDF_METADATA_CREATOR, "subgoal");
  paint(f, s, 1.0);
  cairo_surface_finish(s);
  cairo_surface_destroy(s);
  return bytes;
}

void write_figure(const Figure& figure, const std::string& path_stem, std::span<const Format> formats) {
  for (Format format : formats)
    write_file_atomically(fmt::format("{}.{}", path_stem, format_extension(format)), render(figure, format));
}

Rgb Raster::at(int x, int y) const {
  if (x < 0 || y < 0 || x >= width || y >= height) throw std::out_of_range("Raster::at: pixel outside the raster");
  const auto k = static_cast<std::size_t>(y * width + x) * 3;
  return {rgb[k], rgb[k + 1], rgb[k + 2]};
}

namespace {
Raster from_surface(cairo_surface_t* s) {
  cairo_surface_flush(s);
  Raster r;
  r.width = cairo_image_surface_get_width(s);
  r.height = cairo_image_surface_get_height(s);
  const int stride = cairo_image_surface_get_stride(s);
  const unsigned char* data = cairo_image_surface_get_data(s);
  r.rgb.resize(static_cast<std::size_t>(r.width * r.height) * 3);
  for (int y = 0; y < r.height; ++y)
    for (int x = 0; x < r.width; ++x) {
      std::uint32_t px;
      std::memcpy(&px, data + y * stride + 4 * x, 4);  // native-endian 0xAARRGGBB / 0x00RRGGBB
      const auto k = static_cast<std::size_t>(y * r.width + x) * 3;
      r.rgb[k] = static_cast<std::uint8_t>(px >> 16);
      r.rgb[k + 1] = static_cast<std::uint8_t>(px >> 8);
      r.rgb[k + 2] = static_cast<std::uint8_t>(px);
    }
  return r;
}

struct ReadState {
  std::string_view data;
  std::size_t at = 0;
};
cairo_status_t read_from_view(void* closure, unsigned char* out, unsigned int length) {
  auto* state = static_cast<ReadState*>(closure);
  if (state->data.size() - state->at < length) return CAIRO_STATUS_READ_ERROR;
  std::memcpy(out, state->data.data() + state->at, length);
  state->at += length;
  return CAIRO_STATUS_SUCCESS;
}
}  // namespace

Raster rasterize(const Figure& figure, double pixels_per_point) {
  const double scale = std::isfinite(pixels_per_point) && pixels_per_point > 0 ? pixels_per_point : 1.0;
  cairo_surface_t* s = image_surface(figure, scale);
  paint(figure, s, scale);
  Raster r = from_surface(s);
  cairo_surface_destroy(s);
  return r;
}

Raster decode_png(std::string_view png) {
  ReadState state{png, 0};
  cairo_surface_t* s = cairo_image_surface_create_from_png_stream(read_from_view, &state);
  if (cairo_surface_status(s) != CAIRO_STATUS_SUCCESS) {
    cairo_surface_destroy(s);
    throw Error("decode_png: the bytes are not a readable PNG");
  }
  Raster r = from_surface(s);
  cairo_surface_destroy(s);
  return r;
}

// ---------------------------------------------------------------------------------------------
// Canvas

Canvas::Canvas(cairo_t* cr) : cr_(cr) {
  // Unhinted outlines and metrics: text is laid out the same in every format and at every scale.
  cairo_font_options_t* options = cairo_font_options_create();
  cairo_font_options_set_hint_style(options, CAIRO_HINT_STYLE_NONE);
  cairo_font_options_set_hint_metrics(options, CAIRO_HINT_METRICS_OFF);
  cairo_font_options_set_antialias(options, CAIRO_ANTIALIAS_GRAY);
  cairo_set_font_options(cr_, options);
  cairo_font_options_destroy(options);
  cairo_set_line_join(cr_, CAIRO_LINE_JOIN_ROUND);
  cairo_set_line_cap(cr_, CAIRO_LINE_CAP_BUTT);
  font(9.0);
}

void Canvas::color(Rgb c, double alpha) { cairo_set_source_rgba(cr_, c.r / 255.0, c.g / 255.0, c.b / 255.0, alpha); }

void Canvas::line_width(double w) { cairo_set_line_width(cr_, w); }

void Canvas::dash(int pattern) {
  const double w = std::max(0.5, cairo_get_line_width(cr_));
  switch (pattern) {
    case 1: {
      const double d[] = {5 * w, 2.5 * w};
      cairo_set_dash(cr_, d, 2, 0);
      break;
    }
    case 2: {
      const double d[] = {1.2 * w, 1.8 * w};
      cairo_set_dash(cr_, d, 2, 0);
      break;
    }
    case 3: {
      const double d[] = {5 * w, 2 * w, 1.2 * w, 2 * w};
      cairo_set_dash(cr_, d, 4, 0);
      break;
    }
    default:
      cairo_set_dash(cr_, nullptr, 0, 0);
  }
}

void Canvas::fill_rect(double x, double y, double w, double h, Rgb c, double alpha) {
  color(c, alpha);
  cairo_rectangle(cr_, x, y, w, h);
  cairo_fill(cr_);
}

void Canvas::stroke_rect(double x, double y, double w, double h, Rgb c, double width) {
  color(c);
  line_width(width);
  dash(0);
  cairo_rectangle(cr_, x, y, w, h);
  cairo_stroke(cr_);
}

void Canvas::line(double x0, double y0, double x1, double y1, Rgb c, double width) {
  color(c);
  line_width(width);
  cairo_move_to(cr_, x0, y0);
  cairo_line_to(cr_, x1, y1);
  cairo_stroke(cr_);
}

void Canvas::circle(double cx, double cy, double r, Rgb fill, Rgb rim, double rim_width) {
  cairo_new_path(cr_);
  cairo_arc(cr_, cx, cy, r, 0, 2 * std::numbers::pi);
  color(fill);
  cairo_fill_preserve(cr_);
  color(rim);
  line_width(rim_width);
  dash(0);
  cairo_stroke(cr_);
}

void Canvas::font(double size, bool bold) {
  cairo_select_font_face(cr_, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL,
                         bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr_, size);
  size_ = size;
}

double Canvas::text_width(const std::string& text) {
  cairo_text_extents_t e;
  cairo_text_extents(cr_, text.c_str(), &e);
  return e.x_advance;
}

double Canvas::ascent() {
  cairo_font_extents_t e;
  cairo_font_extents(cr_, &e);
  return e.ascent;
}

double Canvas::descent() {
  cairo_font_extents_t e;
  cairo_font_extents(cr_, &e);
  return e.descent;
}

void Canvas::text(double x, double y, const std::string& text, HAlign h, VAlign v, double angle) {
  if (text.empty()) return;
  const double w = text_width(text);
  // Vertical anchors use DejaVu Sans' cap height (0.729 em): labels centre on their capitals.
  const double dx = h == HAlign::left ? 0.0 : (h == HAlign::center ? -w / 2 : -w);
  double dy = 0.0;
  switch (v) {
    case VAlign::top:
      dy = 0.729 * size_;
      break;
    case VAlign::middle:
      dy = 0.365 * size_;
      break;
    case VAlign::baseline:
      dy = 0.0;
      break;
    case VAlign::bottom:
      dy = -descent();
      break;
  }
  cairo_save(cr_);
  cairo_translate(cr_, x, y);
  cairo_rotate(cr_, angle);
  cairo_move_to(cr_, dx, dy);
  cairo_show_text(cr_, text.c_str());
  cairo_new_path(cr_);
  cairo_restore(cr_);
}

std::string Canvas::fit(const std::string& text, double max_width) {
  if (text_width(text) <= max_width) return text;
  std::string t = text;
  while (!t.empty() && text_width(t + "...") > max_width) {
    t.pop_back();
    while (!t.empty() && (static_cast<unsigned char>(t.back()) & 0xC0) == 0x80) t.pop_back();  // UTF-8 continuation
    if (!t.empty() && (static_cast<unsigned char>(t.back()) & 0x80)) t.pop_back();
  }
  return t + "...";
}

void Canvas::push(double x, double y, double clip_w, double clip_h) {
  cairo_save(cr_);
  cairo_translate(cr_, x, y);
  cairo_rectangle(cr_, 0, 0, clip_w, clip_h);
  cairo_clip(cr_);
}

void Canvas::pop() { cairo_restore(cr_); }

Scratch::Scratch()
    : surface_(cairo_image_surface_create(CAIRO_FORMAT_RGB24, 1, 1)),
      cr_(cairo_create(surface_)),
      canvas_(new Canvas(cr_)) {}

Scratch::~Scratch() {
  delete canvas_;
  cairo_destroy(cr_);
  cairo_surface_destroy(surface_);
}

double luminance(Rgb c) { return (0.2126 * c.r + 0.7152 * c.g + 0.0722 * c.b) / 255.0; }

// ---------------------------------------------------------------------------------------------
// Ticks

std::vector<double> linear_ticks(double lo, double hi, int target) {
  std::vector<double> ticks;
  if (!(hi > lo) || !std::isfinite(lo) || !std::isfinite(hi)) return ticks;
  const double raw = (hi - lo) / std::max(1, target);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag * 10;
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0})
    if (m * mag >= raw) {
      step = m * mag;
      break;
    }
  for (double k = std::ceil(lo / step - 1e-9); k * step <= hi + 1e-9 * step; k += 1) {
    const double v = k * step;
    ticks.push_back(std::abs(v) < 1e-12 * step ? 0.0 : v);
    if (ticks.size() > 50) break;
  }
  return ticks;
}

std::vector<double> log_ticks(double lo, double hi) {
  std::vector<double> ticks;
  if (!(hi > lo) || !(lo > 0) || !std::isfinite(hi)) return ticks;
  const int a = static_cast<int>(std::ceil(std::log10(lo) - 1e-9));
  const int b = static_cast<int>(std::floor(std::log10(hi) + 1e-9));
  const int every = std::max(1, (b - a + 1) / 7);
  if (b - a + 1 >= 3) {
    for (int k = a; k <= b; k += every) ticks.push_back(std::pow(10.0, k));
    return ticks;
  }
  const std::vector<double> multiples = b - a + 1 >= 2 ? std::vector<double>{1, 2, 5} : std::vector<double>{1, 2, 3, 5};
  for (int k = a - 1; k <= b; ++k)
    for (double m : multiples) {
      const double v = m * std::pow(10.0, k);
      if (v >= lo * (1 - 1e-9) && v <= hi * (1 + 1e-9)) ticks.push_back(v);
    }
  if (ticks.size() < 2) return linear_ticks(lo, hi, 4);
  return ticks;
}

std::string tick_text(double v) {
  if (v == 0) return "0";
  if (std::abs(v) >= 1e5 || std::abs(v) < 1e-3) return fmt::format("{:.2g}", v);
  std::string s = fmt::format("{:.4g}", v);
  return s;
}

}  // namespace subgoal::figures
