#include "subgoal/study/replay.hpp"

#include <fmt/format.h>

#include "subgoal/error.hpp"

namespace subgoal {

SweepResult replay_detection(const SweepConfig& config, const SourceRegistry& registry, const ExperienceColumns& log) {
  if (config.maps.size() != 1) throw ConfigError("envs", "a replay of logged experience needs exactly one map");
  if (config.runs != 1) throw ConfigError("runs", "a replay of logged experience is one run (the log)");
  const auto& map = config.maps.front();
  validate_experience(log, map->num_states(), map->num_actions());
  const int episodes = count_episodes(log);
  if (episodes == 0) throw ExperienceError(0, "episode", "the log holds no transition");
  for (int c : config.checkpoints)
    if (c < 1 || c > episodes)
      throw ConfigError("checkpoints", fmt::format("{} is outside [1, {}] (the episodes in the log)", c, episodes));
  SourceContext context{map, map->num_actions(), config.seed};
  context.max_observed_states = count_observed_states(log, map->num_states());  // exact for a log
  std::vector<std::unique_ptr<SubgoalSource>> owned;
  std::vector<SubgoalSource*> sources;
  for (const std::string& name : config.sources) {
    const auto it = config.source_params.find(name);
    owned.push_back(registry.create(name, context, it == config.source_params.end() ? ParamMap{} : it->second));
    sources.push_back(owned.back().get());
  }
  ExperienceReplay replay(map->num_states(), map->num_actions(), sources, QSource::replayed_sarsa, config.run.sarsa);
  replay.replay(log);

  SweepResult out;
  RunResult run;
  run.seed = config.seed;
  for (std::size_t i = 0; i < log.size(); ++i) {
    if (i == 0 || log.episode[i] != log.episode[i - 1]) {
      run.episodes.emplace_back();
      run.epsilons.push_back(config.run.sarsa.schedule.epsilon(static_cast<int>(run.epsilons.size())));
    }
    EpisodeSummary& e = run.episodes.back();
    ++e.steps;
    e.total_reward += log.reward[i];
    e.terminated = log.terminated[i] != 0;
    e.truncated = log.truncated[i] != 0;
  }
  run.history = replay.history();
  for (SubgoalSource* src : sources) {
    const auto scores = src->scores();
    run.final_scores.emplace_back(scores.begin(), scores.end());
    run.diagnostics.push_back(src->diagnostics());
  }
  out.runs.push_back(std::move(run));

  // The metrics of run_sweep, for its one run.
  GridWorldConfig world;
  world.slip = 0.0;
  out.truths.push_back(GroundTruth::from(GridWorld(map, world)));
  std::vector<int> checkpoints = config.checkpoints;
  if (checkpoints.empty()) checkpoints.push_back(episodes);
  const RunResult* runs[1] = {&out.runs.front()};
  const TruthIndex truth(out.truths.front());
  for (int k = 0; k < static_cast<int>(sources.size()); ++k)
    for (int checkpoint : checkpoints) out.metrics.push_back(score_runs(*map, truth, runs, k, checkpoint));
  return out;
}

}  // namespace subgoal
