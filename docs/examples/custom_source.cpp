// Tutorial (docs/writing-a-source.md): write a SubgoalSource, register it, and compare it with the
// free-energy detector on the same experience.
#include <cstdio>
#include <memory>
#include <vector>

#include "subgoal/benchmark_rooms.hpp"
#include "subgoal/study/sweep.hpp"

namespace {

using namespace subgoal;

/// Scores a state by how many times the agent entered it from another state (wall bumps and the
/// teleport landing's own bumps do not count). The shared Otsu + NMS post-processing turns the
/// scores into subgoals; nothing else is needed.
class EntryCountSource final : public SubgoalSource {
 public:
  EntryCountSource(const SourceContext& context, PostprocessConfig post)
      : SubgoalSource(context, post), entries_(static_cast<std::size_t>(context.num_states()), 0.0) {}

 private:
  void do_observe(const Transition& t, const QTableView& /*learner*/) override {
    if (t.next_state != t.state) entries_[static_cast<std::size_t>(t.next_state)] += 1.0;
  }
  std::span<const double> do_scores() const override { return entries_; }
  void do_reset() override { std::fill(entries_.begin(), entries_.end(), 0.0); }

  std::vector<double> entries_;
};

}  // namespace

int main() {
  SourceRegistry registry;
  register_core_sources(registry);  // "free-energy"
  registry.add({"entry-count", "times a state is entered from another state",
                [](const SourceContext& context, const ParamMap& params) -> std::unique_ptr<SubgoalSource> {
                  ParamReader reader(params, "entry-count");
                  const PostprocessConfig post = read_postprocess(reader);  // nms-radius, nms, otsu
                  reader.finish();                                          // reject unknown keys
                  return std::make_unique<EntryCountSource>(context, post);
                }});

  SweepConfig sweep;
  sweep.maps = {std::make_shared<const GridMap>(load_benchmark_room("four-rooms"))};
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
