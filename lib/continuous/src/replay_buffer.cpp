#include "subgoal/continuous/replay_buffer.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <string>

#include "subgoal/checked_cast.hpp"
#include "subgoal/error.hpp"

namespace subgoal::continuous {

SpatialGrid::SpatialGrid(double width, double height, double cell_size) : cell_(cell_size) {
  if (!(std::isfinite(cell_size) && cell_size > 0))
    throw ConfigError("cell_size", "must be a finite number > 0, got " + std::to_string(cell_size));
  const double cx = std::max(1.0, std::ceil(width / cell_size));
  const double cy = std::max(1.0, std::ceil(height / cell_size));
  if (!(cx * cy <= 16777216.0)) throw ConfigError("cell_size", "too small for the arena (more than 2^24 index cells)");
  nx_ = std::max(1, static_cast<int>(cx));
  ny_ = std::max(1, static_cast<int>(cy));
  cells_.resize(static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_));
}

std::size_t SpatialGrid::cell_of(Vec2 p) const noexcept {
  const int cx = clamped_floor(p.x / cell_, 0, nx_ - 1);
  const int cy = clamped_floor(p.y / cell_, 0, ny_ - 1);
  return static_cast<std::size_t>(cy) * static_cast<std::size_t>(nx_) + static_cast<std::size_t>(cx);
}

void SpatialGrid::insert(Vec2 p, ActionId action) {
  assert(action >= 0 && action < num_moves);
  auto& cell = cells_[cell_of(p)];
  auto it = std::find_if(cell.begin(), cell.end(), [&](const Site& s) { return s.x == p.x && s.y == p.y; });
  if (it == cell.end()) {
    cell.push_back(Site{p.x, p.y, {}, 0});
    it = cell.end() - 1;
  }
  ++it->counts[static_cast<std::size_t>(action)];
  ++it->total;
  ++size_;
}

void SpatialGrid::erase(Vec2 p, ActionId action) {
  auto& cell = cells_[cell_of(p)];
  const auto it = std::find_if(cell.begin(), cell.end(), [&](const Site& s) { return s.x == p.x && s.y == p.y; });
  assert(it != cell.end() && it->counts[static_cast<std::size_t>(action)] > 0);
  --it->counts[static_cast<std::size_t>(action)];
  --size_;
  if (--it->total == 0) {
    // Swap with the last site, then pop: O(1) once found.
    *it = cell.back();
    cell.pop_back();
  }
}

std::array<int, num_moves> SpatialGrid::count_within(Vec2 p, double radius) const {
  std::array<int, num_moves> counts{};
  const int x_lo = clamped_floor((p.x - radius) / cell_, 0, nx_ - 1);
  const int x_hi = clamped_floor((p.x + radius) / cell_, 0, nx_ - 1);
  const int y_lo = clamped_floor((p.y - radius) / cell_, 0, ny_ - 1);
  const int y_hi = clamped_floor((p.y + radius) / cell_, 0, ny_ - 1);
  const double r2 = radius * radius;
  for (int cy = y_lo; cy <= y_hi; ++cy) {
    for (int cx = x_lo; cx <= x_hi; ++cx) {
      for (const Site& s : cells_[static_cast<std::size_t>(cy * nx_ + cx)]) {
        const double dx = s.x - p.x;
        const double dy = s.y - p.y;
        if (dx * dx + dy * dy <= r2)
          for (int a = 0; a < num_moves; ++a)
            counts[static_cast<std::size_t>(a)] += s.counts[static_cast<std::size_t>(a)];
      }
    }
  }
  return counts;
}

ReplayBuffer::ReplayBuffer(int capacity, double width, double height, double cell_size)
    : capacity_(capacity), index_(width, height, cell_size), width_(width), height_(height), cell_size_(cell_size) {
  if (capacity < 1) throw ConfigError("replay_capacity", "must be >= 1, got " + std::to_string(capacity));
  data_.reserve(static_cast<std::size_t>(capacity));
}

void ReplayBuffer::push(const StoredTransition& t) {
  assert(t.action >= 0 && t.action < num_moves);
  const auto slot = static_cast<int>(pushes_ % static_cast<std::uint64_t>(capacity_));
  if (static_cast<int>(data_.size()) < capacity_) {
    data_.push_back(t);
  } else {
    const StoredTransition& old = data_[static_cast<std::size_t>(slot)];
    index_.erase(old.state, old.action);
    data_[static_cast<std::size_t>(slot)] = t;
  }
  index_.insert(t.state, t.action);
  ++pushes_;
}

void ReplayBuffer::sample(int count, Rng& rng, std::vector<int>& out) const {
  assert(size() >= 1);
  out.resize(static_cast<std::size_t>(count));
  for (int& slot : out) slot = rng.below(size());
}

void ReplayBuffer::clear() {
  data_.clear();
  pushes_ = 0;
  index_ = SpatialGrid(width_, height_, cell_size_);
}

}  // namespace subgoal::continuous
