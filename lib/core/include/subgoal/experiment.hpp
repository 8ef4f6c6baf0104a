#pragma once
/// \file experiment.hpp
/// Detection runs: one learner, one experience stream, any number of sources watching it.

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <variant>
#include <vector>

#include "subgoal/episode.hpp"
#include "subgoal/experience.hpp"
#include "subgoal/grid_world.hpp"
#include "subgoal/heading_world.hpp"
#include "subgoal/sarsa.hpp"
#include "subgoal/source.hpp"
#include "subgoal/transition_graph.hpp"

namespace subgoal {

/// How the agent acts during a detection run.
enum class ActingMode {
  epsilon_greedy,  ///< epsilon-greedy over the main-space Q (the paper's experiments)
  free_energy,     ///< sample from pi*(.|s, m*(s)) of the run's first free-energy source (Figure 1)
};

/// Settings of one detection run.
struct DetectionRunConfig {
  int episodes = 50;  ///< >= 1
  int max_steps = 0;  ///< episode cap; 0 = the map's cap (or 100 when the map sets none)
  SarsaConfig sarsa{};
  ActingMode acting = ActingMode::epsilon_greedy;
  /// What experience the run produces (experience.hpp); `task` is the paper's.
  ExperienceProtocol experience{};
  /// Also throws ConfigError("experience", ...) when the protocol chooses the actions itself
  /// (random-walk, explorer) and `acting` asks for another behaviour.
  void validate() const;
};

/// One source's output after one episode.
struct SourceEpisode {
  SubgoalList subgoals;
  std::optional<double> threshold;
};

/// One episode of a detection run.
struct EpisodeRecord {
  EpisodeSummary summary;
  double epsilon = 0.0;                ///< behaviour epsilon during the episode
  std::vector<SourceEpisode> sources;  ///< in the order the sources were given
};

/// Progress in work units (episodes) done of the total; may be empty.
using ProgressCallback = std::function<void(long long done, long long total)>;

/// A plain observer of a detection run's experience stream (recorders, metric collectors): it sees
/// every episode start and transition, and nothing of the learner. Sources are not observers: they
/// are passed to `run_detection` apart, since they also get the learner's view.
class TransitionObserver {
 public:
  virtual ~TransitionObserver() = default;
  virtual void on_episode_begin(StateId /*start*/) {}
  virtual void on_step(const Transition& t) = 0;
  virtual void on_episode_end() {}
};

/// Records the experience stream: the counts of observed transitions (the graph options are built
/// on) and every transition in order (what option policies are learned from).
class ExperienceRecorder final : public TransitionObserver {
 public:
  explicit ExperienceRecorder(int num_states) : counts_(num_states) {}
  void on_step(const Transition& t) override {
    counts_.add(t.state, t.next_state);
    log_.push_back(t);
  }
  const TransitionCounts& counts() const noexcept { return counts_; }
  /// Every observed transition, in the order observed.
  const std::vector<Transition>& transitions() const noexcept { return log_; }

