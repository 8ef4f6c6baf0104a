#include "subgoal/continuous/continuous_rooms.hpp"

#include <cassert>
#include <cmath>
#include <string>

#include "subgoal/error.hpp"

namespace subgoal::continuous {

void ContinuousRoomsConfig::validate() const {
  if (!(slip >= 0.0 && slip <= 1.0)) throw ConfigError("slip", "must be in [0, 1], got " + std::to_string(slip));
  if (!(std::isfinite(step_length) && step_length > 0.0))
    throw ConfigError("step_length", "must be a finite number > 0, got " + std::to_string(step_length));
  if (!std::isfinite(step_reward)) throw ConfigError("step_reward", "must be finite");
  if (!std::isfinite(goal_reward)) throw ConfigError("goal_reward", "must be finite");
  if (!std::isfinite(wall_reward)) throw ConfigError("wall_reward", "must be finite");
}

ContinuousRooms::ContinuousRooms(RoomsGeometry geometry, ContinuousRoomsConfig config)
    : geometry_(std::move(geometry)), config_(config) {
  config_.validate();
  geometry_.validate(config_.step_length);
}

Vec2 ContinuousRooms::reset(Rng& rng) const {
  const auto k = static_cast<int>(geometry_.starts.size());
  return k == 1 ? geometry_.starts.front() : geometry_.starts[static_cast<std::size_t>(rng.below(k))];
}

ContinuousStep ContinuousRooms::move(Vec2 s, int direction) const noexcept {
  assert(direction >= 0 && direction < num_moves);
  const double d = config_.step_length;
  // 0 up (+y), 1 down (-y), 2 left (-x), 3 right (+x).
  constexpr double dx[4] = {0.0, 0.0, -1.0, 1.0};
  constexpr double dy[4] = {1.0, -1.0, 0.0, 0.0};
  const Vec2 target{s.x + d * dx[direction], s.y + d * dy[direction]};
  ContinuousStep out;
  out.direction = direction;
  if (geometry_.blocked(s, target)) {
    out.next_state = s;
    out.reward = config_.wall_reward;
    out.bumped = true;
    return out;
  }
  out.next_state = target;
  out.terminated = geometry_.goal.contains(target);
  out.reward = out.terminated ? config_.goal_reward : config_.step_reward;
  return out;
}

ContinuousStep ContinuousRooms::step(Vec2 s, ActionId a, Rng& rng) const noexcept {
  assert(a >= 0 && a < num_moves);
  // The slip model of the grid rooms: u = uniform(); u < p -> a uniformly random direction.
  const double u = rng.uniform();
  const int direction = u < config_.slip ? rng.below4() : static_cast<int>(a);
  return move(s, direction);
}

}  // namespace subgoal::continuous
