#include "subgoal/study/sweep.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "subgoal/error.hpp"
#include "subgoal/study/parallel.hpp"

namespace subgoal {

void SweepConfig::validate() const {
  if (maps.empty()) throw ConfigError("envs", "at least one environment is required");
  if (sources.empty()) throw ConfigError("sources", "at least one source is required");
  if (slips.empty()) throw ConfigError("slips", "at least one slip level is required");
  for (double p : slips) require_in_range("slip", p, 0.0, 1.0);
  if (runs < 1 || runs > 1'000'000) throw ConfigError("runs", fmt::format("{} is outside [1, 1000000]", runs));
  require_run_seeds(seed, runs);
  study::validate_threads(threads);
  run.validate();
  for (int c : checkpoints)
    if (c < 1 || c > run.episodes)
      throw ConfigError("checkpoints", fmt::format("{} is outside [1, {}] (the number of episodes)", c, run.episodes));
}

namespace {

RunResult execute_run(const SweepConfig& config, const SourceRegistry& registry, const World& map_world, int map_index,
                      int slip_index, int run) {
  RunResult result;
  result.map_index = map_index;
  result.slip_index = slip_index;
  result.run = run;
  result.seed = config.seed + static_cast<std::uint64_t>(run);
  const World env = with_slip(map_world, config.slips[static_cast<std::size_t>(slip_index)], config.start);
  const NamedDetectionRun detection =
      run_named_detection(env, registry, config.sources, config.source_params, config.run, result.seed);
  result.history.assign(detection.sources.size(), {});
  for (const EpisodeRecord& r : detection.episodes) {
    result.episodes.push_back(r.summary);
    result.epsilons.push_back(r.epsilon);
    for (std::size_t k = 0; k < detection.sources.size(); ++k) result.history[k].push_back(r.sources[k]);
  }
  for (const auto& src : detection.sources) {
    const auto scores = src->scores();
    result.final_scores.emplace_back(scores.begin(), scores.end());
    result.diagnostics.push_back(src->diagnostics());
  }
  return result;
}

}  // namespace

std::vector<Cell> subgoal_cells(const GridMap& map, const SubgoalList& list) {
  std::vector<Cell> cells;
  cells.reserve(list.size());
  for (StateId s : list) {
    const Cell c = state_cell(map, s);
    if (map.motion() == Motion::compass || std::find(cells.begin(), cells.end(), c) == cells.end()) cells.push_back(c);
  }
  return cells;
}

MetricRow score_runs(const GridMap& map, const TruthIndex& truth, std::span<const RunResult* const> runs,
                     int source_index, int checkpoint) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  MetricRow row;
  row.source_index = source_index;
  row.checkpoint = checkpoint;
  std::vector<double> precision[2], recall[2], f1[2], path[2], detected, latency, change, hit;
  int latency_count = 0;
  for (const RunResult* run : runs) {
    const auto& hist = run->history[static_cast<std::size_t>(source_index)];
    std::vector<std::vector<Cell>> cells;
    std::vector<SubgoalList> lists;
    for (int e = 0; e < checkpoint; ++e) {
      cells.push_back(subgoal_cells(map, hist[e].subgoals));
      lists.push_back(hist[e].subgoals);
    }
    for (int tol = 0; tol < 2; ++tol) {
      const DetectionScore s = score_detection(cells.back(), truth, tol);
      precision[tol].push_back(s.precision);
      recall[tol].push_back(s.recall);
      f1[tol].push_back(s.f1);
      path[tol].push_back(s.path_recall);
    }
    detected.push_back(static_cast<double>(cells.back().size()));
    const auto lat = detection_latency(cells, truth, 1);
    latency.push_back(lat ? *lat + 1.0 : nan);
    latency_count += lat.has_value();
    change.push_back(subgoal_change_rate(lists));
    hit.push_back(hits_any_doorway(cells.back(), truth, 1) ? 1.0 : 0.0);
  }
  for (int tol = 0; tol < 2; ++tol) {
    row.precision[tol] = mean_interval(precision[tol], unit_range);
    row.recall[tol] = mean_interval(recall[tol], unit_range);
    row.f1[tol] = mean_interval(f1[tol], unit_range);
    row.path_recall[tol] = mean_interval(path[tol], unit_range);
  }
  row.detected = mean_interval(detected, non_negative);
  // Latency is an episode number in [1, checkpoint].
  row.latency = mean_interval(latency, Range{1.0, static_cast<double>(checkpoint)});
  row.latency_defined = static_cast<double>(latency_count) / static_cast<double>(runs.size());
  row.change_rate = mean_interval(change, unit_range);
  row.hit = proportion_interval(hit);
  return row;
}

