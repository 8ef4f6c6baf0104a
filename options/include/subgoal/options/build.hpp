#pragma once
/// \file build.hpp
/// From a plain list of subgoals to options, independent of the source that produced them: the
/// two initiation-set constructions over the observed transition graph (`TransitionCounts`, e.g.
/// from an `ExperienceRecorder` watching a detection run, or `model_transition_counts` for the
/// full model), and the ground-truth ("oracle") subgoals.

#include <memory>
#include <span>
#include <string_view>
#include <vector>

#include "subgoal/grid_world.hpp"
#include "subgoal/options/option.hpp"
#include "subgoal/source.hpp"
#include "subgoal/transition_graph.hpp"

namespace subgoal::options {

/// The two initiation-set constructions.
enum class InitiationKind {
  /// The states from which the subgoal is reached on the transition graph without passing
  /// another subgoal (the other subgoals themselves are included, as the starting points of
  /// "leave this subgoal for that one", but never expanded). With the hallways of four-rooms as
  /// subgoals each option covers the two rooms next to its hallway and their two other hallways:
  /// Sutton, Precup & Singh's two options of that hallway merged in one (`room` keeps them apart).
  region,
  /// The k states nearest to the subgoal in hop distance on the transition graph (distance to
  /// the subgoal; ties to the lower id), as the betweenness literature builds initiation sets.
  nearest,
  /// Sutton, Precup & Singh's own construction (1999, section 3): one option per room and per
  /// subgoal next to it. The rooms are the connected components of the observed graph (arcs
  /// taken both ways) once the subgoals are removed; a room's subgoals are those it has an
  /// observed arc into. The option of room R and subgoal g starts anywhere in R and at R's other
  /// subgoals that have an arc into R ("leave that hallway through this room"), and ends at g or
  /// on leaving that set. On four-rooms with its hallways this gives the paper's eight hallway
  /// options, two per room. Named "room-<k>-to-<g>", k the room's number (rooms numbered by their
  /// lowest state id).
  room,
};

/// "region", "nearest" or "room"; throws ConfigError("initiation", ...) otherwise.
InitiationKind parse_initiation_kind(std::string_view name);
/// The name of a construction.
std::string_view initiation_kind_name(InitiationKind kind) noexcept;

/// How the task's goal enters the construction (docs/options.md, "Constructions"; the default is
/// chosen in docs/decisions.md).
enum class OptionConstruction {
  /// Sutton, Precup & Singh (1999): options ignore the task's goal. An option is built for every
  /// subgoal, the goal included (their G1 experiment puts the goal at a hallway and uses the
  /// option to it), and the goal does not stop the initiation-set search: logged episodes end at
  /// the goal, so no arc leaves it, and the construction adds the way back along every arc into
  /// it. Termination: at the subgoal or on leaving the initiation set (the task still ends the
  /// episode at its goal).
  sutton_1999,
  /// The goal is kept out of every option: it stops the initiation-set search, is never in an
  /// initiation set, and a subgoal equal to the goal gets no option (it would encode the task).
  goal_excluding,
};

/// "sutton-1999" or "goal-excluding"; throws ConfigError("construction", ...) otherwise.
OptionConstruction parse_option_construction(std::string_view name);
/// The name of a construction preset.
std::string_view option_construction_name(OptionConstruction construction) noexcept;

/// How options are built from subgoals. Defaults: the Sutton-1999 construction (chosen from
/// measurements, docs/decisions.md), the region initiation sets, k = 25 (about one room of the
/// benchmark maps) for the nearest construction.
struct OptionBuildConfig {
  OptionConstruction construction = OptionConstruction::sutton_1999;
  InitiationKind initiation = InitiationKind::region;
  int nearest_k = 25;  ///< k of InitiationKind::nearest, in [1, 100000]
  /// Throws ConfigError naming the parameter and its range.
  void validate() const;
};

/// Options built from a subgoal list, and what was left out.
struct BuiltOptions {
  /// Primitives + the options in subgoal order: one per built subgoal (region, nearest), or one
  /// per room next to it, rooms in number order (room).
  OptionSet options;
  SubgoalList built;          ///< the subgoals that got at least one option (ascending)
  SubgoalList skipped_goal;   ///< subgoals equal to the task's goal (goal-excluding construction only)
  SubgoalList skipped_empty;  ///< subgoals with an empty initiation set (never reached in the graph)
};

/// Builds one `Option::to_subgoal` option per subgoal (sorted and deduplicated first), or one per
/// (room, subgoal) pair for `InitiationKind::room`.
/// Termination: at the subgoal and on leaving the initiation set. With
/// `OptionConstruction::goal_excluding` the task's goal (terminal) is never in an initiation set
/// and never passed through, and a subgoal equal to the goal is skipped; with `sutton_1999` the goal
/// is an ordinary cell of the graph and the subgoal equal to it gets its option.
/// Policies are left uniform; learn them (`learn_option_policies`, `OptionPolicyLearner`) or plan
/// them (`plan_option_policies`). Throws std::out_of_range for subgoal or goal ids outside the
/// graph, ConfigError for a bad config. Complexity O(|subgoals| (S + E + S log S)).
BuiltOptions build_options(const SubgoalList& subgoals, const TransitionCounts& experience, StateId goal,
                           int num_actions, const OptionBuildConfig& config = {});
/// The same with a set of goal states (a goal made of several states, e.g. one cell under every
/// heading), or none (a task whose goal is unknown: `goal_excluding` then excludes nothing, the
/// same as `sutton_1999`). The goal states need not be distinct.
BuiltOptions build_options(const SubgoalList& subgoals, const TransitionCounts& experience,
                           std::span<const StateId> goal_states, int num_actions, const OptionBuildConfig& config = {});

/// The ground-truth subgoals of a map ("oracle"): one per bottleneck group of the map, its lowest
/// state id among the cells the agent can occupy (a teleport's entrance never holds the agent: the
/// teleport moves it on, so the option aims at its exit instead). Sorted ascending.
SubgoalList oracle_subgoals(const GridWorld& env);

}  // namespace subgoal::options
