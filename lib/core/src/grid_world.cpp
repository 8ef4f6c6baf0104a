#include "subgoal/grid_world.hpp"

#include <cassert>
#include <cstdlib>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>

#include "subgoal/error.hpp"

namespace subgoal {

void GridWorldConfig::validate() const {
  require_in_range("slip", slip, 0.0, 1.0);
  for (auto [name, value] :
       {std::pair{"step-reward", step_reward}, {"goal-reward", goal_reward}, {"wall-reward", wall_reward}})
    require_in_range(name, value, -1e12, 1e12);
}

GridWorld::GridWorld(GridMap map, GridWorldConfig config)
    : GridWorld(std::make_shared<const GridMap>(std::move(map)), config) {}

GridWorld::GridWorld(std::shared_ptr<const GridMap> map, GridWorldConfig config)
    : map_(std::move(map)), config_(config) {
  if (!map_) throw Error("GridWorld: null map");
  config_.validate();
  num_actions_ = map_->num_actions();
  tables_ = build_tables(*map_, config_, num_actions_);
  moves_ = tables_->moves.data();
  outcomes_ = tables_->outcomes;
}

GridWorld GridWorld::with_slip(double slip, StartMode start) const {
  GridWorld out = *this;
  out.config_.slip = slip;
  out.config_.start = start;
  out.config_.validate();
  return out;  // the copy shares tables_, and moves_ still points into them
}

std::shared_ptr<const GridWorld::Tables> GridWorld::build_tables(const GridMap& m, const GridWorldConfig& config,
                                                                 int num_actions) {
  auto tables = std::make_shared<Tables>();
  std::vector<Move>& moves = tables->moves;
  std::vector<StateId>& starts = tables->corners;
  enum : std::uint8_t { step, wall, goal };
  tables->outcomes = {std::pair{config.step_reward, false}, std::pair{config.wall_reward, false},
                      std::pair{config.goal_reward, true}};
  auto land = [&](Cell cell) -> StateId {
    for (const Jump& t : m.teleports())
      if (t.from == cell) return *m.state_at(t.to);
    return *m.state_at(cell);
  };
  auto arrive = [&](StateId s, StateId next) -> Move {
    if (next == s) return {s, step};
    if (next == m.goal()) return {next, goal};
    return {next, step};
  };
  moves.resize(static_cast<std::size_t>(m.num_states() * num_actions));
  static constexpr int dr[4] = {-1, 1, 0, 0};
  static constexpr int dc[4] = {0, 0, -1, 1};
  for (StateId s = 0; s < m.num_states(); ++s) {
    const Cell here = m.cell(s);
    for (int a = 0; a < 4; ++a) {
      const Cell target{here.row + dr[a], here.col + dc[a]};
      Move result;
      if (m.is_wall(target)) {
        result = {s, wall};  // collision: stay, wall reward
      } else {
        const StateId next = land(target);
        result = next == m.goal() ? Move{next, goal} : Move{next, step};
      }
      moves[static_cast<std::size_t>(s * num_actions + a)] = result;
    }
    if (num_actions == 5) {
      Move result{s, step};  // transfer elsewhere: a no-op step
      for (const Jump& j : m.transfers())
        if (j.from == here) result = arrive(s, land(j.to));
      moves[static_cast<std::size_t>(s * num_actions + 4)] = result;
    }
  }
  // Corner starts: the nearest free non-goal cell to each grid corner.
  const Cell corners[4] = {{0, 0}, {0, m.cols() - 1}, {m.rows() - 1, 0}, {m.rows() - 1, m.cols() - 1}};
  for (Cell corner : corners) {
    StateId best = -1;
    int best_distance = std::numeric_limits<int>::max();
    for (StateId s = 0; s < m.num_states(); ++s) {
      if (s == m.goal()) continue;
      const Cell c = m.cell(s);
      const int d = std::abs(c.row - corner.row) + std::abs(c.col - corner.col);
      if (d < best_distance) {
        best_distance = d;
        best = s;
      }
    }
    bool duplicate = false;
    for (StateId c : starts) duplicate = duplicate || c == best;
    if (best >= 0 && !duplicate) starts.push_back(best);
  }
  return tables;
}

StateId GridWorld::reset(Rng& rng) const {
  const std::vector<StateId>& corners = tables_->corners;
  if (config_.start == StartMode::map_start || corners.empty()) return map_->start();
  return corners[static_cast<std::size_t>(rng.below(static_cast<int>(corners.size())))];
}

StepResult GridWorld::step(StateId s, ActionId a, Rng& rng) const noexcept {
  assert(s >= 0 && s < num_states() && a >= 0 && a < num_actions_);
  // Reference stream: u = uniform(); a slip (u < p) replaces the action by below4().
  const double u = rng.uniform();
  const int direction = u < config_.slip ? rng.below4() : a;
  return result_of(moves_[static_cast<std::size_t>(s * num_actions_ + direction)]);
}

StepResult GridWorld::deterministic_step(StateId s, ActionId a) const noexcept {
  assert(s >= 0 && s < num_states() && a >= 0 && a < num_actions_);
  return result_of(moves_[static_cast<std::size_t>(s * num_actions_ + a)]);
}

std::vector<Outcome> GridWorld::outcomes(StateId s, ActionId a) const {
  if (s < 0 || s >= num_states()) throw std::out_of_range(fmt::format("state {} outside [0, {})", s, num_states()));
  if (a < 0 || a >= num_actions_) throw std::out_of_range(fmt::format("action {} outside [0, {})", a, num_actions_));
  std::vector<Outcome> out;
  add_outcome(out, deterministic_step(s, a), 1.0 - config_.slip);
  for (int d = 0; d < 4; ++d) add_outcome(out, deterministic_step(s, d), config_.slip / 4.0);
  return out;
}

}  // namespace subgoal