 private:
  TransitionCounts counts_;
  std::vector<Transition> log_;
};

/// What a detection run is fed besides its sources: how the agent acts (empty = the learner's
/// epsilon-greedy over Q), plain observers of the stream, and a progress callback.
struct DetectionHooks {
  Sarsa::Behaviour behaviour;
  std::span<TransitionObserver* const> observers;
  ProgressCallback progress;
};

/// Drives `learner` through `config.episodes` episodes of `env`, feeding every source and observer
/// the same transitions, and records each source's subgoals after each episode. The experience is
/// `config.experience`'s: its starts, goals and, for random-walk and explorer, its actions;
/// otherwise the agent acts by `hooks.behaviour` when given, else as `config.acting` says
/// (`acting_behaviour`). Throws ConfigError("experience", ...) when `hooks.behaviour` is given
/// with a protocol that chooses the actions. `config.sarsa`
/// is not used here (the learner carries its own); the learner keeps its tables afterwards.
/// Throws ConfigError when the acting mode needs a free-energy source and none is given.
std::vector<EpisodeRecord> run_detection(const GridWorld& env, Sarsa& learner, std::span<SubgoalSource* const> sources,
                                         const DetectionRunConfig& config, Rng& rng, const DetectionHooks& hooks = {});
/// The same on heading rooms (heading_world.hpp).
std::vector<EpisodeRecord> run_detection(const HeadingWorld& env, Sarsa& learner,
                                         std::span<SubgoalSource* const> sources, const DetectionRunConfig& config,
                                         Rng& rng, const DetectionHooks& hooks = {});

/// The environment of a map, as its motion says: its GridWorld (compass moves, state = cell) or
/// its HeadingWorld (turns and forward moves, state = cell x heading).
using World = std::variant<GridWorld, HeadingWorld>;
/// Builds the world of `map` under the map's motion. Throws as the world's constructor.
World make_world(std::shared_ptr<const GridMap> map, GridWorldConfig config = {});
/// The same world with another slip and start mode, sharing its tables (O(1)).
World with_slip(const World& world, double slip, StartMode start);
int num_states(const World& world) noexcept;
/// The number of states of `map`'s world without building it: its cells, times 4 under heading motion.
int world_num_states(const GridMap& map) noexcept;
/// The grid cell of a state of `map`'s world: the state's own cell, or under heading motion the
/// cell of (cell, heading). Precondition: 0 <= s < world_num_states(map).
Cell state_cell(const GridMap& map, StateId s) noexcept;
const GridMap& map_of(const World& world) noexcept;
/// The context sources are created with on `world`: the grid map, or under heading motion the
/// world's neighbourhood graph (the state-graph path).
SourceContext source_context(const World& world, std::uint64_t seed);

/// The behaviour policy the acting mode asks for: empty for epsilon-greedy; for
/// ActingMode::free_energy the policy of the first source that offers one
/// (`SubgoalSource::behaviour_policy`, the faithful free-energy source). Throws ConfigError when the
/// mode needs such a source and none is given.
Sarsa::Behaviour acting_behaviour(ActingMode acting, std::span<SubgoalSource* const> sources);

/// Source names with their optional parameters, as a study selects them.
using SourceParams = std::map<std::string, ParamMap, std::less<>>;

/// Checks a selection before any work: every name is registered and accepts its parameters on
/// every map (each source is created once, with max_observed_states from `run` when given), and no
/// parameters are given for a source that is not selected. Throws ConfigError naming the source or
/// parameter.
void check_source_selection(const SourceRegistry& registry, std::span<const std::shared_ptr<const GridMap>> maps,
                            std::span<const std::string> names, const SourceParams& params, std::uint64_t seed,
                            const DetectionRunConfig* run = nullptr);

/// The most distinct states a detection run with `config` can observe on `map`: an episode sees
/// its start and one state per step, so episodes x (cap + 1), and never more than the world's
/// states (the map's cells, times 4 under heading motion).
long long observed_state_bound(const GridMap& map, const DetectionRunConfig& config);

/// One detection run with named sources: its sources (after the last episode), learner and
/// per-episode records.
struct NamedDetectionRun {
  std::vector<std::unique_ptr<SubgoalSource>> sources;  ///< in the order of the names
  Sarsa learner;
  std::vector<EpisodeRecord> episodes;
};

/// The per-run setup every study shares: creates the named sources for `env` with SourceContext
/// seed = `seed`, a SARSA learner from `config.sarsa`, the generator `Rng(seed)`, resolves the
/// acting mode, and runs `run_detection` with the given observers.
NamedDetectionRun run_named_detection(const World& env, const SourceRegistry& registry,
                                      std::span<const std::string> names, const SourceParams& params,
                                      const DetectionRunConfig& config, std::uint64_t seed,
                                      std::span<TransitionObserver* const> observers = {});

/// The episode cap used for a map: its own `cap`, else 100; twice that under heading motion (a
/// turn costs a step).
int default_episode_cap(const GridMap& map);

}  // namespace subgoal
