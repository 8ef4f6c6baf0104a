#include "subgoal/study/downstream.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <deque>
#include <limits>
#include <mutex>

#include <fmt/format.h>

#include "subgoal/episode.hpp"
#include "subgoal/error.hpp"
#include "subgoal/random.hpp"
#include "subgoal/study/parallel.hpp"

namespace subgoal::options {

OptionLearnerConfig default_training_learner() {
  OptionLearnerConfig config;
  config.sarsa.discount = 0.9;
  config.sarsa.initial_q = pessimistic_initial_q(GridWorldConfig{}, config.sarsa.discount);
  config.sarsa.schedule.learning_rate0 = 0.5;
  config.sarsa.schedule.learning_rate_decay = 0.0;
  config.sarsa.schedule.epsilon0 = 0.3;
  config.sarsa.schedule.epsilon_decay = 0.02;
  config.sarsa.schedule.min_epsilon = 0.01;
  return config;
}

double pessimistic_initial_q(const GridWorldConfig& world, double discount) {
  require_in_range("discount", discount, 0.0, 1.0);
  if (world.step_reward == 0.0) return 0.0;
  if (discount == 1.0)
    throw ConfigError("initial-q", fmt::format("pessimistic is infinite with discount 1 and step reward {} (the return "
                                               "of never reaching the goal is step-reward / (1 - discount)); give a "
                                               "number",
                                               world.step_reward));
  // A one-step backup r + gamma v must leave v unchanged bit for bit, or every visited action
  // would drift an ulp above or below the untried ones and break the ties the undirected
  // exploration relies on: take the nearest double (within 8 ulps) that is an exact fixed point.
  const double r = world.step_reward;
  const double v = r / (1.0 - discount);
  double below = v, above = v;
  for (int ulps = 0; ulps <= 8; ++ulps) {
    if (r + discount * above == above) return above;
    if (r + discount * below == below) return below;
    above = std::nextafter(above, std::numeric_limits<double>::infinity());
    below = std::nextafter(below, -std::numeric_limits<double>::infinity());
  }
  return v;
}

double DownstreamConfig::initial_q() const {
  return initial_values == InitialValues::pessimistic ? pessimistic_initial_q(world, learner.sarsa.discount)
                                                      : learner.sarsa.initial_q;
}

void DownstreamConfig::validate() const {
  require_run_seeds(seed, runs);
  for (const std::string& name : sources) {
    if (name == primitives_label || name == oracle_label)
      throw ConfigError("source", fmt::format("'{}' is a reserved configuration label, not a source", name));
    if (std::count(sources.begin(), sources.end(), name) > 1)
      throw ConfigError("source", fmt::format("'{}' is listed twice", name));
  }
  if (learners.empty()) throw ConfigError("learner", "at least one learner is needed");
  if (runs < 1 || runs > 100000) throw ConfigError("runs", fmt::format("{} is outside [1, 100000]", runs));
  if (episodes < 1 || episodes > 1'000'000)
    throw ConfigError("episodes", fmt::format("{} is outside [1, 1000000]", episodes));
  if (max_steps < 0 || max_steps > 100'000'000)
    throw ConfigError("max-steps", fmt::format("{} is outside [0, 100000000] (0 = the map's cap)", max_steps));
  detection.validate();
  world.validate();
  build.validate();
  learner.validate();
  if (transfer_tasks < 0 || transfer_tasks > 3)
    throw ConfigError("transfer", fmt::format("{} is outside [0, 3]", transfer_tasks));
  if (!(convergence_multiple >= 1.0 && convergence_multiple <= 1000.0))
    throw ConfigError("converged-within", fmt::format("{} is outside [1, 1000]", convergence_multiple));
  if (!(near_optimal_tolerance > 0.0 && near_optimal_tolerance <= 10.0))
    throw ConfigError("near-optimal-tolerance", fmt::format("{} is outside (0, 10]", near_optimal_tolerance));
  if (near_optimal_window < 1 || near_optimal_window > episodes)
    throw ConfigError("near-optimal-window",
                      fmt::format("{} is outside [1, {}] (the episode count)", near_optimal_window, episodes));
  study::validate_threads(threads);
  (void)initial_q();  // a pessimistic value must be finite
  if (!include_primitives && !include_oracle && sources.empty())
    throw ConfigError("source", "nothing to compare: no source, no primitives, no oracle");
}

const ConfigurationResult* DownstreamResult::find(std::size_t task, std::string_view options_from,
                                                  LearnerKind learner) const {
  for (const ConfigurationResult& r : results)
    if (r.task == task && r.options_from == options_from && r.learner == learner) return &r;
  return nullptr;
}

std::vector<Unconverged> unconverged(const DownstreamResult& result, const DownstreamConfig& config) {
  std::vector<Unconverged> out;
  for (const ConfigurationResult& c : result.results) {
    auto it = std::find_if(out.begin(), out.end(), [&](const Unconverged& u) {
      return u.options_from == c.options_from && u.learner == c.learner;
    });
    if (it == out.end()) {
      out.push_back({c.options_from, c.learner, 0, 0, 0, 0.0, 0.0});
      it = out.end() - 1;
    }
    const double optimal = result.tasks[c.task].converged_steps;
    ++it->of_tasks;
    if (!(c.final_steps.mean > config.convergence_multiple * optimal)) continue;
    const bool worse = it->tasks == 0 || c.final_steps.mean / optimal > it->worst_final / it->worst_optimal;
    ++it->tasks;
    if (worse) {
      it->worst = c.task;
      it->worst_final = c.final_steps.mean;
      it->worst_optimal = optimal;
    }
  }
  std::erase_if(out, [](const Unconverged& u) { return u.tasks == 0; });
  return out;
}

namespace {

/// Expected steps to the goal per state: the optimum over all policies (stochastic shortest path,
/// unit cost per step, to 1e-10), then, for epsilon > 0, the policy that is epsilon-greedy in those
/// values (greedy ties split evenly; exploration uniform over every action), evaluated exactly.
std::vector<double> expected_steps_per_state(const GridWorld& env, double epsilon) {
  const int n = env.num_states();
  const int na = env.num_actions();
  std::vector<std::vector<Outcome>> outcomes(static_cast<std::size_t>(n * na));
  for (StateId s = 0; s < n; ++s)
    for (ActionId a = 0; a < na; ++a) outcomes[static_cast<std::size_t>(s * na + a)] = env.outcomes(s, a);
  // States that can reach the goal at all; elsewhere the expected time is infinite.
  std::vector<unsigned char> reaches(static_cast<std::size_t>(n), 0);
  reaches[static_cast<std::size_t>(env.map().goal())] = 1;
  for (bool changed = true; changed;) {
    changed = false;
    for (StateId s = 0; s < n; ++s) {
      if (reaches[static_cast<std::size_t>(s)]) continue;
      for (ActionId a = 0; a < na && !reaches[static_cast<std::size_t>(s)]; ++a)
        for (const Outcome& o : outcomes[static_cast<std::size_t>(s * na + a)])
          if (o.probability > 0.0 && (o.terminated || reaches[static_cast<std::size_t>(o.next_state)])) {
            reaches[static_cast<std::size_t>(s)] = 1;
            changed = true;
            break;
          }
    }
  }
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> steps(static_cast<std::size_t>(n), 0.0);
  for (StateId s = 0; s < n; ++s)
    if (!reaches[static_cast<std::size_t>(s)]) steps[static_cast<std::size_t>(s)] = inf;
  const auto action_total = [&](const std::vector<double>& t, StateId s, ActionId a) {
    double total = 1.0;
    for (const Outcome& o : outcomes[static_cast<std::size_t>(s * na + a)])
      if (!o.terminated) total += o.probability * t[static_cast<std::size_t>(o.next_state)];
    return total;
  };
  // Stochastic shortest path, unit cost per step: T(s) = min_a 1 + sum_{s' not terminal} p T(s').
  for (int sweep = 0; sweep < 1'000'000; ++sweep) {
    double change = 0.0;
    for (StateId s = 0; s < n; ++s) {
      if (env.is_terminal(s) || !reaches[static_cast<std::size_t>(s)]) continue;
      double best = inf;
      for (ActionId a = 0; a < na; ++a) best = std::min(best, action_total(steps, s, a));
      if (std::isfinite(best)) change = std::max(change, std::abs(best - steps[static_cast<std::size_t>(s)]));
      steps[static_cast<std::size_t>(s)] = best;
    }
    if (change < 1e-10) break;
  }
  if (epsilon <= 0.0) return steps;
  // pi(a|s) = (1 - epsilon) [a greedy] / |greedy| + epsilon / A, evaluated from the optimum's table.
  std::vector<double> policy(static_cast<std::size_t>(n * na), 0.0);
  for (StateId s = 0; s < n; ++s) {
    if (!reaches[static_cast<std::size_t>(s)]) continue;
    double best = inf;
    for (ActionId a = 0; a < na; ++a) best = std::min(best, action_total(steps, s, a));
    int greedy = 0;
    for (ActionId a = 0; a < na; ++a) greedy += action_total(steps, s, a) <= best + 1e-9 ? 1 : 0;
    for (ActionId a = 0; a < na; ++a)
      policy[static_cast<std::size_t>(s * na + a)] =
          epsilon / na + (action_total(steps, s, a) <= best + 1e-9 ? (1.0 - epsilon) / greedy : 0.0);
  }
  std::vector<double> exploring = steps;
  for (int sweep = 0; sweep < 1'000'000; ++sweep) {
    double change = 0.0;
    for (StateId s = 0; s < n; ++s) {
      if (env.is_terminal(s) || !reaches[static_cast<std::size_t>(s)]) continue;
      double total = 0.0;
      for (ActionId a = 0; a < na; ++a)
        total += policy[static_cast<std::size_t>(s * na + a)] * action_total(exploring, s, a);
      change = std::max(change, std::abs(total - exploring[static_cast<std::size_t>(s)]));
      exploring[static_cast<std::size_t>(s)] = total;
    }
    if (change < 1e-10 || !std::isfinite(change)) break;
  }
  return exploring;
}

/// The mean of `steps` over the map's start (or its corner starts); throws when one is infinite.
double mean_over_starts(const GridWorld& env, const std::vector<double>& steps) {
  std::vector<StateId> starts;
  if (env.config().start == StartMode::random_corner && !env.corner_starts().empty())
    starts = env.corner_starts();
  else
    starts = {env.map().start()};
  double total = 0.0;
  for (StateId s : starts) {
    if (!std::isfinite(steps[static_cast<std::size_t>(s)]))
      throw Error(fmt::format("optimal_expected_steps: the goal of map '{}' cannot be reached surely from state {}",
                              env.map().name(), s));
    total += steps[static_cast<std::size_t>(s)];
  }
  return total / static_cast<double>(starts.size());
}

}  // namespace

double optimal_expected_steps(const GridWorld& env) { return mean_over_starts(env, expected_steps_per_state(env, 0)); }

double epsilon_greedy_expected_steps(const GridWorld& env, double epsilon) {
  require_in_range("epsilon", epsilon, 0.0, 1.0);
  return mean_over_starts(env, expected_steps_per_state(env, epsilon));
}

std::vector<Cell> default_transfer_goals(const GridMap& map, int count) {
  if (count < 0 || count > 3) throw ConfigError("transfer", fmt::format("{} is outside [0, 3]", count));
  std::vector<unsigned char> excluded(static_cast<std::size_t>(map.num_states()), 0);
  excluded[static_cast<std::size_t>(map.start())] = 1;
  excluded[static_cast<std::size_t>(map.goal())] = 1;
  for (const auto& group : map.bottleneck_groups())
    for (StateId s : group) excluded[static_cast<std::size_t>(s)] = 1;
  for (const auto& jumps : {map.teleports(), map.transfers()})
    for (const Jump& j : jumps)
      if (auto s = map.state_at(j.from)) excluded[static_cast<std::size_t>(*s)] = 1;
  const Cell anchors[3] = {{0, map.cols() - 1}, {map.rows() - 1, 0}, {map.rows() / 2, map.cols() / 2}};
  std::vector<Cell> goals;
  for (int i = 0; i < count; ++i) {
    StateId best = -1;
    int best_distance = std::numeric_limits<int>::max();
    for (StateId s = 0; s < map.num_states(); ++s) {
      if (excluded[static_cast<std::size_t>(s)]) continue;
      const Cell c = map.cell(s);
      const int d = std::abs(c.row - anchors[i].row) + std::abs(c.col - anchors[i].col);
      if (d < best_distance) {
        best_distance = d;
        best = s;
      }
    }
    if (best < 0) break;
    excluded[static_cast<std::size_t>(best)] = 1;
    goals.push_back(map.cell(best));
  }
  return goals;
}

double area_under_curve(std::span<const double> steps) noexcept {
  if (steps.empty()) return std::numeric_limits<double>::quiet_NaN();
  double total = 0.0;
  for (double s : steps) total += s;
  return total / static_cast<double>(steps.size());
}

std::optional<int> episodes_to_near_optimal(std::span<const double> steps, double optimal, double tolerance,
                                            int window) noexcept {
  const std::size_t w = static_cast<std::size_t>(window < 1 ? 1 : window);
  if (steps.size() < w) return std::nullopt;
  const double bound = (1.0 + tolerance) * optimal * static_cast<double>(w);
  double sum = 0.0;
  for (std::size_t e = 0; e < steps.size(); ++e) {
    sum += steps[e];
    if (e >= w) sum -= steps[e - w];
    if (e + 1 >= w && sum <= bound) return static_cast<int>(e + 1);
  }
  return std::nullopt;
}

namespace {

/// What one run's detection phase leaves for training.
struct RunData {
  std::vector<SubgoalList> detected;  // per source
  std::unique_ptr<ExperienceRecorder> experience;
};

/// A training job: one (task, configuration, learner) for one run.
struct Job {
  std::size_t result = 0;  // index into DownstreamResult::results
  int run = 0;
};

}  // namespace

void summarize_runs(DownstreamResult& result, const DownstreamConfig& config) {
  // Every episode takes at least one step.
  const int window = config.near_optimal_window;
  const Range at_least_one_step{1.0, std::numeric_limits<double>::infinity()};
  for (ConfigurationResult& r : result.results) {
    const double optimal = result.tasks[r.task].optimal_steps;
    const std::size_t runs = r.steps.size();
    std::vector<double> column(runs);
    r.curve.clear();
    r.curve.reserve(static_cast<std::size_t>(config.episodes));
    for (int e = 0; e < config.episodes; ++e) {
      for (std::size_t run = 0; run < runs; ++run) column[run] = r.steps[run][static_cast<std::size_t>(e)];
      r.curve.push_back(mean_interval(column, at_least_one_step));
    }
    std::vector<double> area, reach, final_steps;
    r.runs_near_optimal = 0;
    for (const std::vector<double>& curve : r.steps) {
      area.push_back(area_under_curve(curve));
      const auto e = episodes_to_near_optimal(curve, optimal, config.near_optimal_tolerance, window);
      reach.push_back(e ? static_cast<double>(*e) : std::numeric_limits<double>::quiet_NaN());
      r.runs_near_optimal += e ? 1 : 0;
      final_steps.push_back(area_under_curve(std::span<const double>(curve).last(static_cast<std::size_t>(window))));
    }
    r.area = mean_interval(area, at_least_one_step);
    r.episodes_to_near_optimal = mean_interval(reach, Range{1.0, static_cast<double>(config.episodes)});
    r.final_steps = mean_interval(final_steps, at_least_one_step);
  }
}

namespace {
/// Reports each finished episode of a detection run to the progress reporter, so a long run shows
/// progress while it runs rather than once at its end.
class EpisodeProgress final : public TransitionObserver {
 public:
  explicit EpisodeProgress(study::ProgressReporter& reporter) : reporter_(reporter) {}
  void on_step(const Transition&) override {}
  void on_episode_end() override { reporter_.add(1); }

