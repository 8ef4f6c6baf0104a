#include "subgoal/options/build.hpp"

#include <algorithm>
#include <array>
#include <stdexcept>

#include <fmt/format.h>

#include "subgoal/error.hpp"

namespace subgoal::options {
namespace {

void check_id(StateId s, int n, const char* what) {
  if (s < 0 || s >= n) throw std::out_of_range(fmt::format("{} {} is outside [0, {})", what, s, n));
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Building options

namespace {
constexpr std::array<std::string_view, 2> initiation_names = {"region", "nearest"};
}

InitiationKind parse_initiation_kind(std::string_view name) {
  if (name == "region") return InitiationKind::region;
  if (name == "nearest") return InitiationKind::nearest;
  throw ConfigError("initiation", fmt::format("unknown construction '{}' (allowed: region, nearest)", name));
}

std::string_view initiation_kind_name(InitiationKind kind) noexcept {
  return initiation_names[kind == InitiationKind::region ? 0 : 1];
}

OptionConstruction parse_option_construction(std::string_view name) {
  if (name == "sutton-1999") return OptionConstruction::sutton_1999;
  if (name == "goal-excluding") return OptionConstruction::goal_excluding;
  throw ConfigError("construction",
                    fmt::format("unknown construction '{}' (allowed: sutton-1999, goal-excluding)", name));
}

std::string_view option_construction_name(OptionConstruction construction) noexcept {
  return construction == OptionConstruction::sutton_1999 ? "sutton-1999" : "goal-excluding";
}

void OptionBuildConfig::validate() const {
  if (nearest_k < 1 || nearest_k > 100000) throw ConfigError("k", fmt::format("{} is outside [1, 100000]", nearest_k));
}

BuiltOptions build_options(const SubgoalList& subgoals, const TransitionCounts& experience, StateId goal,
                           int num_actions, const OptionBuildConfig& config) {
  check_id(goal, experience.num_states(), "goal");
  const StateId goals[1] = {goal};
  return build_options(subgoals, experience, std::span<const StateId>(goals), num_actions, config);
}

BuiltOptions build_options(const SubgoalList& subgoals, const TransitionCounts& experience,
                           std::span<const StateId> goal_states, int num_actions, const OptionBuildConfig& config) {
  config.validate();
  const int n = experience.num_states();
  for (StateId g : goal_states) check_id(g, n, "goal");
  const auto is_goal = [&](StateId s) {
    return std::find(goal_states.begin(), goal_states.end(), s) != goal_states.end();
  };
  SubgoalList sorted = subgoals;
  for (StateId g : sorted) check_id(g, n, "subgoal");
  std::sort(sorted.begin(), sorted.end());
  sorted.erase(std::unique(sorted.begin(), sorted.end()), sorted.end());

  // Hop distances to a subgoal are breadth-first searches on the reversed observed graph.
  const CompactGraph backward = reversed(compact_graph(experience, GraphKind::directed));
  const bool exclude_goal = config.construction == OptionConstruction::goal_excluding;
  BuiltOptions built{OptionSet(n, num_actions), {}, {}, {}};
  for (StateId g : sorted) {
    if (exclude_goal && is_goal(g)) {  // an option to the task's goal would encode the task itself
      built.skipped_goal.push_back(g);
      continue;
    }
    std::vector<StateId> initiation;
    if (config.initiation == InitiationKind::region) {
      // The other subgoals (and, excluding the goal, the goal) stop the search; the other
      // subgoals still belong to the region (the agent can start there), the excluded goal never does.
      std::vector<StateId> blockers;
      for (StateId h : sorted)
        if (h != g) blockers.push_back(h);
      if (exclude_goal) blockers.insert(blockers.end(), goal_states.begin(), goal_states.end());
      const std::vector<int> distance = hops_to(backward, g, blockers);
      std::vector<unsigned char> in_region(static_cast<std::size_t>(n), 0);
      for (StateId s = 0; s < n; ++s)
        if (distance[static_cast<std::size_t>(s)] > 0) in_region[static_cast<std::size_t>(s)] = 1;
      for (StateId h : sorted) {
        if (h == g || (exclude_goal && is_goal(h))) continue;
        for (const TransitionCounts::Arc& arc : experience.arcs(h))
          if (arc.to == g || in_region[static_cast<std::size_t>(arc.to)]) {
            initiation.push_back(h);
            break;
          }
      }
      for (StateId s = 0; s < n; ++s)
        if (in_region[static_cast<std::size_t>(s)]) initiation.push_back(s);
    } else {
      const std::vector<int> distance = hops_to(backward, g, exclude_goal ? goal_states : std::span<const StateId>());
      std::vector<std::pair<int, StateId>> ranked;
      for (StateId s = 0; s < n; ++s)
        if (distance[static_cast<std::size_t>(s)] > 0) ranked.emplace_back(distance[static_cast<std::size_t>(s)], s);
      std::sort(ranked.begin(), ranked.end());
      const std::size_t k = std::min(ranked.size(), static_cast<std::size_t>(config.nearest_k));
      for (std::size_t i = 0; i < k; ++i) initiation.push_back(ranked[i].second);
    }
    if (initiation.empty()) {
      built.skipped_empty.push_back(g);
      continue;
    }
    built.options.add(Option::to_subgoal(g, initiation, n, num_actions));
    built.built.push_back(g);
  }
  return built;
}

SubgoalList oracle_subgoals(const GridWorld& env) {
  const int n = env.num_states();
  // A state the agent can occupy: the start, or the landing state of some deterministic move.
  std::vector<unsigned char> occupiable(static_cast<std::size_t>(n), 0);
  occupiable[static_cast<std::size_t>(env.map().start())] = 1;
  if (env.config().start == StartMode::random_corner)
    for (StateId s : env.corner_starts()) occupiable[static_cast<std::size_t>(s)] = 1;
  for (StateId s = 0; s < n; ++s)
    for (ActionId a = 0; a < env.num_actions(); ++a)
      occupiable[static_cast<std::size_t>(env.deterministic_step(s, a).next_state)] = 1;
  SubgoalList out;
  for (const std::vector<StateId>& group : env.map().bottleneck_groups()) {
    for (StateId s : group) {  // groups are sorted: the first occupiable cell is the lowest id
      if (occupiable[static_cast<std::size_t>(s)]) {
        out.push_back(s);
        break;
      }
    }
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

}  // namespace subgoal::options