std::size_t sweep_task_count(const SweepConfig& config) {
  return config.maps.size() * config.slips.size() * static_cast<std::size_t>(config.runs);
}

namespace {
/// Task t in (map, slip, run) order.
struct TaskIndex {
  int map, slip, run;
};
TaskIndex task_index(const SweepConfig& config, std::size_t task) {
  const int num_slips = static_cast<int>(config.slips.size());
  const int t = static_cast<int>(task);
  return {t / (config.runs * num_slips), (t / config.runs) % num_slips, t % config.runs};
}
}  // namespace

bool run_result_fits(const SweepConfig& config, std::size_t task, const RunResult& run) {
  if (task >= sweep_task_count(config)) return false;
  const TaskIndex i = task_index(config, task);
  const std::size_t episodes = static_cast<std::size_t>(config.run.episodes);
  if (run.map_index != i.map || run.slip_index != i.slip || run.run != i.run ||
      run.seed != config.seed + static_cast<std::uint64_t>(i.run) || run.episodes.size() != episodes ||
      run.history.size() != config.sources.size() || run.final_scores.size() != config.sources.size())
    return false;
  const GridMap& map = *config.maps[static_cast<std::size_t>(i.map)];
  const auto states = static_cast<std::size_t>(world_num_states(map));
  for (std::size_t k = 0; k < config.sources.size(); ++k)
    if (run.history[k].size() != episodes || run.final_scores[k].size() != states) return false;
  return true;
}

std::vector<World> sweep_worlds(const SweepConfig& config) {
  std::vector<World> worlds;
  worlds.reserve(config.maps.size());
  for (const auto& map : config.maps) worlds.push_back(make_world(map));
  return worlds;
}

RunResult run_sweep_task(const SweepConfig& config, const SourceRegistry& registry, std::size_t task,
                         std::span<const World> worlds) {
  const TaskIndex i = task_index(config, task);
  return execute_run(config, registry, worlds[static_cast<std::size_t>(i.map)], i.map, i.slip, i.run);
}

SweepResult run_sweep(const SweepConfig& config, const SourceRegistry& registry, const ProgressCallback& progress) {
  config.validate();
  // Create each source once up front so bad names or parameters fail before any work starts.
  check_source_selection(registry, config.maps, config.sources, config.source_params, config.seed, &config.run);
  const std::size_t total = sweep_task_count(config);
  std::vector<RunResult> runs(total);
  study::ProgressReporter reporter(static_cast<long long>(total), progress);
  const std::vector<World> worlds = sweep_worlds(config);
  study::for_each_run(total, config.threads, [&](std::size_t task) {
    runs[task] = run_sweep_task(config, registry, task, worlds);
    reporter.add(1);
  });
  return score_sweep(config, std::move(runs));
}

SweepResult score_sweep(const SweepConfig& config, std::vector<RunResult> runs) {
  const int num_maps = static_cast<int>(config.maps.size());
  const int num_slips = static_cast<int>(config.slips.size());
  SweepResult out;
  out.runs = std::move(runs);
  // Metrics, in a fixed order.
  for (const auto& map : config.maps) {
    GridWorldConfig world;
    world.slip = 0.0;
    out.truths.push_back(GroundTruth::from(GridWorld(map, world)));
  }
  std::vector<int> checkpoints = config.checkpoints;
  if (checkpoints.empty()) checkpoints.push_back(config.run.episodes);
  for (int m = 0; m < num_maps; ++m) {
    const GridMap& map = *config.maps[static_cast<std::size_t>(m)];
    const TruthIndex truth(out.truths[static_cast<std::size_t>(m)]);
    for (int p = 0; p < num_slips; ++p) {
      for (int k = 0; k < static_cast<int>(config.sources.size()); ++k) {
        for (int checkpoint : checkpoints) {
          std::vector<const RunResult*> cell_runs;
          for (int r = 0; r < config.runs; ++r)
            cell_runs.push_back(&out.runs[static_cast<std::size_t>((m * num_slips + p) * config.runs + r)]);
          MetricRow row = score_runs(map, truth, cell_runs, k, checkpoint);
          row.map_index = m;
          row.slip_index = p;
          out.metrics.push_back(row);
        }
      }
    }
  }
  return out;
}

}  // namespace subgoal
