#pragma once
/// \file geometry.hpp
/// Geometry of the continuous rooms (the paper's Figure 7 environment): an axis-aligned arena,
/// walls given as line segments and/or axis-aligned rectangles, a goal region, start points and
/// ground-truth doorway regions for scoring.
///
/// Coordinates are in world units with the origin at the bottom-left corner of the arena, x to the
/// right and y up (so "bottom" means small y). The agent is a point.

#include <cstdint>
#include <string>
#include <vector>

namespace subgoal::continuous {

/// A point or displacement in world units.
struct Vec2 {
  double x = 0.0;
  double y = 0.0;
  friend constexpr bool operator==(Vec2, Vec2) = default;
};

/// Euclidean distance between two points.
double distance(Vec2 a, Vec2 b) noexcept;

/// A closed axis-aligned rectangle [x0, x1] x [y0, y1] (x0 <= x1 and y0 <= y1 when valid).
struct Rect {
  double x0 = 0.0;
  double y0 = 0.0;
  double x1 = 0.0;
  double y1 = 0.0;
  /// True when p lies in the closed rectangle.
  bool contains(Vec2 p) const noexcept { return p.x >= x0 && p.x <= x1 && p.y >= y0 && p.y <= y1; }
  /// Euclidean distance from p to the rectangle (0 inside).
  double distance_to(Vec2 p) const noexcept;
  double width() const noexcept { return x1 - x0; }
  double height() const noexcept { return y1 - y0; }
  double area() const noexcept { return width() * height(); }
  Vec2 center() const noexcept { return {(x0 + x1) / 2, (y0 + y1) / 2}; }
  /// True when the interiors of the two rectangles overlap (positive-area intersection).
  bool overlaps(const Rect& other) const noexcept;
  friend constexpr bool operator==(const Rect&, const Rect&) = default;
};

/// A wall of zero thickness from `a` to `b`. A move whose path touches it is blocked.
struct Segment {
  Vec2 a;
  Vec2 b;
  friend constexpr bool operator==(const Segment&, const Segment&) = default;
};

/// True when the closed segments p-q and a-b share a point (collinear overlaps included).
bool segments_intersect(Vec2 p, Vec2 q, Vec2 a, Vec2 b) noexcept;
/// True when the closed segment p-q meets the closed rectangle r.
bool segment_meets_rect(Vec2 p, Vec2 q, const Rect& r) noexcept;

/// The layout of a continuous rooms world. Users build their own by filling the fields; the
/// environment calls `validate` before use.
///
/// Walls: `wall_segments` (zero thickness) and `wall_rects` (solid). A move from p to q is blocked
/// when q leaves the closed arena [0, width] x [0, height], or the path p-q touches a wall segment
/// or a wall rectangle. Free space is the arena minus the (closed) wall rectangles.
struct RoomsGeometry {
  std::string name = "continuous-two-rooms-v1";
  /// The largest magnitude of any number of a geometry: sides, coordinates (validate refuses
  /// larger ones before any arithmetic on them).
  static constexpr double max_extent = 1e6;
  /// The most lattice points `validate`'s reachability search visits from one start.
  static constexpr double max_lattice_points = 4e6;

  double width = 1.0;   ///< arena width, in (0, max_extent]
  double height = 1.0;  ///< arena height, in (0, max_extent]
  std::vector<Segment> wall_segments;
  std::vector<Rect> wall_rects;
  /// Entering this closed region ends the episode with the goal reward.
  Rect goal{0.8, 0.0, 1.0, 0.2};
  /// Start points; `ContinuousRooms::reset` draws one with `rng.below(starts.size())`.
  std::vector<Vec2> starts;
  /// Ground-truth doorway regions (the bottlenecks a detector should find), one per doorway.
  std::vector<Rect> doorways;

  /// Throws subgoal::ConfigError with a clear message, naming the field and its allowed range, on:
  /// a size outside (0, max_extent]; a coordinate that is not finite or exceeds max_extent in
  /// magnitude; a step outside (0, min(width, height)); more than max_lattice_points lattice
  /// points per start; a goal region or doorway with non-positive area or outside the arena; no start; a start
  /// outside the arena, inside a wall rectangle, on a wall segment or inside the goal; a goal that
  /// no sequence of deterministic moves of length `step_length` reaches from some start.
  /// Complexity: O(V * W) with V = (width / step + 1) * (height / step + 1) lattice points per
  /// start and W walls.
  void validate(double step_length) const;

  /// True when p is in the closed arena and not inside a wall rectangle.
  bool is_free(Vec2 p) const noexcept;
  /// True when the move from `from` to `to` is blocked (see the struct's description).
  bool blocked(Vec2 from, Vec2 to) const noexcept;
  /// Distance from p to the nearest doorway region (+infinity when there is none).
  double doorway_distance(Vec2 p) const noexcept;

  /// The default layout "continuous-two-rooms-v1", the continuous counterpart of the grid
  /// 2-rooms (two rooms of 5 x 10 moves): arena 1 x 1; a wall segment at x = 0.5 from y = 0 to 0.4
  /// and from y = 0.6 to 1 (doorway 0.4 < y < 0.6); goal region [0.8, 1] x [0, 0.2] (bottom-right);
  /// starts (0.05, 0.05) (bottom-left) and (0.05, 0.95) (top-left); ground-truth doorway region
  /// [0.4, 0.6] x [0.4, 0.6]. With moves of 0.1 from these starts the agent lives on the lattice
  /// (0.05 + 0.1 i, 0.05 + 0.1 j), always 0.05 away from every wall, so no position is ever
  /// ambiguous in floating point. The shortest start-goal path takes 16 moves.
  static RoomsGeometry two_rooms();
};

}  // namespace subgoal::continuous
