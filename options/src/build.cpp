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
constexpr std::array<std::string_view, 3> initiation_names = {"region", "nearest", "room"};
}

InitiationKind parse_initiation_kind(std::string_view name) {
  if (name == "region") return InitiationKind::region;
  if (name == "nearest") return InitiationKind::nearest;
  if (name == "room") return InitiationKind::room;
  throw ConfigError("initiation", fmt::format("unknown construction '{}' (allowed: region, nearest, room)", name));
}

std::string_view initiation_kind_name(InitiationKind kind) noexcept {
  return initiation_names[static_cast<std::size_t>(kind)];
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

namespace {

/// The region initiation set of subgoal g (InitiationKind::region).
std::vector<StateId> region_initiation(StateId g, const SubgoalList& sorted, const TransitionCounts& experience,
                                       const CompactGraph& backward, std::span<const StateId> excluded) {
  const int n = experience.num_states();
  const auto is_excluded = [&](StateId s) { return std::find(excluded.begin(), excluded.end(), s) != excluded.end(); };
  // The other subgoals (and the excluded goal states) stop the search; the other subgoals still
  // belong to the region (the agent can start there), an excluded goal never does.
  std::vector<StateId> blockers;
  for (StateId h : sorted)
    if (h != g) blockers.push_back(h);
  blockers.insert(blockers.end(), excluded.begin(), excluded.end());
  const std::vector<int> distance = hops_to(backward, g, blockers);
  std::vector<unsigned char> in_region(static_cast<std::size_t>(n), 0);
  for (StateId s = 0; s < n; ++s)
    if (distance[static_cast<std::size_t>(s)] > 0) in_region[static_cast<std::size_t>(s)] = 1;
  std::vector<StateId> initiation;
  for (StateId h : sorted) {
    if (h == g || is_excluded(h)) continue;
    for (const TransitionCounts::Arc& arc : experience.arcs(h))
      if (arc.to == g || in_region[static_cast<std::size_t>(arc.to)]) {
        initiation.push_back(h);
        break;
      }
  }
  for (StateId s = 0; s < n; ++s)
    if (in_region[static_cast<std::size_t>(s)]) initiation.push_back(s);
  return initiation;
}

/// The k nearest states to subgoal g by hop distance (InitiationKind::nearest).
std::vector<StateId> nearest_initiation(StateId g, int k, const CompactGraph& backward,
                                        std::span<const StateId> excluded, int n) {
  const std::vector<int> distance = hops_to(backward, g, excluded);
  std::vector<std::pair<int, StateId>> ranked;
  for (StateId s = 0; s < n; ++s)
    if (distance[static_cast<std::size_t>(s)] > 0) ranked.emplace_back(distance[static_cast<std::size_t>(s)], s);
  std::sort(ranked.begin(), ranked.end());
  std::vector<StateId> initiation;
  const std::size_t count = std::min(ranked.size(), static_cast<std::size_t>(k));
  for (std::size_t i = 0; i < count; ++i) initiation.push_back(ranked[i].second);
  return initiation;
}

/// InitiationKind::room: the rooms (components of the observed graph without the subgoals and the
/// excluded goal states, arcs both ways), then one option per (room, subgoal the room has an arc
/// into), in subgoal order and room order.
void add_room_options(const SubgoalList& subgoals, const TransitionCounts& experience,
                      std::span<const StateId> excluded, BuiltOptions& built) {
  const int n = experience.num_states();
  const int na = built.options.num_actions();
  std::vector<unsigned char> removed(static_cast<std::size_t>(n), 0);
  for (StateId g : subgoals) removed[static_cast<std::size_t>(g)] = 1;
  for (StateId s : excluded) removed[static_cast<std::size_t>(s)] = 1;
  // Rooms by breadth-first search on the undirected observed graph, numbered by lowest state id.
  const CompactGraph graph = compact_graph(experience, GraphKind::undirected);
  std::vector<unsigned char> blocked(static_cast<std::size_t>(graph.num_vertices()), 0);
  for (int v = 0; v < graph.num_vertices(); ++v)
    blocked[static_cast<std::size_t>(v)] = removed[static_cast<std::size_t>(graph.states[static_cast<std::size_t>(v)])];
  std::vector<int> room_of(static_cast<std::size_t>(n), -1);
  int rooms = 0;
  for (int v = 0; v < graph.num_vertices(); ++v) {
    const StateId s = graph.states[static_cast<std::size_t>(v)];
    if (blocked[static_cast<std::size_t>(v)] || room_of[static_cast<std::size_t>(s)] >= 0) continue;
    const int sources[1] = {v};
    const std::vector<int> hops = bfs_hops(graph, sources, blocked);
    for (int u = 0; u < graph.num_vertices(); ++u)
      if (hops[static_cast<std::size_t>(u)] >= 0)
        room_of[static_cast<std::size_t>(graph.states[static_cast<std::size_t>(u)])] = rooms;
    ++rooms;
  }
  std::vector<std::vector<StateId>> members(static_cast<std::size_t>(rooms));  // ascending state ids
  for (StateId s = 0; s < n; ++s)
    if (room_of[static_cast<std::size_t>(s)] >= 0)
      members[static_cast<std::size_t>(room_of[static_cast<std::size_t>(s)])].push_back(s);
  // Whether state h has an observed arc into the room.
  const auto has_arc_into_room = [&](StateId h, int room) {
    for (const TransitionCounts::Arc& arc : experience.arcs(h))
      if (room_of[static_cast<std::size_t>(arc.to)] == room) return true;
    return false;
  };
  for (StateId g : subgoals) {
    bool any = false;
    for (int room = 0; room < rooms; ++room) {
      const std::vector<StateId>& inside = members[static_cast<std::size_t>(room)];
      if (std::none_of(inside.begin(), inside.end(), [&](StateId s) { return experience.count(s, g) > 0.0; }))
        continue;  // the room has no observed arc into g
      std::vector<StateId> initiation = inside;
      for (StateId h : subgoals)
        if (h != g && has_arc_into_room(h, room)) initiation.push_back(h);
      std::vector<double> beta(static_cast<std::size_t>(n), 1.0);
      for (StateId s : initiation) beta[static_cast<std::size_t>(s)] = 0.0;
      std::vector<double> policy(static_cast<std::size_t>(n * na), 1.0 / na);
      built.options.add(
          Option(fmt::format("room-{}-to-{}", room, g), initiation, std::move(beta), std::move(policy), n, na, g));
      any = true;
    }
    (any ? built.built : built.skipped_empty).push_back(g);
  }
}

}  // namespace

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

  // goal-excluding: the goal states stop every search and belong to no initiation set.
  const bool exclude_goal = config.construction == OptionConstruction::goal_excluding;
  // sutton-1999: the goal is an ordinary cell. The logged episodes ended there, so no arc leaves
  // it and every search would stop at it; give it the way back along each arc into it, as the
  // map's dynamics would (the goal then lies in the initiation sets around it, and a
  // task-independent policy may walk through it).
  TransitionCounts opened(0);
  if (!exclude_goal && !goal_states.empty()) {
    opened = experience;
    for (StateId s = 0; s < n; ++s)
      for (const TransitionCounts::Arc& arc : experience.arcs(s))
        if (is_goal(arc.to) && !is_goal(s) && opened.count(arc.to, s) == 0.0) opened.add(arc.to, s);
  }
  const TransitionCounts& graph = opened.num_states() == n ? opened : experience;
  const std::span<const StateId> excluded = exclude_goal ? goal_states : std::span<const StateId>();
  BuiltOptions built{OptionSet(n, num_actions), {}, {}, {}};
  SubgoalList kept;
  for (StateId g : sorted) {
    if (exclude_goal && is_goal(g))  // an option to the task's goal would encode the task itself
      built.skipped_goal.push_back(g);
    else
      kept.push_back(g);
  }
  if (config.initiation == InitiationKind::room) {
    add_room_options(kept, graph, excluded, built);
    return built;
  }
  // Hop distances to a subgoal are breadth-first searches on the reversed observed graph.
  const CompactGraph backward = reversed(compact_graph(graph, GraphKind::directed));
  for (StateId g : kept) {
    const std::vector<StateId> initiation = config.initiation == InitiationKind::region
                                                ? region_initiation(g, sorted, graph, backward, excluded)
                                                : nearest_initiation(g, config.nearest_k, backward, excluded, n);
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
