#pragma once
/// \file source.hpp
/// `SubgoalSource`: the plug-in interface every detector implements, and the registry that
/// creates sources by name at run time.

#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "subgoal/grid_map.hpp"
#include "subgoal/param_table.hpp"
#include "subgoal/postprocess.hpp"
#include "subgoal/sarsa.hpp"
#include "subgoal/transition_graph.hpp"
#include "subgoal/types.hpp"

namespace subgoal {

/// What a source knows about the environment it watches: its geometry, a seed for sources that
/// draw random numbers, and the map's ground truth. Only sources registered with
/// `SourceInfo::reads_ground_truth` (the oracle) may read the ground truth; every other source must
/// compute the same scores on a map without it (the conformance suite checks this).
///
/// The geometry is either a grid map (`map`), or, for an environment without grid coordinates, a
/// state graph (`graph`, from make_state_graph: every state a vertex, undirected) that replaces the
/// grid's neighbourhoods by hop balls. Exactly one of the two is set; `map` wins when both are.
struct SourceContext {
  std::shared_ptr<const GridMap> map;
  int num_actions = 4;
  std::uint64_t seed = 0;
  std::shared_ptr<const CompactGraph> graph = nullptr;  ///< the state graph when `map` is null
  /// When positive, the most distinct states the source will observe (observed_state_bound of the
  /// run; run_named_detection and check_source_selection with a run configuration set it). A source
  /// whose cost grows with the observed graph refuses, when created, a bound beyond what it can
  /// solve, so the run fails before its episodes and not after. 0 = unknown (a replayed log, Python).
  long long max_observed_states = 0;
  /// On a state graph whose environment knows its doorways (heading rooms: each doorway's cells
  /// under every heading), the ground-truth groups in state ids, for the sources that read the
  /// ground truth (the oracle); empty otherwise. Unused when `map` is set (the map's groups).
  std::vector<std::vector<StateId>> truth_groups{};
  int num_states() const noexcept { return map ? map->num_states() : graph->num_vertices(); }
};

/// A context for an environment given by its state graph (see state_graph.hpp) and its number of
/// actions. Throws ConfigError("edges", ...) when `graph` is not a state graph.
SourceContext graph_context(std::shared_ptr<const CompactGraph> graph, int num_actions, std::uint64_t seed = 0);

/// A per-state map a source exposes besides its score (e.g. the free-energy choice m*).
struct NamedMap {
  std::string name;
  std::vector<double> values;
};

/// A subgoal detector. It observes the experience stream the episode loop produces (and a read-only
/// view of the learner), keeps a per-state score map, and after every episode turns the scores into
/// subgoals (by default Otsu + NMS, shared by all sources).
///
/// The public functions check their preconditions and forward to the private `do_*` hooks.
class SubgoalSource {
 public:
  SubgoalSource(const SourceContext& context, PostprocessConfig postprocess);
  virtual ~SubgoalSource();
  SubgoalSource(const SubgoalSource&) = delete;
  SubgoalSource& operator=(const SubgoalSource&) = delete;

  /// An episode starts in `start`. Throws std::out_of_range for an invalid id.
  void begin_episode(StateId start, const QTableView& learner);
  /// One step of experience; `learner` is the learner after its update for this step.
  /// Throws std::out_of_range for invalid ids.
  void observe(const Transition& t, const QTableView& learner);
  /// Ends the episode and recomputes the subgoals.
  void end_episode();
  /// The per-state score map, size num_states(), all finite.
  std::span<const double> scores() const { return do_scores(); }
  /// Subgoals after the last `end_episode`, sorted by state id.
  const SubgoalList& subgoals() const noexcept { return detection_.subgoals; }
  /// The threshold the last post-processing used (Otsu's t), when defined.
  std::optional<double> threshold() const noexcept { return detection_.threshold; }
  /// Extra per-state maps for output and figures.
  std::vector<NamedMap> diagnostics() const { return do_diagnostics(); }
  /// Back to the freshly constructed state (as if no experience had been observed).
  void reset();
  /// The policy the agent can act by when this source drives behaviour (the paper's Figure 1:
  /// sampling from pi*(.|s, m*(s))), or an empty function for sources that offer none.
  Sarsa::Behaviour behaviour_policy() const { return do_behaviour_policy(); }

  int num_states() const noexcept { return context_.num_states(); }
  const SourceContext& context() const noexcept { return context_; }
  /// Whether the environment has a grid map (else only a state graph).
  bool has_map() const noexcept { return context_.map != nullptr; }
  /// The grid map. Throws ConfigError("map", ...) naming `what` the source needs it for when the
  /// context has only a state graph.
  const GridMap& map(std::string_view what = "its geometry") const;
  const PostprocessConfig& postprocess() const noexcept { return postprocess_; }

