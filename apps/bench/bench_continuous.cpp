// Throughput of the continuous rooms: environment steps per second of the full loop (DQN
// learning + the Algorithm 2 detector) on one core, and of its parts.
//   bench_continuous --benchmark_filter=FullRun   (a 50-episode run, the paper's setting)
#include <benchmark/benchmark.h>

#include "subgoal/study/continuous_experiment.hpp"

using namespace subgoal;
using namespace subgoal::continuous;

namespace {

// One complete 50-episode run with the defaults (what `subgoal continuous --episodes 50` does per run).
void BM_FullRun50Episodes(benchmark::State& state) {
  ContinuousExperimentConfig config;
  config.episodes = 50;
  long long steps = 0;
  std::uint64_t seed = 1;
  for (auto _ : state) {
    config.seed = seed++;
    const ContinuousRunResult r = run_continuous_once(config, 0);
    steps += r.steps;
    benchmark::DoNotOptimize(r.events.data());
  }
  state.counters["steps/s"] = benchmark::Counter(static_cast<double>(steps), benchmark::Counter::kIsRate);
  state.counters["steps/run"] =
      benchmark::Counter(static_cast<double>(steps) / static_cast<double>(state.iterations()));
}
BENCHMARK(BM_FullRun50Episodes)->Unit(benchmark::kSecond)->Iterations(3)->UseRealTime();

// The learner alone: 50 episodes of DQN without the detector.
void BM_DqnOnly50Episodes(benchmark::State& state) {
  long long steps = 0;
  std::uint64_t seed = 1;
  for (auto _ : state) {
    const ContinuousRooms env;
    Dqn dqn(env.geometry(), DqnConfig{}, derive_seed(seed, 1));
    Rng rng(derive_seed(seed, 0));
    ++seed;
    for (int e = 0; e < 50; ++e) steps += run_episode(env, dqn, rng, 300).steps;
  }
  state.counters["steps/s"] = benchmark::Counter(static_cast<double>(steps), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_DqnOnly50Episodes)->Unit(benchmark::kSecond)->Iterations(3)->UseRealTime();

// One evaluation of m* (K = 8 neighbours, N = 20 dropout passes) with a full replay buffer.
void BM_DetectorEvaluate(benchmark::State& state) {
  const ContinuousRooms env;
  Dqn dqn(env.geometry(), DqnConfig{}, 3);
  Rng rng(4);
  for (int e = 0; e < 40; ++e) run_episode(env, dqn, rng, 300);
  ContinuousDetectorConfig dc;
  dc.dropout_passes = static_cast<int>(state.range(0));
  ContinuousModelChanges detector(env, dc, 5);
  Rng where(6);
  for (auto _ : state) {
    const Vec2 p{0.05 + 0.1 * where.below(10), 0.05 + 0.1 * where.below(10)};
    benchmark::DoNotOptimize(detector.evaluate(p, dqn).spaces.best);
  }
  state.counters["evaluations/s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_DetectorEvaluate)->Arg(20)->Arg(50)->Unit(benchmark::kMicrosecond);

// One DQN gradient step (batch 32, dropout masks, target pass).
void BM_DqnTrainStep(benchmark::State& state) {
  const ContinuousRooms env;
  DqnConfig cfg;
  cfg.learning_starts = 1000000;
  Dqn dqn(env.geometry(), cfg, 7);
  Rng rng(8);
  for (int e = 0; e < 10; ++e) run_episode(env, dqn, rng, 300);
  std::vector<int> slots(32);
  for (auto _ : state) {
    for (int& s : slots) s = rng.below(dqn.buffer().size());
    benchmark::DoNotOptimize(dqn.train_on(slots));
  }
}
BENCHMARK(BM_DqnTrainStep)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
