// The cost of a detection run under each experience protocol (docs/performance.md, "Experience
// protocols and sources"): one 50-episode run of `subgoal compare`'s kind (run_named_detection,
// slip 0.33, the map's cap, seed 1 + the iteration) on four-rooms, with no source (the agent and
// the protocol alone) or with one registered source, so every protocol and every source is timed
// side by side in one process.
//
//   run/<protocol>/<source or none>: CPU time per run; counters `steps` = environment steps per
//                                   run (a protocol that rarely reaches the goal runs to the cap)
//                                   and `per_step` = CPU time per step.
#include <benchmark/benchmark.h>

#include <memory>
#include <string>
#include <vector>

#include "subgoal/baselines/register.hpp"
#include "subgoal/benchmark_rooms.hpp"
#include "subgoal/experience.hpp"
#include "subgoal/experiment.hpp"

namespace {

using namespace subgoal;

void register_runs() {
  static const auto map = std::make_shared<const GridMap>(load_benchmark_room("four-rooms"));
  static const World world = make_world(map);
  std::vector<std::string> sources = {""};
  for (const std::string& name : baselines::all_sources().names()) sources.push_back(name);
  for (const ExperienceInfo& info : experience_protocols()) {
    if (info.name == "logged") continue;  // a file, not a run
    for (const std::string& source : sources) {
      const std::string label = "run/" + info.name + "/" + (source.empty() ? "none" : source);
      benchmark::RegisterBenchmark(label.c_str(), [protocol = info.name, source](benchmark::State& state) {
        DetectionRunConfig config;
        config.experience = make_experience(protocol);
        std::vector<std::string> names;
        if (!source.empty()) names.push_back(source);
        std::uint64_t seed = 1;
        long long steps = 0;
        for (auto _ : state) {
          const NamedDetectionRun run = run_named_detection(world, baselines::all_sources(), names, {}, config, seed++);
          for (const EpisodeRecord& e : run.episodes) steps += e.summary.steps;
          benchmark::DoNotOptimize(run.episodes.data());
        }
        const double iterations = static_cast<double>(state.iterations());
        state.counters["steps"] = benchmark::Counter(static_cast<double>(steps) / iterations);
        state.counters["per_step"] =
            benchmark::Counter(static_cast<double>(steps), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
      })->Unit(benchmark::kMillisecond);
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  register_runs();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