  // Loop-observer adapters, so a source can be passed straight to run_episode.
  template <class Learner>
  void on_episode_begin(StateId s, const Learner& learner) {
    begin_episode(s, learner.view());
  }
  template <class Learner>
  void on_step(const Transition& t, const Learner& learner) {
    observe(t, learner.view());
  }
  template <class Summary, class Learner>
  void on_episode_end(const Summary&, const Learner&) {
    end_episode();
  }

 protected:
  /// The shared post-processing applied to a score map, for sources overriding `do_detect`.
  Detection default_detection(std::span<const double> scores) const;

 private:
  virtual void do_begin_episode(StateId /*start*/, const QTableView& /*learner*/) {}
  virtual void do_observe(const Transition& t, const QTableView& learner) = 0;
  virtual void do_end_episode() {}
  virtual std::span<const double> do_scores() const = 0;
  /// Subgoals from the current scores; the default is Otsu + NMS over `scores()`.
  virtual Detection do_detect() const { return default_detection(scores()); }
  virtual std::vector<NamedMap> do_diagnostics() const { return {}; }
  virtual Sarsa::Behaviour do_behaviour_policy() const { return {}; }
  virtual void do_reset() = 0;

  SourceContext context_;
  PostprocessConfig postprocess_;
  Detection detection_;
};

/// Creates a source for an environment from its parameters. Throws ConfigError on bad parameters.
using SourceFactory = std::function<std::unique_ptr<SubgoalSource>(const SourceContext&, const ParamMap&)>;

/// One row of the registry table.
struct SourceInfo {
  std::string name;     ///< e.g. "free-energy"
  std::string summary;  ///< one line for `subgoal list`
  SourceFactory factory;
  /// The source reads the map's ground truth (oracle-type sources only).
  bool reads_ground_truth = false;
  /// The source's parameter table with its defaults (`subgoal list --params`, the docs tables);
  /// empty for a source registered without one.
  std::function<std::vector<ParamDescriptor>()> parameters = {};
};

/// Name -> factory table of sources. The CLI, the Python module and the benchmarks share one with
/// the core and the baseline sources (baselines::all_sources(), built once per process).
class SourceRegistry {
 public:
  /// Adds a source; throws Error when the name is taken.
  void add(SourceInfo info);
  /// Throws ConfigError("source", ...) listing the known names when `name` is unknown.
  const SourceInfo& find(std::string_view name) const;
  bool contains(std::string_view name) const noexcept;
  std::unique_ptr<SubgoalSource> create(std::string_view name, const SourceContext& context,
                                        const ParamMap& params = {}) const;
  const std::vector<SourceInfo>& entries() const noexcept { return entries_; }
  /// The registered names, in registration order.
  std::vector<std::string> names() const;

 private:
  std::vector<SourceInfo> entries_;
};

/// The fields of a registry row for a source built from a config with a parameter table
/// (param_table.hpp), named at the call site:
///
///     registry.add(table_source<MySource, MyConfig>({.name = "my-source", .summary = "one line"}));
template <class Config>
struct TableSourceRow {
  std::string name;                 ///< the source's name; also the prefix of its parameters ("my-source.KEY")
  std::string summary;              ///< one line for `subgoal list`
  Config defaults{};                ///< the values of the keys a run does not set (and the listing's defaults)
  bool reads_ground_truth = false;  ///< see SourceInfo::reads_ground_truth
};

/// The registry row of a source `Source(const SourceContext&, Config)` whose `Config` has a
/// parameter table (`visit`) and `validate()`: the factory reads a run's parameters with
/// `read_params(row.defaults, params, row.name)` (range-checked, unknown keys rejected), and the
/// listing (`subgoal list --params`, the docs tables) is `describe_params(row.defaults)`, so the
/// parameters a source reads and the ones it lists are the same table.
template <class Source, class Config>
SourceInfo table_source(TableSourceRow<Config> row) {
  SourceInfo info;
  info.name = row.name;
  info.summary = std::move(row.summary);
  info.reads_ground_truth = row.reads_ground_truth;
  info.factory = [name = row.name, defaults = row.defaults](const SourceContext& context,
                                                            const ParamMap& params) -> std::unique_ptr<SubgoalSource> {
    return std::make_unique<Source>(context, read_params(defaults, params, name));
  };
  info.parameters = [defaults = std::move(row.defaults)] { return describe_params(defaults); };
  return info;
}

}  // namespace subgoal
