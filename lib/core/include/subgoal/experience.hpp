#pragma once
/// \file experience.hpp
/// Experience protocols: what experience a detection run feeds its sources. The protocol decides
/// how the agent acts, where episodes start and which goal the episodes have; the learner the
/// sources watch is always SARSA learning from the transitions as they happen (the rewards and
/// terminations of the goal in force), so a run's log replayed through the same learner gives the
/// sources the same view. Semantics and draw order: docs/specification.md ("Experience protocols").

#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "subgoal/param_table.hpp"
#include "subgoal/params.hpp"

namespace subgoal {

enum class ExperienceKind {
  task,           ///< the SARSA agent learning the map's task (the paper's experiments; the default)
  random_walk,    ///< uniformly random actions
  random_starts,  ///< the task agent, each episode starting in a uniformly random non-goal state
  multi_goal,     ///< the task agent, with a new goal every `period` episodes from a seeded list
  explorer,       ///< the task agent choosing by Q plus a count bonus
};

/// Parameters of `multi-goal`.
struct MultiGoalParams {
  int period = 5;  ///< K: episodes per goal
  int goals = 10;  ///< the length of the seeded goal list, used in turn
  template <class V>
  void visit(V& v) {
    v.integer("period", period, ParamRange::closed(1, 10'000'000), "episodes per goal (K)");
    v.integer("goals", goals, ParamRange::closed(1, 100'000),
              "goals drawn at the run's start (cells reachable from the start), used in turn");
  }
  void validate() const { check_params(*this); }
};

/// Parameters of `explorer`.
struct ExplorerParams {
  double bonus = 1.0;  ///< beta
  template <class V>
  void visit(V& v) {
    v.real("bonus", bonus, ParamRange::closed(0, 1e6),
           "beta: the agent is epsilon-greedy over Q(s, a) + beta / sqrt(1 + N(s, a)), N = times chosen");
  }
  void validate() const { check_params(*this); }
};

/// A named protocol with its parameters (only the chosen kind's are used).
struct ExperienceProtocol {
  ExperienceKind kind = ExperienceKind::task;
  MultiGoalParams multi_goal{};
  ExplorerParams explorer{};
  /// Whether the protocol chooses the agent's actions itself (random-walk, explorer), so it does
  /// not combine with another acting mode.
  bool sets_behaviour() const noexcept {
    return kind == ExperienceKind::random_walk || kind == ExperienceKind::explorer;
  }
  void validate() const;
};

/// One row of the protocol listing (`subgoal list --experience`, docs/specification.md).
struct ExperienceInfo {
  std::string name;
  std::string summary;
  std::vector<ParamDescriptor> parameters;  ///< with the defaults; empty for protocols without any
};

/// Every protocol, in listing order; `logged` last: a transitions file, replayed by `subgoal detect
/// --transitions` and Python's `Source.observe_batch`, not a run.
const std::vector<ExperienceInfo>& experience_protocols();

/// "task", "random-walk", "random-starts", "multi-goal", "explorer".
std::string_view experience_name(ExperienceKind kind) noexcept;

/// The protocol called `name` with `params` (keys without the protocol's prefix, e.g. "period").
/// Throws ConfigError("experience", ...) for an unknown name (listing the names) and for `logged`
/// (saying how a log is replayed), and ConfigError("experience.KEY", ...) for an unknown key, a
/// malformed value or one outside its range, or a key of a protocol that has none.
ExperienceProtocol make_experience(std::string_view name, const ParamMap& params = {});

/// The chosen protocol's parameters as KEY=VALUE texts (empty for a protocol without any), as
/// result files record them.
ParamMap experience_params(const ExperienceProtocol& protocol);

}  // namespace subgoal
