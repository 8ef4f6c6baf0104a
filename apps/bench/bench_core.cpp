// Per-step cost of the core: plain SARSA, SARSA with the free-energy source, and the per-episode
// Otsu + NMS post-processing. Run: build/apps/bench_core --benchmark_min_time=1
#include <benchmark/benchmark.h>

#include <cstdint>
#include <memory>

#include "subgoal/benchmark_rooms.hpp"
#include "subgoal/episode.hpp"
#include "subgoal/experiment.hpp"
#include "subgoal/free_energy.hpp"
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

}  // namespace

BENCHMARK_MAIN();
