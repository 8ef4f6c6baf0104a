#pragma once
// The drawing context of the figures library: a thin layer over a cairo_t with the project's
// font (DejaVu Sans through fontconfig) and text placement by anchor. Private to subgoal::figures.

#include <cairo.h>

#include <string>
#include <vector>

#include "subgoal/figures/figure.hpp"

namespace subgoal::figures {

/// Horizontal and vertical text anchors.
enum class HAlign { left, center, right };
enum class VAlign { top, middle, baseline, bottom };

class Canvas {
 public:
  explicit Canvas(cairo_t* cr);
  cairo_t* cr() const noexcept { return cr_; }

  void color(Rgb c, double alpha = 1.0);
  void line_width(double w);
  /// 0 solid, 1 dashed, 2 dotted, 3 dash-dot (scaled with the line width).
  void dash(int pattern);
  void fill_rect(double x, double y, double w, double h, Rgb c, double alpha = 1.0);
  void stroke_rect(double x, double y, double w, double h, Rgb c, double width);
  void line(double x0, double y0, double x1, double y1, Rgb c, double width);
  void circle(double cx, double cy, double r, Rgb fill, Rgb rim, double rim_width);

  /// Font size in points of the text calls that follow; `bold` for titles.
  void font(double size, bool bold = false);
  /// Advance width of `text` in the current font.
  double text_width(const std::string& text);
  /// Ascent and descent of the current font (positive numbers).
  double ascent();
  double descent();
  /// Draws `text` anchored at (x, y); `angle` in radians, counter-clockwise (-pi/2 reads bottom to top).
  void text(double x, double y, const std::string& text, HAlign h = HAlign::left, VAlign v = VAlign::baseline,
            double angle = 0.0);
  /// Text shortened with "..." so that it is at most `max_width` wide.
  std::string fit(const std::string& text, double max_width);

  /// save()/restore() around a translated, clipped panel.
  void push(double x, double y, double clip_w, double clip_h);
  void pop();

 private:
  cairo_t* cr_;
  double size_ = 9.0;
};

/// A 1 x 1 image surface and its canvas, for measuring text while laying a figure out.
class Scratch {
 public:
  Scratch();
  ~Scratch();
  Scratch(const Scratch&) = delete;
  Scratch& operator=(const Scratch&) = delete;
  Canvas& canvas() { return *canvas_; }

 private:
  cairo_surface_t* surface_;
  cairo_t* cr_;
  Canvas* canvas_;
};

/// Relative luminance in [0, 1] (sRGB weights), to pick black or white text over a colour.
double luminance(Rgb c);

/// Nice tick values covering [lo, hi] on a linear axis (about `target` of them: 1, 2, 2.5, 5 x 10^k).
std::vector<double> linear_ticks(double lo, double hi, int target = 5);
/// Ticks on a log10 axis: powers of ten, or 1-2-5 multiples when fewer than three powers fit.
std::vector<double> log_ticks(double lo, double hi);
/// A tick label: up to 4 significant digits, no trailing zeros.
std::string tick_text(double v);

}  // namespace subgoal::figures
