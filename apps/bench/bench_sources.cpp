// Per-step `observe` cost and per-episode `end_episode` cost of every registered source (the
// core's free-energy and all baselines) on four-rooms and on open 50 x 50 and 200 x 200 grids.
//
// Experience is recorded once per map from the library's episode loop (run_episode, SARSA with
// the default schedule, slip 0.33, seed 1, 10 episodes of at most 500 steps) and replayed into
// each source with a learner view that holds the recorded Q(s, a) after each update (all the
// free-energy source reads), so every source is timed on identical transitions.
//
//   observe/<map>/<source>:     one recorded episode per iteration (begin_episode + observe of
//                               every step, end_episode never called, so the per-episode work
//                               stays out); counters: `steps` = observe calls per iteration and
//                               `per_step` = CPU time per observe call.
//   end_episode/<map>/<source>: each iteration resets the source and replays all recorded episodes
//                               untimed, then times the last end_episode alone (graph
//                               rebuilds, eigen-solves, max-flow, Otsu + NMS). A fixed number of
//                               iterations (100; 20 on the 200 x 200 grid) keeps the untimed
//                               replay from dominating the run time.
#include <benchmark/benchmark.h>

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "subgoal/baselines/register.hpp"
#include "subgoal/benchmark_rooms.hpp"
#include "subgoal/episode.hpp"
#include "subgoal/grid_world.hpp"
#include "subgoal/sarsa.hpp"
#include "subgoal/source.hpp"

namespace {

using namespace subgoal;

struct Step {
  Transition transition;
  double q_after = 0.0;
  double epsilon = 0.0;
};
struct Episode {
  StateId start = 0;
  std::vector<Step> steps;
};

struct Recorder {
  std::vector<Episode>* out;
  template <class L>
  void on_episode_begin(StateId s, const L&) {
    out->push_back({s, {}});
  }
  template <class L>
  void on_step(const Transition& t, const L& learner) {
    out->back().steps.push_back({t, learner.q(t.state, t.action), learner.epsilon()});
  }
  template <class S, class L>
  void on_episode_end(const S&, const L&) {}
};

std::string open_grid_text(int rows, int cols) { return open_room_text(rows, cols); }

struct Workload {
  std::string name;
  std::shared_ptr<const GridMap> map;
  std::vector<Episode> episodes;
  std::size_t steps = 0;
  int visited = 0;  // distinct states in the recorded experience (the observed graph's size)
};

Workload make_workload(std::string name, GridMap grid) {
  Workload w;
  w.name = std::move(name);
  w.map = std::make_shared<const GridMap>(std::move(grid));
  const GridWorld env(w.map);
  Sarsa learner(env.num_states(), env.num_actions());
  Rng rng(1);
  Recorder recorder{&w.episodes};
  for (int e = 0; e < 10; ++e) run_episode(env, learner, rng, 500, recorder);
  std::vector<unsigned char> seen(static_cast<std::size_t>(w.map->num_states()), 0);
  for (const auto& e : w.episodes) {
    w.steps += e.steps.size();
    seen[static_cast<std::size_t>(e.start)] = 1;
    for (const auto& s : e.steps) seen[static_cast<std::size_t>(s.transition.next_state)] = 1;
  }
  for (unsigned char f : seen) w.visited += f;
  return w;
}

// Replays one episode into a source; `table` is the learner view's backing store.
void replay(SubgoalSource& source, const Episode& episode, std::vector<double>& table, bool end) {
  const int n = source.num_states();
  const int actions = source.context().num_actions;
  QTableView view{table.data(), n, actions, episode.steps.empty() ? 0.3 : episode.steps.front().epsilon};
  source.begin_episode(episode.start, view);
  for (const Step& step : episode.steps) {
    table[static_cast<std::size_t>(step.transition.state * actions + step.transition.action)] = step.q_after;
    view.epsilon = step.epsilon;
    source.observe(step.transition, view);
  }
  if (end) source.end_episode();
}

void bench_observe(benchmark::State& state, const Workload* w, const SourceRegistry* registry,
                   std::string source_name) {
  auto source = registry->create(source_name, SourceContext{w->map, w->map->num_actions(), 1});
  std::vector<double> table(static_cast<std::size_t>(w->map->num_states() * w->map->num_actions()), 0.0);
  std::size_t e = 0;
  std::size_t steps = 0;
  for (auto _ : state) {
    const Episode& episode = w->episodes[e];
    replay(*source, episode, table, false);
    steps += episode.steps.size();
    e = (e + 1) % w->episodes.size();
  }
  state.counters["steps"] = benchmark::Counter(static_cast<double>(steps), benchmark::Counter::kAvgIterations);
  // A rate counter is divided by the measured CPU time; inverted, it is seconds per observe call.
  state.counters["per_step"] =
      benchmark::Counter(static_cast<double>(steps), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["states"] = w->map->num_states();
  state.counters["visited"] = w->visited;
}

void bench_end_episode(benchmark::State& state, const Workload* w, const SourceRegistry* registry,
                       std::string source_name) {
  auto source = registry->create(source_name, SourceContext{w->map, w->map->num_actions(), 1});
  std::vector<double> table(static_cast<std::size_t>(w->map->num_states() * w->map->num_actions()), 0.0);
  for (auto _ : state) {
    // Untimed: the source sees all recorded episodes from a reset, so the timed end_episode does
    // the full per-episode work (sources that cache results for an unchanged graph cannot skip it).
    state.PauseTiming();
    source->reset();
    for (std::size_t e = 0; e + 1 < w->episodes.size(); ++e) replay(*source, w->episodes[e], table, false);
    replay(*source, w->episodes.back(), table, false);
    state.ResumeTiming();
    source->end_episode();
  }
  state.counters["states"] = w->map->num_states();
  state.counters["visited"] = w->visited;
}

}  // namespace

int main(int argc, char** argv) {
  static SourceRegistry registry;
  register_core_sources(registry);
  baselines::register_sources(registry);
  static std::vector<Workload> workloads;
  workloads.push_back(make_workload("four-rooms", load_benchmark_room("four-rooms")));
  workloads.push_back(make_workload("open-50x50", GridMap::parse(open_grid_text(50, 50), "<open 50x50>")));
  workloads.push_back(make_workload("open-200x200", GridMap::parse(open_grid_text(200, 200), "<open 200x200>")));
  for (const auto& w : workloads) {
    for (const auto& entry : registry.entries()) {
      benchmark::RegisterBenchmark(("observe/" + w.name + "/" + entry.name).c_str(), bench_observe, &w, &registry,
                                   entry.name)
          ->Unit(benchmark::kMicrosecond);
      benchmark::RegisterBenchmark(("end_episode/" + w.name + "/" + entry.name).c_str(), bench_end_episode, &w,
                                   &registry, entry.name)
          ->Unit(benchmark::kMicrosecond)
          ->Iterations(w.map->num_states() > 10000 ? 20 : 100);
    }
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
