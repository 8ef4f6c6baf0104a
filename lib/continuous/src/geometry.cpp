#include "subgoal/continuous/geometry.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <sstream>

#include "subgoal/error.hpp"

namespace subgoal::continuous {

namespace {

double cross(Vec2 o, Vec2 a, Vec2 b) noexcept { return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x); }

// r is collinear with p-q: does it lie within the segment's bounding box?
bool within_box(Vec2 p, Vec2 q, Vec2 r) noexcept {
  return r.x >= std::min(p.x, q.x) && r.x <= std::max(p.x, q.x) && r.y >= std::min(p.y, q.y) &&
         r.y <= std::max(p.y, q.y);
}

std::string point_text(Vec2 p) {
  std::ostringstream s;
  s << "(" << p.x << ", " << p.y << ")";
  return s.str();
}

std::string rect_text(const Rect& r) {
  std::ostringstream s;
  s << "[" << r.x0 << ", " << r.x1 << "] x [" << r.y0 << ", " << r.y1 << "]";
  return s.str();
}

std::string number_text(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

// Every number of a geometry is checked against this before any arithmetic on it: a huge value
// would overflow the lattice index casts of the reachability search (undefined behaviour).
bool bounded(double v) noexcept { return std::isfinite(v) && std::abs(v) <= RoomsGeometry::max_extent; }
bool bounded(Vec2 p) noexcept { return bounded(p.x) && bounded(p.y); }
bool bounded(const Rect& r) noexcept { return bounded(r.x0) && bounded(r.y0) && bounded(r.x1) && bounded(r.y1); }
constexpr const char* bounded_range = "finite, every coordinate in [-1e+06, 1e+06]";

bool inside_arena(const RoomsGeometry& g, const Rect& r) noexcept {
  return r.x0 >= 0 && r.y0 >= 0 && r.x1 <= g.width && r.y1 <= g.height;
}

}  // namespace

double distance(Vec2 a, Vec2 b) noexcept { return std::hypot(a.x - b.x, a.y - b.y); }

double Rect::distance_to(Vec2 p) const noexcept {
  const double dx = std::max({x0 - p.x, 0.0, p.x - x1});
  const double dy = std::max({y0 - p.y, 0.0, p.y - y1});
  return std::hypot(dx, dy);
}

bool Rect::overlaps(const Rect& other) const noexcept {
  return std::min(x1, other.x1) > std::max(x0, other.x0) && std::min(y1, other.y1) > std::max(y0, other.y0);
}

bool segments_intersect(Vec2 p, Vec2 q, Vec2 a, Vec2 b) noexcept {
  const double d1 = cross(a, b, p);
  const double d2 = cross(a, b, q);
  const double d3 = cross(p, q, a);
  const double d4 = cross(p, q, b);
  if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0))) return true;
  // Touching and collinear cases.
  if (d1 == 0 && within_box(a, b, p)) return true;
  if (d2 == 0 && within_box(a, b, q)) return true;
  if (d3 == 0 && within_box(p, q, a)) return true;
  if (d4 == 0 && within_box(p, q, b)) return true;
  return false;
}

bool segment_meets_rect(Vec2 p, Vec2 q, const Rect& r) noexcept {
  if (r.contains(p) || r.contains(q)) return true;
  // Slab clipping (Liang-Barsky) of p + t (q - p), t in [0, 1].
  double t_min = 0.0;
  double t_max = 1.0;
  const double d[2] = {q.x - p.x, q.y - p.y};
  const double o[2] = {p.x, p.y};
  const double lo[2] = {r.x0, r.y0};
  const double hi[2] = {r.x1, r.y1};
  for (int k = 0; k < 2; ++k) {
    if (d[k] == 0.0) {
      if (o[k] < lo[k] || o[k] > hi[k]) return false;
      continue;
    }
    double t0 = (lo[k] - o[k]) / d[k];
    double t1 = (hi[k] - o[k]) / d[k];
    if (t0 > t1) std::swap(t0, t1);
    t_min = std::max(t_min, t0);
    t_max = std::min(t_max, t1);
    if (t_min > t_max) return false;
  }
  return true;
}

bool RoomsGeometry::is_free(Vec2 p) const noexcept {
  if (!(p.x >= 0 && p.x <= width && p.y >= 0 && p.y <= height)) return false;
  return std::none_of(wall_rects.begin(), wall_rects.end(), [&](const Rect& r) { return r.contains(p); });
}

bool RoomsGeometry::blocked(Vec2 from, Vec2 to) const noexcept {
  if (!(to.x >= 0 && to.x <= width && to.y >= 0 && to.y <= height)) return true;
  for (const Segment& w : wall_segments)
    if (segments_intersect(from, to, w.a, w.b)) return true;
  for (const Rect& r : wall_rects)
    if (segment_meets_rect(from, to, r)) return true;
  return false;
}

double RoomsGeometry::doorway_distance(Vec2 p) const noexcept {
  double best = std::numeric_limits<double>::infinity();
  for (const Rect& d : doorways) best = std::min(best, d.distance_to(p));
  return best;
}

