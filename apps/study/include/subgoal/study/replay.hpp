#pragma once
/// \file replay.hpp
/// Detection over logged experience (a transition log from any agent) reported exactly like a
/// sweep run, so `subgoal detect --transitions` and the Python batch path share the layout and
/// the metrics of `run_sweep`.

#include "subgoal/logged_experience.hpp"
#include "subgoal/study/sweep.hpp"

namespace subgoal {

/// A detection run over logged experience instead of a live agent, as one run of a sweep:
/// `config` names one map (the geometry and ground truth), the sources and their parameters, the
/// seed of the sources' context and the SARSA settings of the replayed learner
/// (`QSource::replayed_sarsa`); its runs must be 1, and its episode count and slips are ignored
/// (the log has its own episodes; `config.run.episodes` of the result's metrics is the log's).
/// The result has the layout and the metrics of `run_sweep` (one run, checkpoints as configured,
/// else the log's last episode), so the CLI reports both alike. Throws ConfigError / ExperienceError
/// before any work.
SweepResult replay_detection(const SweepConfig& config, const SourceRegistry& registry, const ExperienceColumns& log);

}  // namespace subgoal
