#pragma once
/// \file replay_buffer.hpp
/// The DQN's experience replay (a ring of the last `capacity` transitions) with a uniform-grid
/// spatial index over the transitions' positions, so "how often was action a taken near p"
/// (the counts of the aggregation space, the paper's Algorithm 2) costs a few cells, not a scan.

#include <array>
#include <cstdint>
#include <vector>

#include "subgoal/continuous/continuous_rooms.hpp"
#include "subgoal/continuous/geometry.hpp"
#include "subgoal/random.hpp"
#include "subgoal/types.hpp"

namespace subgoal::continuous {

/// One stored (possibly n-step) transition: from `state` with `action`, `steps` environment steps
/// with discounted reward sum `reward` led to `next_state`. Truncated transitions are stored with
/// `terminated = false` (they bootstrap).
struct StoredTransition {
  Vec2 state;
  ActionId action = 0;
  double reward = 0.0;      ///< sum_{k < steps} gamma^k r_{t+k}
  Vec2 next_state;          ///< the state `steps` moves later
  bool terminated = false;  ///< the episode terminated within those steps (no bootstrap)
  int steps = 1;            ///< the bootstrap term is gamma^steps max_a Q_target(next_state, a)
};

/// A uniform grid over [0, width] x [0, height] with square cells of side `cell_size`, holding
/// per-action counts at positions. Entries at exactly the same position share one record, so a
/// cell costs O(distinct positions), not O(entries): on the default rooms the agent lives on a
/// lattice and thousands of transitions share a handful of positions. Points outside the arena
/// are clamped into the border cells.
class SpatialGrid {
 public:
  SpatialGrid() = default;
  /// Throws ConfigError("cell_size", ...) unless cell_size > 0 and the grid has at most 2^24 cells.
  SpatialGrid(double width, double height, double cell_size);

  /// Adds one entry with `action` (0..3) at p. O(distinct positions in p's cell).
  void insert(Vec2 p, ActionId action);
  /// Removes one entry with `action` at exactly p (which must be present). O(distinct positions in
  /// p's cell).
  void erase(Vec2 p, ActionId action);
  /// Number of entries per action (0..3) whose position lies within the closed ball of `radius`
  /// around p. O(distinct positions in the cells overlapping the ball's bounding square).
  std::array<int, num_moves> count_within(Vec2 p, double radius) const;
  /// Total number of entries.
  int size() const noexcept { return size_; }
  int columns() const noexcept { return nx_; }
  int rows() const noexcept { return ny_; }

 private:
  struct Site {
    double x;
    double y;
    std::array<int, num_moves> counts;
    int total;
  };
  std::size_t cell_of(Vec2 p) const noexcept;
  double cell_ = 1.0;
  int nx_ = 0;
  int ny_ = 0;
  int size_ = 0;
  std::vector<std::vector<Site>> cells_;
};

/// A fixed-capacity replay buffer: `push` overwrites the oldest transition once full.
class ReplayBuffer {
 public:
  /// `capacity` >= 1 (ConfigError("replay_capacity") otherwise); the index covers the arena with
  /// cells of `cell_size` (choose about the neighbour-count radius).
  ReplayBuffer(int capacity, double width, double height, double cell_size);

  /// Appends a transition (into slot `pushes() % capacity`). O(1).
  void push(const StoredTransition& t);
  int size() const noexcept { return static_cast<int>(data_.size()); }
  int capacity() const noexcept { return capacity_; }
  /// Transitions pushed so far (including overwritten ones).
  std::uint64_t pushes() const noexcept { return pushes_; }
  /// The transition in slot i (0 <= i < size()).
  const StoredTransition& operator[](int i) const noexcept { return data_[static_cast<std::size_t>(i)]; }
  /// Per action, the stored transitions whose `state` lies within distance `radius` of p.
  std::array<int, num_moves> action_counts_near(Vec2 p, double radius) const { return index_.count_within(p, radius); }
  /// Fills `out` with `count` slots drawn uniformly with replacement (`rng.below(size())` each).
  /// Precondition: size() >= 1.
  void sample(int count, Rng& rng, std::vector<int>& out) const;
  /// Empties the buffer.
  void clear();

 private:
  int capacity_;
  std::vector<StoredTransition> data_;
  std::uint64_t pushes_ = 0;
  SpatialGrid index_;
  double width_;
  double height_;
  double cell_size_;
};

}  // namespace subgoal::continuous