void RoomsGeometry::validate(double step_length) const {
  if (!(bounded(width) && width > 0))
    throw ConfigError("geometry.width", "must be in (0, 1e+06], got " + number_text(width));
  if (!(bounded(height) && height > 0))
    throw ConfigError("geometry.height", "must be in (0, 1e+06], got " + number_text(height));
  if (!(std::isfinite(step_length) && step_length > 0 && step_length < std::min(width, height)))
    throw ConfigError("step_length", "must be in (0, min(width, height)) = (0, " +
                                         number_text(std::min(width, height)) + "), got " + number_text(step_length));
  for (const Segment& s : wall_segments)
    if (!bounded(s.a) || !bounded(s.b))
      throw ConfigError("geometry.wall_segments",
                        "end points " + point_text(s.a) + " and " + point_text(s.b) + " must be " + bounded_range);
  for (const Rect& r : wall_rects)
    if (!bounded(r) || !(r.x1 > r.x0 && r.y1 > r.y0))
      throw ConfigError("geometry.wall_rects",
                        "rectangle " + rect_text(r) + " must be " + bounded_range + ", with x1 > x0 and y1 > y0");
  if (!bounded(goal))
    throw ConfigError("geometry.goal", "goal region " + rect_text(goal) + " must be " + bounded_range);
  if (!(goal.x1 > goal.x0 && goal.y1 > goal.y0))
    throw ConfigError("geometry.goal", "goal region " + rect_text(goal) + " must have positive width and height");
  if (!inside_arena(*this, goal))
    throw ConfigError("geometry.goal", "goal region " + rect_text(goal) + " must lie inside the arena");
  for (const Rect& d : doorways) {
    if (!bounded(d))
      throw ConfigError("geometry.doorways", "doorway region " + rect_text(d) + " must be " + bounded_range);
    if (!(d.x1 > d.x0 && d.y1 > d.y0))
      throw ConfigError("geometry.doorways", "doorway region " + rect_text(d) + " must have positive width and height");
    if (!inside_arena(*this, d))
      throw ConfigError("geometry.doorways", "doorway region " + rect_text(d) + " must lie inside the arena");
  }
  if (starts.empty()) throw ConfigError("geometry.starts", "at least one start point is required");
  for (const Vec2 s : starts) {
    if (!bounded(s) || !(s.x >= 0 && s.x <= width && s.y >= 0 && s.y <= height))
      throw ConfigError("geometry.starts", "start " + point_text(s) + " lies outside the arena");
    for (const Rect& r : wall_rects)
      if (r.contains(s))
        throw ConfigError("geometry.starts",
                          "start " + point_text(s) + " lies inside the wall rectangle " + rect_text(r));
    for (const Segment& w : wall_segments)
      if (segments_intersect(s, s, w.a, w.b))
        throw ConfigError("geometry.starts", "start " + point_text(s) + " lies on a wall segment");
    if (goal.contains(s))
      throw ConfigError("geometry.starts", "start " + point_text(s) + " lies inside the goal region");
  }

  // Reachability: breadth-first search over the lattice start + step * (i, j) with the four
  // deterministic moves (a slip only ever takes one of these moves too).
  constexpr double tolerance = 1e-9;
  for (const Vec2 s : starts) {
    // The lattice bounds in doubles first: only once their product is known to be small are they
    // cast (sides, starts and step are bounded above, so each bound is then within long long).
    const double x_lo = std::ceil(-s.x / step_length - tolerance);
    const double x_hi = std::floor((width - s.x) / step_length + tolerance);
    const double y_lo = std::ceil(-s.y / step_length - tolerance);
    const double y_hi = std::floor((height - s.y) / step_length + tolerance);
    if (!((x_hi - x_lo + 1) * (y_hi - y_lo + 1) <= max_lattice_points))
      throw ConfigError("step_length", "too small for the arena: more than 4 million reachable lattice points");
    const auto i_lo = static_cast<long long>(x_lo);
    const auto i_hi = static_cast<long long>(x_hi);
    const auto j_lo = static_cast<long long>(y_lo);
    const auto j_hi = static_cast<long long>(y_hi);
    const long long ny = j_hi - j_lo + 1;
    const long long nx = i_hi - i_lo + 1;
    std::vector<unsigned char> seen(static_cast<std::size_t>(nx * ny), 0);
    auto index = [&](long long i, long long j) { return static_cast<std::size_t>((i - i_lo) * ny + (j - j_lo)); };
    auto position = [&](long long i, long long j) {
      return Vec2{s.x + step_length * static_cast<double>(i), s.y + step_length * static_cast<double>(j)};
    };
    std::deque<std::pair<long long, long long>> queue{{0, 0}};
    seen[index(0, 0)] = 1;
    bool reached = false;
    constexpr long long di[4] = {0, 0, -1, 1};
    constexpr long long dj[4] = {1, -1, 0, 0};
    while (!queue.empty() && !reached) {
      const auto [i, j] = queue.front();
      queue.pop_front();
      const Vec2 p = position(i, j);
      for (int k = 0; k < 4; ++k) {
        const long long ni = i + di[k];
        const long long nj = j + dj[k];
        if (ni < i_lo || ni > i_hi || nj < j_lo || nj > j_hi || seen[index(ni, nj)]) continue;
        const Vec2 q = position(ni, nj);
        if (blocked(p, q)) continue;
        if (goal.contains(q)) {
          reached = true;
          break;
        }
        seen[index(ni, nj)] = 1;
        queue.emplace_back(ni, nj);
      }
    }
    if (!reached)
      throw ConfigError("geometry.goal", "goal region " + rect_text(goal) + " is unreachable from start " +
                                             point_text(s) + " with moves of " + std::to_string(step_length));
  }
}

RoomsGeometry RoomsGeometry::two_rooms() {
  RoomsGeometry g;
  g.name = "continuous-two-rooms-v1";
  g.width = 1.0;
  g.height = 1.0;
  g.wall_segments = {Segment{{0.5, 0.0}, {0.5, 0.4}}, Segment{{0.5, 0.6}, {0.5, 1.0}}};
  g.goal = Rect{0.8, 0.0, 1.0, 0.2};
  g.starts = {Vec2{0.05, 0.05}, Vec2{0.05, 0.95}};
  g.doorways = {Rect{0.4, 0.4, 0.6, 0.6}};
  return g;
}

}  // namespace subgoal::continuous
