#pragma once
// The experience protocols' episodes (experience.hpp), for the two loops that produce a detection
// run's experience: run_detection (experiment.cpp) and record_sarsa_experience
// (logged_experience.cpp). Private to the core library.

#include <cmath>
#include <memory>
#include <optional>
#include <utility>
#include <vector>

#include "subgoal/episode.hpp"
#include "subgoal/error.hpp"
#include "subgoal/experience.hpp"
#include "subgoal/sarsa.hpp"

namespace subgoal::detail {

/// An environment whose episodes start in a uniformly random state of `starts` (random-starts).
template <class Env>
struct UniformStarts {
  const Env& env;
  const std::vector<StateId>& starts;
  StateId reset(Rng& rng) const { return starts[static_cast<std::size_t>(rng.below(static_cast<int>(starts.size())))]; }
  auto step(StateId s, ActionId a, Rng& rng) const noexcept { return env.step(s, a, rng); }
};

/// Runs a protocol's episodes on `Env` (GridWorld or HeadingWorld). Constructed before the first
/// episode: multi-goal draws its goal list from the run's generator here.
template <class Env>
class ExperienceDriver {
 public:
  ExperienceDriver(const Env& env, const ExperienceProtocol& protocol, Rng& rng) : env_(env), protocol_(protocol) {
    protocol_.validate();
    if (protocol_.kind == ExperienceKind::random_starts) {
      for (StateId s = 0; s < env.num_states(); ++s)
        if (!env.is_terminal(s)) starts_.push_back(s);
      if (starts_.empty()) throw ConfigError("experience", "random-starts: the map has no non-goal state");
    }
    if (protocol_.kind == ExperienceKind::multi_goal) {
      const GridMap& map = env.map();
      std::vector<StateId> candidates;
      for (StateId s : map.reachable_states())
        if (s != map.start()) candidates.push_back(s);
      if (candidates.empty())
        throw ConfigError("experience", "multi-goal: no cell besides the start is reachable from it");
      for (int i = 0; i < protocol_.multi_goal.goals; ++i)
        goals_.push_back(candidates[static_cast<std::size_t>(rng.below(static_cast<int>(candidates.size())))]);
    }
    if (protocol_.kind == ExperienceKind::explorer)
      counts_ = std::make_shared<std::vector<double>>(static_cast<std::size_t>(env.num_states()) *
                                                      static_cast<std::size_t>(env.num_actions()));
  }

  /// The behaviour the protocol acts by, or an empty function (the learner's own, or the acting mode's).
  Sarsa::Behaviour behaviour() const {
    if (protocol_.kind == ExperienceKind::random_walk)
      // The uniform branch of epsilon_greedy, without its coin: below4() for 4 actions.
      return [](StateId, const QTableView& q, Rng& rng) -> ActionId {
        return q.num_actions == 4 ? rng.below4() : rng.below(q.num_actions);
      };
    if (protocol_.kind == ExperienceKind::explorer)
      return [counts = counts_, beta = protocol_.explorer.bonus](StateId s, const QTableView& q, Rng& rng) -> ActionId {
        std::array<double, 16> value{};
        const auto row = static_cast<std::size_t>(s) * static_cast<std::size_t>(q.num_actions);
        for (int a = 0; a < q.num_actions; ++a)
          value[static_cast<std::size_t>(a)] = q.q(s, a) + beta / std::sqrt(1.0 + (*counts)[row + a]);
        const ActionId a = epsilon_greedy({value.data(), static_cast<std::size_t>(q.num_actions)}, q.epsilon, rng);
        (*counts)[row + static_cast<std::size_t>(a)] += 1.0;
        return a;
      };
    return {};
  }

  /// Episode `e` (0-based) of the run, through the one episode loop.
  template <class Learner, class... Observers>
  EpisodeSummary run(int e, Learner& learner, Rng& rng, int cap, Observers&... observers) {
    if (protocol_.kind == ExperienceKind::random_starts)
      return run_episode(UniformStarts<Env>{env_, starts_}, learner, rng, cap, observers...);
    if (protocol_.kind == ExperienceKind::multi_goal) {
      const int block = e / protocol_.multi_goal.period;
      const StateId goal = goals_[static_cast<std::size_t>(block % protocol_.multi_goal.goals)];
      if (!goal_world_ || goal_world_->first != goal) {
        const GridMap& map = env_.map();
        goal_world_.emplace(goal, Env(std::make_shared<const GridMap>(map.with_goal(map.cell(goal))), env_.config()));
      }
      return run_episode(goal_world_->second, learner, rng, cap, observers...);
    }
    return run_episode(env_, learner, rng, cap, observers...);
  }

 private:
  const Env& env_;
  ExperienceProtocol protocol_;
  std::vector<StateId> starts_;                        // random-starts: the non-terminal states
  std::vector<StateId> goals_;                         // multi-goal: the drawn list
  std::optional<std::pair<StateId, Env>> goal_world_;  // multi-goal: the world of the goal in force
  std::shared_ptr<std::vector<double>> counts_;        // explorer: N(s, a)
};

}  // namespace subgoal::detail
