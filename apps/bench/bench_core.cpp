// Per-step cost of the core: plain SARSA, SARSA with the free-energy source, and the per-episode
// Otsu + NMS post-processing; the large-map bar (docs/performance.md, "Large maps"): a 10^6-state
// open map against four-rooms, side by side, and the per-episode metrics on rooms-1e6. Run: build/apps/bench_core
// --benchmark_min_time=1
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdint>
#include <memory>
#include <vector>

#include "subgoal/benchmark_rooms.hpp"
#include "subgoal/episode.hpp"
#include "subgoal/experiment.hpp"
#include "subgoal/free_energy.hpp"
#include "subgoal/large_maps.hpp"
#include "subgoal/metrics.hpp"
#include "subgoal/postprocess.hpp"

namespace {

using namespace subgoal;

struct NoObserver {
  void on_episode_begin(StateId, const Sarsa&) {}
  void on_step(const Transition&, const Sarsa&) {}
  void on_episode_end(const EpisodeSummary&, const Sarsa&) {}
};

/// Observes like run_detection does, but without the per-episode post-processing, so the
/// benchmark isolates the per-step cost.
struct FreeEnergySteps {
  FreeEnergySource* source;
  void on_episode_begin(StateId s, const Sarsa& l) { source->begin_episode(s, l.view()); }
  void on_step(const Transition& t, const Sarsa& l) { source->observe(t, l.view()); }
  void on_episode_end(const EpisodeSummary&, const Sarsa&) {}
};

const char* room_name(int index) { return index == 0 ? "two-rooms-v1" : "four-rooms-v1"; }

void BM_PlainSarsa(benchmark::State& state) {
  auto map = std::make_shared<const GridMap>(load_benchmark_room(room_name(static_cast<int>(state.range(0)))));
  GridWorld env(map);
  Sarsa learner(env.num_states(), env.num_actions());
  Rng rng(1);
  NoObserver none;
  long long steps = 0;
  for (auto _ : state) {
    const EpisodeSummary s = run_episode(env, learner, rng, map->episode_cap(), none);
    steps += s.steps;
  }
  state.SetItemsProcessed(steps);
  state.SetLabel(map->name());
}
BENCHMARK(BM_PlainSarsa)->Arg(0)->Arg(1);

void BM_SarsaWithFreeEnergy(benchmark::State& state) {
  auto map = std::make_shared<const GridMap>(load_benchmark_room(room_name(static_cast<int>(state.range(0)))));
  GridWorld env(map);
  Sarsa learner(env.num_states(), env.num_actions());
  FreeEnergySource source(SourceContext{map, env.num_actions(), 1});
  FreeEnergySteps observer{&source};
  Rng rng(1);
  long long steps = 0;
  for (auto _ : state) {
    const EpisodeSummary s = run_episode(env, learner, rng, map->episode_cap(), observer);
    steps += s.steps;
  }
  state.SetItemsProcessed(steps);
  state.SetLabel(map->name());
}
BENCHMARK(BM_SarsaWithFreeEnergy)->Arg(0)->Arg(1);

void BM_FreeEnergyShortRuns(benchmark::State& state) {
  // The workload of `subgoal compare`: fresh 50-episode runs, so most steps come from the early,
  // still-learning episodes (wide, overlapping intervals), unlike BM_SarsaWithFreeEnergy, where one
  // learner runs for as many episodes as the timing needs and values settle.
  auto map = std::make_shared<const GridMap>(load_benchmark_room(room_name(static_cast<int>(state.range(0)))));
  GridWorld env(map);
  long long steps = 0;
  std::uint64_t seed = 1;
  for (auto _ : state) {
    Sarsa learner(env.num_states(), env.num_actions());
    FreeEnergySource source(SourceContext{map, env.num_actions(), 1});
    FreeEnergySteps observer{&source};
    Rng rng(seed++);
    for (int episode = 0; episode < 50; ++episode)
      steps += run_episode(env, learner, rng, map->episode_cap(), observer).steps;
  }
  state.SetItemsProcessed(steps);
  state.SetLabel(map->name());
}
BENCHMARK(BM_FreeEnergyShortRuns)->Arg(0)->Arg(1);

void BM_OtsuAndNms(benchmark::State& state) {
  // The model-change map of a 50-episode free-energy run, post-processed as after every episode.
  auto map = std::make_shared<const GridMap>(load_benchmark_room(room_name(static_cast<int>(state.range(0)))));
  GridWorld env(map);
  Sarsa learner(env.num_states(), env.num_actions());
  FreeEnergySource source(SourceContext{map, env.num_actions(), 1});
  SubgoalSource* sources[] = {&source};
  Rng rng(1);
  DetectionRunConfig config;
  config.episodes = 50;
  run_detection(env, learner, sources, config, rng);
  const auto scores = source.scores();
  PostprocessConfig post;
  for (auto _ : state) {
    Detection d = detect_subgoals(scores, map->cells(), map->rows(), map->cols(), post);
    benchmark::DoNotOptimize(d);
  }
  state.SetLabel(map->name());
}
BENCHMARK(BM_OtsuAndNms)->Arg(0)->Arg(1);

void BM_FreeEnergyKernel(benchmark::State& state) {
  // BM_FreeEnergyShortRuns (the `compare` workload: fresh 50-episode runs) with the kernel chosen
  // by the second argument (0: exact, the default; 1: fast, kernel=fast), so that the two kernels
  // are measured side by side in one run (docs/performance.md, "The fast kernel").
  auto map = std::make_shared<const GridMap>(load_benchmark_room(room_name(static_cast<int>(state.range(0)))));
  GridWorld env(map);
  FreeEnergyConfig config;
  config.kernel = state.range(1) == 0 ? FreeEnergyKernel::exact : FreeEnergyKernel::fast;
  long long steps = 0;
  std::uint64_t seed = 1;
  bool fast = false;
  for (auto _ : state) {
    Sarsa learner(env.num_states(), env.num_actions());
    FreeEnergySource source(SourceContext{map, env.num_actions(), 1}, config);
    fast = source.kernel() == FreeEnergyKernel::fast;
    FreeEnergySteps observer{&source};
    Rng rng(seed++);
    for (int episode = 0; episode < 50; ++episode)
      steps += run_episode(env, learner, rng, map->episode_cap(), observer).steps;
  }
  state.SetItemsProcessed(steps);
  state.SetLabel(map->name() + (fast ? " fast" : " exact"));
}
BENCHMARK(BM_FreeEnergyKernel)->Args({0, 0})->Args({0, 1})->Args({1, 0})->Args({1, 1});

// The large-map bar: fresh runs of 5 episodes (the map's cap, 500 steps for both maps) on
// four-rooms, the 10^6-state open and rooms maps, and the open maps of 10^4 and 10^5 states.
const char* scale_map_name(int index) {
  constexpr const char* names[] = {"four-rooms-v1", "open-1e6", "rooms-1e6", "open-1e4", "open-1e5"};
  return names[index];
}
std::shared_ptr<const GridMap> scale_map(int index) {
  static std::vector<std::shared_ptr<const GridMap>> maps(5);  // built once: 10^6-cell parses
  auto& m = maps[static_cast<std::size_t>(index)];
  if (!m) m = std::make_shared<const GridMap>(load_benchmark_room(scale_map_name(index)));
  return m;
}
constexpr int scale_episodes = 5;

void BM_ScaleFreeEnergySteps(benchmark::State& state) {
  // Per-step cost of SARSA + the free-energy source over fresh 5-episode runs; construction and
  // post-processing are outside the timing.
  const auto map = scale_map(static_cast<int>(state.range(0)));
  const GridWorld env(map);
  // source_bytes_per_state is that of the first iteration's run (seed 1), so the counter does not
  // depend on how many iterations --benchmark_min_time allows (it was the last run's, whose seed is
  // the iteration count; docs/result-format.md, "Free-energy memory").
  long long steps = 0;
  std::uint64_t seed = 1;
  std::size_t source_bytes = 0;
  for (auto _ : state) {
    state.PauseTiming();
    auto learner = std::make_unique<Sarsa>(env.num_states(), env.num_actions());
    auto source = std::make_unique<FreeEnergySource>(SourceContext{map, env.num_actions(), 1});
    FreeEnergySteps observer{source.get()};
    const bool first = seed == 1;
    Rng rng(seed++);
    state.ResumeTiming();
    for (int episode = 0; episode < scale_episodes; ++episode)
      steps += run_episode(env, *learner, rng, map->episode_cap(), observer).steps;
    state.PauseTiming();
    if (first) source_bytes = source->memory_bytes();
    learner.reset();
    source.reset();
    state.ResumeTiming();
  }
  state.SetItemsProcessed(steps);
  state.counters["source_bytes_per_state"] = static_cast<double>(source_bytes) / map->num_states();
  state.counters["states"] = map->num_states();
  state.SetLabel(map->name());
}
BENCHMARK(BM_ScaleFreeEnergySteps)->DenseRange(0, 4)->Unit(benchmark::kMicrosecond);

/// A free-energy source after a fresh 5-episode run on scale map `index` (the state the
/// post-processing benchmarks start from).
struct ScaleRun {
  explicit ScaleRun(int index)
      : map(scale_map(index)),
        env(map),
        learner(env.num_states(), env.num_actions()),
        source(SourceContext{map, env.num_actions(), 1}) {
    FreeEnergySteps observer{&source};
    Rng rng(1);
    for (int episode = 0; episode < scale_episodes; ++episode)
      run_episode(env, learner, rng, map->episode_cap(), observer);
  }
  std::shared_ptr<const GridMap> map;
  GridWorld env;
  Sarsa learner;
  FreeEnergySource source;
};

void BM_ScalePostprocess(benchmark::State& state) {
  // The source's end-of-episode post-processing (Otsu + NMS, sparse over the states that changed)
  // after a 5-episode run: one iteration is one end_episode().
  ScaleRun run(static_cast<int>(state.range(0)));
  const auto& map = run.map;
  FreeEnergySource& source = run.source;
  for (auto _ : state) {
    source.end_episode();
    benchmark::DoNotOptimize(source.subgoals().data());
  }
  state.counters["subgoals"] = static_cast<double>(source.subgoals().size());
  state.counters["changed_states"] = static_cast<double>(
      std::count_if(source.scores().begin(), source.scores().end(), [](double v) { return v > 0; }));
  state.SetLabel(map->name());
}
BENCHMARK(BM_ScalePostprocess)->DenseRange(0, 4);

void BM_ScalePostprocessDense(benchmark::State& state) {
  // The same scores through the dense detect_subgoals (what every episode cost before): O(states).
  ScaleRun run(static_cast<int>(state.range(0)));
  const auto& map = run.map;
  FreeEnergySource& source = run.source;
  for (auto _ : state) {
    Detection d = detect_subgoals(source.scores(), map->cells(), map->rows(), map->cols(), source.config().postprocess);
    benchmark::DoNotOptimize(d);
  }
  state.SetLabel(map->name());
}
BENCHMARK(BM_ScalePostprocessDense)->DenseRange(0, 4)->Unit(benchmark::kMicrosecond);

void BM_ScaleMetrics(benchmark::State& state) {
  // One episode's metrics (score_detection at tolerance 0 and 1, hits_any_doorway at 1, as
  // score_runs computes them) of the source's subgoals after a 5-episode run. Arg 1 = 0: against a
  // TruthIndex built once, as the runners do; 1: through the GroundTruth overloads, which build
  // the index on every call (O(|G| log |G|); rooms-1e6 has about 24,000 doorway cells).
  ScaleRun run(static_cast<int>(state.range(0)));
  const GroundTruth truth = GroundTruth::from(run.env);
  const TruthIndex index(truth);
  run.source.end_episode();
  std::vector<Cell> cells;
  for (StateId s : run.source.subgoals()) cells.push_back(run.map->cell(s));
  int correct = 0;
  for (auto _ : state) {
    if (state.range(1) == 0) {
      correct = score_detection(cells, index, 0).correct + score_detection(cells, index, 1).correct;
      benchmark::DoNotOptimize(hits_any_doorway(cells, index, 1));
    } else {
      correct = score_detection(cells, truth, 0).correct + score_detection(cells, truth, 1).correct;
      benchmark::DoNotOptimize(hits_any_doorway(cells, truth, 1));
    }
    benchmark::DoNotOptimize(correct);
  }
  std::size_t truth_cells = 0;
  for (const auto& group : truth.doorways) truth_cells += group.size();
  state.counters["detected"] = static_cast<double>(cells.size());
  state.counters["truth_cells"] = static_cast<double>(truth_cells);
  state.SetLabel(run.map->name());
}
BENCHMARK(BM_ScaleMetrics)->ArgsProduct({{0, 2}, {0, 1}});

}  // namespace

BENCHMARK_MAIN();
