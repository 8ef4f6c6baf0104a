#include "subgoal/heading_world.hpp"

#include <cassert>
#include <cstdlib>
#include <stdexcept>
#include <utility>

#include <fmt/format.h>

#include "subgoal/error.hpp"
#include "subgoal/state_graph.hpp"

namespace subgoal {

namespace {
/// GridWorld's action for moving in heading h: GridWorld numbers 0 up, 1 down, 2 left, 3 right.
constexpr ActionId compass_action[4] = {0, 3, 1, 2};

std::shared_ptr<const GridMap> checked(std::shared_ptr<const GridMap> map) {
  if (!map) throw Error("HeadingWorld: null map");
  if (!map->transfers().empty())
    throw ConfigError("map",
                      fmt::format("map '{}' has a transfer action, which heading motion does not have", map->name()));
  return map;
}

CompactGraph lifted_king_graph(const GridMap& map) {
  std::vector<StateEdge> edges;
  for (StateId c = 0; c < map.num_states(); ++c) {
    const Cell here = map.cell(c);
    for (int dr = -1; dr <= 1; ++dr)
      for (int dc = -1; dc <= 1; ++dc) {
        const auto other = map.state_at({here.row + dr, here.col + dc});
        if (!other || *other < c) continue;  // each pair of cells once; the same cell too
        for (int h = 0; h < 4; ++h)
          for (int h2 = 0; h2 < 4; ++h2)
            if (*other != c || h < h2) edges.emplace_back(4 * c + h, 4 * *other + h2);
      }
  }
  return make_state_graph(4 * map.num_states(), edges);
}
}  // namespace

HeadingWorld::HeadingWorld(std::shared_ptr<const GridMap> map, GridWorldConfig config)
    : grid_(checked(std::move(map)), config),
      graph_(std::make_shared<const CompactGraph>(lifted_king_graph(grid_.map()))) {}

HeadingWorld HeadingWorld::with_slip(double slip, StartMode start) const {
  HeadingWorld out = *this;
  out.grid_ = grid_.with_slip(slip, start);
  return out;
}

StateId HeadingWorld::reset(Rng& rng) const {
  const StateId cell = grid_.reset(rng);
  return state_of(cell, static_cast<Heading>(rng.below(4)));
}

StepResult HeadingWorld::deterministic_step(StateId s, ActionId a) const noexcept {
  assert(s >= 0 && s < num_states() && a >= 0 && a < actions);
  const StateId cell = cell_of(s);
  const int h = s % 4;
  if (a == turn_left) return {state_of(cell, static_cast<Heading>((h + 3) % 4)), config().step_reward, false};
  if (a == turn_right) return {state_of(cell, static_cast<Heading>((h + 1) % 4)), config().step_reward, false};
  const StepResult moved = grid_.deterministic_step(cell, compass_action[h]);
  return {state_of(moved.next_state, static_cast<Heading>(h)), moved.reward, moved.terminated};
}

StepResult HeadingWorld::step(StateId s, ActionId a, Rng& rng) const noexcept {
  // Reference stream: u = uniform(); a slip (u < p) replaces the action by below(3).
  const double u = rng.uniform();
  return deterministic_step(s, u < config().slip ? rng.below(actions) : a);
}

std::vector<Outcome> HeadingWorld::outcomes(StateId s, ActionId a) const {
  if (s < 0 || s >= num_states()) throw std::out_of_range(fmt::format("state {} outside [0, {})", s, num_states()));
  if (a < 0 || a >= actions) throw std::out_of_range(fmt::format("action {} outside [0, {})", a, actions));
  std::vector<Outcome> out;
  add_outcome(out, deterministic_step(s, a), 1.0 - config().slip);
  for (ActionId b = 0; b < actions; ++b) add_outcome(out, deterministic_step(s, b), config().slip / actions);
  return out;
}

std::vector<std::vector<StateId>> HeadingWorld::doorway_states() const {
  std::vector<std::vector<StateId>> groups;
  for (const auto& group : map().bottleneck_groups()) {
    std::vector<StateId>& states = groups.emplace_back();
    for (StateId cell : group)
      for (int h = 0; h < 4; ++h) states.push_back(state_of(cell, static_cast<Heading>(h)));
  }
  return groups;
}

CompactGraph heading_move_graph(const HeadingWorld& world) {
  std::vector<StateEdge> edges;
  for (StateId s = 0; s < world.num_states(); ++s)
    for (ActionId a = 0; a < HeadingWorld::actions; ++a)
      edges.emplace_back(s, world.deterministic_step(s, a).next_state);
  return make_state_graph(world.num_states(), edges);
}

}  // namespace subgoal
