// Tutorial (docs/writing-a-source.md): write a SubgoalSource with a parameter table, register it,
// list its parameters, and compare it with the free-energy detector on the same experience.
#include <cstdio>
#include <memory>
#include <vector>

#include "subgoal/benchmark_rooms.hpp"
#include "subgoal/core_sources.hpp"
#include "subgoal/error.hpp"
#include "subgoal/param_table.hpp"
#include "subgoal/study/sweep.hpp"

namespace {

using namespace subgoal;

/// The source's parameters, each listed once in `visit`: the registry reads a run's
/// `--param entry-count.KEY=VALUE` through this table (typed, range-checked, unknown keys
/// rejected), validate() checks a config built in C++, and `subgoal list --params` shows it.
struct EntryCountConfig {
  bool count_bumps = false;         ///< also count the steps that stay in their state
  double decay = 1.0;               ///< counts are multiplied by this after every episode
  PostprocessConfig postprocess{};  ///< the shared keys nms-radius, nms and otsu

  template <class V>
  void visit(V& v) {
    v.boolean("count-bumps", count_bumps, "also count the steps that stay in their state (wall bumps)");
    v.real("decay", decay, ParamRange::closed(0, 1), "counts are multiplied by this after every episode");
    postprocess.visit(v);
  }
  void validate() const { check_params(*this); }
};

/// Scores a state by how many times the agent entered it from another state (by default wall
/// bumps and the teleport landing's own bumps do not count). The shared Otsu + NMS
/// post-processing turns the scores into subgoals; nothing else is needed.
class EntryCountSource final : public SubgoalSource {
 public:
  EntryCountSource(const SourceContext& context, EntryCountConfig config)
      : SubgoalSource(context, config.postprocess),
        config_(config),
        entries_(static_cast<std::size_t>(context.num_states()), 0.0) {
    config_.validate();
  }

 private:
  void do_observe(const Transition& t, const QTableView& /*learner*/) override {
    if (config_.count_bumps || t.next_state != t.state) entries_[static_cast<std::size_t>(t.next_state)] += 1.0;
  }
  void do_end_episode() override {
    for (double& e : entries_) e *= config_.decay;
  }
  std::span<const double> do_scores() const override { return entries_; }
  void do_reset() override { std::fill(entries_.begin(), entries_.end(), 0.0); }

  EntryCountConfig config_;
  std::vector<double> entries_;
};

}  // namespace

int main() {
  SourceRegistry registry;
  register_core_sources(registry);  // "free-energy"
  // One row, each field named: the factory and the parameter listing both come from the table.
  registry.add(table_source<EntryCountSource, EntryCountConfig>(
      {.name = "entry-count", .summary = "times a state is entered from another state"}));

  // The listing, as `subgoal list --params` prints a registered source's.
  std::printf("parameters of entry-count (--param entry-count.KEY=VALUE; shown with their defaults):\n%s\n",
              param_table_text(registry.find("entry-count").parameters()).c_str());
  // A misspelt key is an error, not a silently ignored setting.
  const auto map = std::make_shared<const GridMap>(load_benchmark_room("four-rooms"));
  try {
    registry.create("entry-count", SourceContext{map, map->num_actions(), 1}, {{"count-bump", "true"}});
  } catch (const ConfigError& e) {
    std::printf("%s\n\n", e.what());
  }

  SweepConfig sweep;
  sweep.maps = {map};
  sweep.sources = {"free-energy", "entry-count"};
  sweep.slips = {0.33};
  sweep.runs = 8;
  sweep.seed = 1;
  sweep.run.episodes = 30;
  sweep.threads = 2;  // any thread count gives the same numbers
  const SweepResult result = run_sweep(sweep, registry);

  std::printf("four-rooms, p = 0.33, 8 runs x 30 episodes: mean over runs\n");
  std::printf("%-12s %9s %9s %9s %9s\n", "source", "subgoals", "P@1", "R@1", "F1@1");
  for (const MetricRow& row : result.metrics)
    std::printf("%-12s %9.2f %9.2f %9.2f %9.2f\n", sweep.sources[row.source_index].c_str(), row.detected.mean,
                row.precision[1].mean, row.recall[1].mean, row.f1[1].mean);
  return 0;
}