 private:
  study::ProgressReporter& reporter_;
};
}  // namespace

DownstreamResult run_downstream(const GridMap& map, const SourceRegistry& registry, const DownstreamConfig& config,
                                const DownstreamProgress& progress) {
  config.validate();
  const double initial_q = config.initial_q();  // the same for every learner of every run
  const auto base_map = std::make_shared<const GridMap>(map);
  const GridWorld detection_world(base_map, config.world);
  const int n = detection_world.num_states();
  const int na = detection_world.num_actions();

  // Every source name must exist and accept its parameters: create each once before any work.
  const std::shared_ptr<const GridMap> maps[1] = {base_map};
  check_source_selection(registry, maps, config.sources, config.source_params, config.seed, &config.detection);

  DownstreamResult result;
  result.map_name = map.name();
  std::vector<GridWorld> worlds;
  if (config.detection_task) {
    worlds.push_back(detection_world);
    result.tasks.push_back({"detection", map.cell(map.goal()), false, 0.0});
  }
  const std::vector<Cell> goals =
      config.transfer_goals.empty() ? default_transfer_goals(map, config.transfer_tasks) : config.transfer_goals;
  for (Cell goal : goals) {
    if (goal == map.cell(map.goal()))
      throw ConfigError("transfer-goals", fmt::format("({}, {}) is the detection task's own goal", goal.row, goal.col));
    worlds.emplace_back(std::make_shared<const GridMap>(map.with_goal(goal)), config.world);
    result.tasks.push_back({fmt::format("transfer-r{}c{}", goal.row, goal.col), goal, true, 0.0});
  }
  if (worlds.empty()) throw ConfigError("transfer", "no task: enable the detection task or give transfer goals");
  // The converged reference: the optimal policy followed with the exploration the last episode has.
  const double final_epsilon = config.learner.sarsa.schedule.epsilon(config.episodes - 1);
  for (std::size_t k = 0; k < worlds.size(); ++k) {
    result.tasks[k].optimal_steps = optimal_expected_steps(worlds[k]);
    result.tasks[k].converged_steps = epsilon_greedy_expected_steps(worlds[k], final_epsilon);
  }
  std::vector<SubgoalList> task_oracle;
  std::vector<TransitionCounts> task_model;  // per task, when the ground truth is built on the model
  for (const GridWorld& w : worlds) {
    task_oracle.push_back(oracle_subgoals(w));
    if (config.oracle_on_model) task_model.push_back(model_transition_counts(w));
  }
  result.oracle = oracle_subgoals(detection_world);

  if (config.include_primitives) result.configurations.emplace_back(primitives_label);
  for (const std::string& name : config.sources) result.configurations.push_back(name);
  if (config.include_oracle) result.configurations.emplace_back(oracle_label);

  const int runs = config.runs;
  for (std::size_t k = 0; k < worlds.size(); ++k)
    for (const std::string& label : result.configurations)
      for (LearnerKind kind : config.learners) {
        ConfigurationResult r;
        r.task = k;
        r.options_from = label;
        r.learner = kind;
        r.steps.assign(static_cast<std::size_t>(runs), {});
        r.options_built.assign(static_cast<std::size_t>(runs), 0);
        result.results.push_back(std::move(r));
      }

  const bool needs_detection = !config.sources.empty() || config.include_oracle;
  const long long detection_units = needs_detection ? static_cast<long long>(runs) * config.detection.episodes : 0;
  const long long total = detection_units + static_cast<long long>(result.results.size()) * runs * config.episodes;
  study::ProgressReporter reporter(total, progress);

  // Phase 1: one detection run per run index, with every source and the experience recorder.
  std::vector<RunData> run_data(static_cast<std::size_t>(runs));
  if (needs_detection) {
    study::for_each_run(static_cast<std::size_t>(runs), config.threads, [&](std::size_t r) {
      RunData& data = run_data[r];
      data.experience = std::make_unique<ExperienceRecorder>(n);
      EpisodeProgress episodes(reporter);
      TransitionObserver* observers[2] = {data.experience.get(), &episodes};
      const NamedDetectionRun run = run_named_detection(detection_world, registry, config.sources, config.source_params,
                                                        config.detection, config.seed + r, observers);
      for (const auto& s : run.sources) data.detected.push_back(s->subgoals());
    });
  }
  for (const RunData& data : run_data) result.detected.push_back(data.detected);

  // Phase 2: every (result, run) training job, each with its own generator.
  std::vector<Job> jobs;
  for (std::size_t i = 0; i < result.results.size(); ++i)
    for (int r = 0; r < runs; ++r) jobs.push_back({i, r});
  study::for_each_run(jobs.size(), config.threads, [&](std::size_t j) {
    {
      const Job job = jobs[j];
      ConfigurationResult& out = result.results[job.result];
      const GridWorld& env = worlds[out.task];
      const RunData& data = run_data[static_cast<std::size_t>(job.run)];
      OptionSet set(n, na);
      std::optional<OptionPolicyLearner> values;
      if (out.options_from != primitives_label) {
        SubgoalList subgoals;
        if (out.options_from == oracle_label) {
          subgoals = task_oracle[out.task];
        } else {
          const auto it = std::find(config.sources.begin(), config.sources.end(), out.options_from);
          subgoals = data.detected[static_cast<std::size_t>(it - config.sources.begin())];
        }
        const bool on_model = config.oracle_on_model && out.options_from == oracle_label;
        const TransitionCounts& graph = on_model ? task_model[out.task] : data.experience->counts();
        set = build_options(subgoals, graph, env.map().goal(), na, config.build).options;
        // Learned policies go on learning online from the values they were learned with.
        if (config.policy == PolicyMode::learned)
          values = learn_option_policies(set, data.experience->transitions(), config.learner.option_policy);
        else if (config.policy == PolicyMode::planned)
          plan_option_policies(env, set, config.learner.option_policy);
        else
          plan_option_policies(TaskIndependentModel(env), set, config.learner.option_policy);
      }
      out.options_built[static_cast<std::size_t>(job.run)] = set.num_extended();
      OptionLearnerConfig learner_config = config.learner;
      learner_config.kind = out.learner;
      learner_config.sarsa.initial_q = initial_q;
      if (config.policy != PolicyMode::learned) learner_config.learn_option_policies = false;
      if (!values) values.emplace(set, learner_config.option_policy);
      OptionLearner agent(std::move(set), learner_config, std::move(*values));
      const std::uint64_t run_seed = config.seed + static_cast<std::uint64_t>(job.run);
      const auto learner_index = static_cast<std::uint64_t>(
          std::find(config.learners.begin(), config.learners.end(), out.learner) - config.learners.begin());
      Rng rng(derive_seed(derive_seed(run_seed, 1 + out.task), learner_index));
      const int cap = config.max_steps > 0 ? config.max_steps : default_episode_cap(env.map());
      std::vector<double>& steps = out.steps[static_cast<std::size_t>(job.run)];
      steps.reserve(static_cast<std::size_t>(config.episodes));
      for (int e = 0; e < config.episodes; ++e) {
        steps.push_back(run_episode(env, agent, rng, cap).steps);
        reporter.add(1);  // per episode: a long training run shows progress while it runs
      }
    }
  });

  // Phase 3: summaries over runs.
  summarize_runs(result, config);
  return result;
}

}  // namespace subgoal::options
