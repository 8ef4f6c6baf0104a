#include "subgoal/study/benchmarks.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <utility>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "subgoal/error.hpp"
#include "subgoal/random.hpp"

namespace subgoal::options {

DownstreamConfig sutton_1999_config() {
  DownstreamConfig config;
  config.sources = {};
  config.include_primitives = true;
  config.include_oracle = true;
  config.learners = {LearnerKind::smdp_q_learning, LearnerKind::intra_option_q_learning};
  config.runs = 30;
  config.episodes = 200;
  config.world.slip = sutton_1999_slip;
  config.world.step_reward = 0.0;  // "rewards were zero on all state transitions" except into the goal
  config.world.goal_reward = 1.0;
  config.world.wall_reward = 0.0;
  config.build.construction = OptionConstruction::sutton_1999;
  config.build.initiation = InitiationKind::room;  // the paper's eight hallway options, two per room
  config.policy = PolicyMode::task_independent;    // the paper's hand-given shortest paths to the hallway
  config.oracle_on_model = true;                   // options given by hand: the map is known
  config.learner.sarsa.discount = 0.9;
  config.learner.sarsa.initial_q = 0.0;  // the paper's; also the pessimistic value of 0 per step
  config.initial_values = InitialValues::given;
  config.learner.sarsa.schedule.epsilon0 = 0.1;
  config.learner.sarsa.schedule.epsilon_decay = 0.0;
  config.learner.sarsa.schedule.min_epsilon = 0.0;
  config.learner.sarsa.schedule.learning_rate0 = 0.125;
  config.learner.sarsa.schedule.learning_rate_decay = 0.0;
  config.detection_task = false;
  config.transfer_goals = {sutton_1999_hallway_goal, sutton_1999_room_goal};
  config.seed = 1;
  return config;
}

namespace {
constexpr std::array<std::string_view, 4> regime_names = {"default", "goal-only", "step-cost", "sutton-1999"};
}

std::span<const std::string_view> training_regime_names() noexcept { return regime_names; }

TrainingRegime parse_training_regime(std::string_view name) {
  for (std::size_t i = 0; i < regime_names.size(); ++i)
    if (regime_names[i] == name) return static_cast<TrainingRegime>(i);
  throw ConfigError("regime",
                    fmt::format("'{}' is not allowed; choose one of: {}", name, fmt::join(regime_names, ", ")));
}

void apply_training_regime(DownstreamConfig& config, TrainingRegime regime) {
  // The rewards and learner settings of a whole configuration (the library's or the paper's).
  const auto take = [&config](const DownstreamConfig& from) {
    config.world.step_reward = from.world.step_reward;
    config.world.goal_reward = from.world.goal_reward;
    config.world.wall_reward = from.world.wall_reward;
    config.learner.sarsa = from.learner.sarsa;
    config.initial_values = from.initial_values;
  };
  Schedule& schedule = config.learner.sarsa.schedule;
  switch (regime) {
    case TrainingRegime::library_default:
      take(DownstreamConfig{});
      return;
    case TrainingRegime::sutton_1999:
      take(sutton_1999_config());
      return;
    case TrainingRegime::goal_only:
    case TrainingRegime::step_cost:
      break;
  }
  const bool cost = regime == TrainingRegime::step_cost;
  config.world.step_reward = cost ? -1.0 : 0.0;
  config.world.wall_reward = cost ? -1.0 : 0.0;
  config.world.goal_reward = cost ? 0.0 : 1.0;
  config.learner.sarsa.discount = 0.99;
  config.learner.sarsa.initial_q = 0.0;
  config.initial_values = InitialValues::given;
  schedule.learning_rate0 = 0.1;
  schedule.learning_rate_decay = 0.0;
  schedule.epsilon0 = 0.1;
  schedule.epsilon_decay = 0.0;
  schedule.min_epsilon = 0.0;
}

std::vector<Cell> goal_sweep_goals(const GridMap& map, int sample, std::uint64_t seed) {
  if (sample < 0) throw ConfigError("goal-sweep", fmt::format("{} is negative (0 = every free cell)", sample));
  std::vector<unsigned char> excluded(static_cast<std::size_t>(map.num_states()), 0);
  excluded[static_cast<std::size_t>(map.start())] = 1;
  excluded[static_cast<std::size_t>(map.goal())] = 1;
  for (const auto& jumps : {map.teleports(), map.transfers()})
    for (const Jump& j : jumps)
      if (auto s = map.state_at(j.from)) excluded[static_cast<std::size_t>(*s)] = 1;
  std::vector<StateId> ids;
  for (StateId s = 0; s < map.num_states(); ++s)
    if (!excluded[static_cast<std::size_t>(s)]) ids.push_back(s);
  if (sample > 0 && static_cast<std::size_t>(sample) < ids.size()) {
    Rng rng(seed);
    const int n = static_cast<int>(ids.size());
    for (int i = 0; i < sample; ++i)
      std::swap(ids[static_cast<std::size_t>(i)], ids[static_cast<std::size_t>(i + rng.below(n - i))]);
    ids.resize(static_cast<std::size_t>(sample));
    std::sort(ids.begin(), ids.end());
  }
  std::vector<Cell> goals;
  for (StateId s : ids) goals.push_back(map.cell(s));
  return goals;
}

bool options_beat_primitives(const Interval& options, const Interval& primitives) noexcept {
  return std::isfinite(options.hi) && std::isfinite(primitives.lo) && options.hi < primitives.lo;
}

std::vector<GoalSweepRow> summarize_goal_sweep(const DownstreamResult& result, std::span<const LearnerKind> learners) {
  if (std::find(result.configurations.begin(), result.configurations.end(), primitives_label) ==
      result.configurations.end())
    throw Error("summarize_goal_sweep: the result has no primitives configuration to compare with");
  std::vector<GoalSweepRow> rows;
  for (const std::string& label : result.configurations) {
    if (label == primitives_label) continue;
    for (LearnerKind kind : learners) {
      GoalSweepRow row;
      row.options_from = label;
      row.learner = kind;
      std::vector<double> outcomes;
      for (std::size_t task = 0; task < result.tasks.size(); ++task) {
        const ConfigurationResult* with = result.find(task, label, kind);
        const ConfigurationResult* without = result.find(task, primitives_label, kind);
        if (with == nullptr || without == nullptr) continue;
        const bool beat = options_beat_primitives(with->area, without->area);
        outcomes.push_back(beat ? 1.0 : 0.0);
        row.beats += beat ? 1 : 0;
        row.ratio.push_back(with->area.mean / without->area.mean);
      }
      row.goals = static_cast<int>(outcomes.size());
      row.share = proportion_interval(outcomes);
      std::vector<double> sorted = row.ratio;
      std::sort(sorted.begin(), sorted.end());
      const std::size_t m = sorted.size();
      row.median_ratio =
          m == 0 ? std::nan("") : (m % 2 == 1 ? sorted[m / 2] : 0.5 * (sorted[m / 2 - 1] + sorted[m / 2]));
      std::vector<double> logs;
      for (double v : row.ratio) logs.push_back(v > 0.0 && std::isfinite(v) ? std::log(v) : std::nan(""));
      const Interval log_mean = mean_interval(logs);
      row.geomean_ratio = {std::exp(log_mean.mean), std::exp(log_mean.lo), std::exp(log_mean.hi), log_mean.n};
      rows.push_back(std::move(row));
    }
  }
  return rows;
}

}  // namespace subgoal::options
