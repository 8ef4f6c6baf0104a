// `subgoal train`: the downstream comparison. For each room: detection runs with the chosen
// sources, options from each source's subgoals and from the ground truth, and each learner trained
// with primitives only and with each option set, on the detection task and on transfer tasks.
#include <algorithm>
#include <cmath>
#include <memory>
#include <ostream>
#include <sstream>

#include <fmt/format.h>
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "cli/checkpoint.hpp"
#include "cli/cmd_options.hpp"
#include "cli/command_run.hpp"
#include "cli/common.hpp"
#include "cli/figures.hpp"
#include "cli/mpi.hpp"
#include "cli/output_set.hpp"
#include "cli/report.hpp"
#include "cli/result_json.hpp"
#include "cli/validate.hpp"
#include "subgoal/benchmark_rooms.hpp"
#include "subgoal/error.hpp"
#include "subgoal/io.hpp"
#include "subgoal/options.hpp"
#include "subgoal/study/benchmarks.hpp"
#include "subgoal/study/downstream.hpp"

namespace subgoal::cli {
namespace {

using namespace subgoal::options;

/// `subgoal train`'s flags. The numeric settings are members of the DownstreamConfig that runs,
/// so their defaults are the library's and the manifest records what ran.
struct TrainOptions {
  DownstreamConfig config;
  std::string envs = "four-rooms";
  std::vector<std::string> maps;
  std::string sources = "free-energy";
  std::string learners = std::string(learner_name(DownstreamConfig{}.learners.front()));
  std::string schedule = "default";
  std::string experience = "task";
  std::vector<std::string> experience_params;
  std::string construction = std::string(option_construction_name(OptionBuildConfig{}.construction));
  std::string initiation = std::string(initiation_kind_name(OptionBuildConfig{}.initiation));
  std::string policy = std::string(policy_mode_name(DownstreamConfig{}.policy));
  std::string initial_q = "pessimistic";  // a number or "pessimistic" (step-reward / (1 - discount))
  std::string transfer_goals;
  bool no_detection_task = false;
  std::vector<std::string> params;
  std::string use = std::string(option_use_name(OptionUse::actions));
  bool interrupt = false;
  std::string preset;      // "" or sutton-1999 (docs/sutton-1999.md)
  std::string regime;      // "" or a training_regime_names() entry (docs/when-options-help.md)
  std::string goal_sweep;  // "" (off), "all" or a sample size N (docs/goal-sweep.md)
  OutputFlags output;
  bool resume = false;

  template <class V>
  void visit(V& v) {
    v.text("envs", envs, envs_flag_help);
    v.texts("map", maps, "a map file (repeatable)");
    v.text("sources", sources, "sources whose subgoals become options (comma-separated, all, or none)");
    v.text("learner", learners,
           "learners: intra-option-sarsa, intra-option-q, smdp-sarsa, smdp-q (comma-separated, or all)");
    v.integer("runs", config.runs, ParamRange::closed(1, 100'000), "independent runs; run r uses seed + r");
    v.integer("episodes", config.episodes, ParamRange::closed(1, 1'000'000), "training episodes per task");
    v.integer("max-steps", config.max_steps, ParamRange::closed(0, 100'000'000),
              "training episode cap (0 = the map's cap)");
    v.seed("seed", config.seed, "base seed");
    v.integer("detection-episodes", config.detection.episodes, ParamRange::closed(1, 10'000'000),
              "episodes of each detection run");
    v.choice("schedule", schedule, schedule_names(), "detection SARSA schedule preset");
    v.real("detection-discount", config.detection.sarsa.discount, ParamRange::closed(0, 1), "detection SARSA discount");
    v.choice("detection-experience", experience, experience_names(),
             "experience protocol of the detection runs (as compare --experience; docs/experience.md)");
    v.texts("detection-experience-param", experience_params, "its parameter KEY=VALUE; repeatable");
    v.real("slip", config.world.slip, ParamRange::closed(0, 1), "probability p that an action fails");
    v.real("step-reward", config.world.step_reward, ParamRange::closed(-1e12, 1e12), "reward of an ordinary step");
    v.real("goal-reward", config.world.goal_reward, ParamRange::closed(-1e12, 1e12),
           "reward of the step into the goal");
    v.real("wall-reward", config.world.wall_reward, ParamRange::closed(-1e12, 1e12), "reward of a wall bump");
    v.choice("construction", construction, {"sutton-1999", "goal-excluding"},
             "option construction: sutton-1999 (options ignore the goal) or goal-excluding");
    v.choice("initiation", initiation, {"region", "nearest", "room"},
             "initiation sets: region, nearest (k states) or room (one option per room and subgoal)");
    v.integer("k", config.build.nearest_k, ParamRange::closed(1, 100'000), "k of --initiation nearest");
    v.choice("option-policy", policy, {"learned", "planned", "task-independent"},
             "learned (from experience), planned (exact for each task, fixed) or task-independent (planned on the "
             "map's dynamics, blind to the goal, fixed)");
    v.choice("option-use", use, {"actions", "exploration", "options-only"},
             "how learners use options: actions (beside the primitives), exploration (only in exploratory picks) or "
             "options-only (primitives only where no option starts)");
    v.boolean("ground-truth-on-model", config.oracle_on_model,
              "build the ground-truth options on the map's model graph (known map) instead of the detection run's "
              "observed graph");
    v.flag("interrupt", interrupt, "interrupt an option when choosing afresh is worth more (Sutton et al. 1999, 6)");
    v.real("discount", config.learner.sarsa.discount, ParamRange::closed(0, 1), "learner discount gamma");
    Schedule& schedule_of_learner = config.learner.sarsa.schedule;
    v.real("learning-rate", schedule_of_learner.learning_rate0, ParamRange::closed(1e-12, 1), "learner step size lr0");
    v.real("learning-rate-decay", schedule_of_learner.learning_rate_decay, ParamRange::closed(0, 1e6),
           "d in lr0 / (1 + d t)");
    v.real("epsilon", schedule_of_learner.epsilon0, ParamRange::closed(0, 1), "initial exploration rate");
    v.real("epsilon-decay", schedule_of_learner.epsilon_decay, ParamRange::closed(0, 1e6),
           "per-episode exponential decay rate of epsilon");
    v.real("min-epsilon", schedule_of_learner.min_epsilon, ParamRange::closed(0, 1), "floor of epsilon");
    v.text("initial-q", initial_q,
           "initial Q of every (state, option): a number in [-1e12, 1e12], or pessimistic = step-reward / (1 - "
           "discount), the return of never reaching the goal");
    v.integer("transfer", config.transfer_tasks, ParamRange::closed(0, 3), "number of automatic transfer goals");
    v.text("transfer-goals", transfer_goals, "explicit transfer goals ROW,COL;ROW,COL (one environment)");
    v.flag("no-detection-task", no_detection_task, "train on the transfer tasks only");
    v.real("tolerance", config.near_optimal_tolerance, ParamRange::open_closed(0, 10),
           "near-optimal tolerance (0.1 = within 10%)");
    v.real("converged-within", config.convergence_multiple, ParamRange::closed(1, 1000),
           "warn when a learner's mean over the last --window episodes is above this multiple of the optimal "
           "expected steps");
    v.integer("window", config.near_optimal_window, ParamRange::closed(1, 1'000'000),
              "moving-average window of the near-optimal test, at most --episodes");
    v.texts("param", params,
            "source parameter SOURCE.KEY=VALUE (KEY=VALUE with one source); repeatable; the keys: subgoal list "
            "--params SOURCE");
    v.text("preset", preset, "named task family: sutton-1999 (the 1999 rooms benchmark; explicit flags override it)");
    v.text("regime", regime,
           "rewards and learner settings: default, goal-only, step-cost or sutton-1999 (docs/when-options-help.md; "
           "explicit flags override it)");
    v.text("goal-sweep", goal_sweep,
           "every free cell as the goal (all) or a seeded sample of N cells in [1, 100000]; prints the per-source "
           "summary");
    output.visit(v);
    v.flag("resume", resume,
           "continue a killed run with the same arguments: completed environments are loaded, not redone");
  }
};

/// "r,c;r,c" -> cells.
std::vector<Cell> parse_cells(const std::string& text) {
  std::vector<Cell> cells;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ';')) {
    if (item.empty()) continue;
    Cell c;
    char comma = 0;
    std::stringstream cell(item);
    if (!(cell >> c.row >> comma >> c.col) || comma != ',' || !cell.eof())
      throw ConfigError("transfer-goals",
                        fmt::format("'{}' is not a cell ROW,COL (the list reads ROW,COL;ROW,COL)", item));
    for (const Cell other : cells)
      if (other == c)
        throw ConfigError("transfer-goals",
                          fmt::format("({},{}) is listed twice (each goal may appear once)", c.row, c.col));
    cells.push_back(c);
  }
  return cells;
}

nlohmann::json number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

std::string fmt_interval(const Interval& i, int digits = 1) { return interval_text(i, digits); }

/// The rewards and learner settings of `p` (a preset's or a regime's), each unless its flag was given.
void apply_regime_fields(TrainOptions& o, const CLI::App& sub, const DownstreamConfig& p) {
  DownstreamConfig& c = o.config;
  const auto unset = [&](const char* flag) { return sub.count(flag) == 0; };
  if (unset("--step-reward")) c.world.step_reward = p.world.step_reward;
  if (unset("--goal-reward")) c.world.goal_reward = p.world.goal_reward;
  if (unset("--wall-reward")) c.world.wall_reward = p.world.wall_reward;
  const Schedule& sch = p.learner.sarsa.schedule;
  Schedule& to = c.learner.sarsa.schedule;
  if (unset("--discount")) c.learner.sarsa.discount = p.learner.sarsa.discount;
  if (unset("--learning-rate")) to.learning_rate0 = sch.learning_rate0;
  if (unset("--learning-rate-decay")) to.learning_rate_decay = sch.learning_rate_decay;
  if (unset("--epsilon")) to.epsilon0 = sch.epsilon0;
  if (unset("--epsilon-decay")) to.epsilon_decay = sch.epsilon_decay;
  if (unset("--min-epsilon")) to.min_epsilon = sch.min_epsilon;
  if (unset("--initial-q"))
    o.initial_q = p.initial_values == InitialValues::pessimistic ? std::string("pessimistic")
                                                                 : fmt::format("{}", p.learner.sarsa.initial_q);
}

/// `--preset sutton-1999`: every setting of `sutton_1999_config()` that the command line does not
/// give explicitly (an explicit flag wins, so the paper's task stays one flag away from variants);
/// then `--regime`, whose rewards and learner settings replace the preset's.
void apply_preset(TrainOptions& o, const CLI::App& sub) {
  const auto unset = [&](const char* flag) { return sub.count(flag) == 0; };
  if (!o.preset.empty()) {
    if (o.preset != "sutton-1999")
      throw ConfigError("preset", fmt::format("'{}' is not allowed; choose one of: sutton-1999", o.preset));
    const DownstreamConfig p = sutton_1999_config();
    DownstreamConfig& c = o.config;
    if (unset("--envs")) o.envs = "four-rooms";
    if (unset("--sources")) o.sources = "none";
    if (unset("--learner")) {
      o.learners.clear();
      for (LearnerKind k : p.learners) o.learners += (o.learners.empty() ? "" : ",") + std::string(learner_name(k));
    }
    if (unset("--runs")) c.runs = p.runs;
    if (unset("--episodes")) c.episodes = p.episodes;
    if (unset("--slip")) c.world.slip = p.world.slip;
    if (unset("--construction")) o.construction = std::string(option_construction_name(p.build.construction));
    if (unset("--initiation")) o.initiation = std::string(initiation_kind_name(p.build.initiation));
    if (unset("--option-policy")) o.policy = std::string(policy_mode_name(p.policy));
    if (unset("--ground-truth-on-model")) c.oracle_on_model = p.oracle_on_model;
    if (o.regime.empty()) apply_regime_fields(o, sub, p);
    if (unset("--no-detection-task")) o.no_detection_task = !p.detection_task;
    if (unset("--transfer-goals") && unset("--goal-sweep")) {
      o.transfer_goals.clear();
      for (Cell cell : p.transfer_goals)
        o.transfer_goals += fmt::format("{}{},{}", o.transfer_goals.empty() ? "" : ";", cell.row, cell.col);
    }
  }
  if (!o.regime.empty()) {
    DownstreamConfig p;
    apply_training_regime(p, parse_training_regime(o.regime));
    apply_regime_fields(o, sub, p);
  }
}

/// `--initial-q` other than "pessimistic": one finite number.
double parse_initial_q(const std::string& text) {
  const std::string allowed = "allowed: pessimistic, or one number in [-1e12, 1e12]";
  if (text.find(',') != std::string::npos)
    throw ConfigError("initial-q", fmt::format("'{}' is a list ({})", escape_for_message(text), allowed));
  try {
    return parse_real_list("initial-q", text, -1e12, 1e12).front();
  } catch (const ConfigError&) {
    throw ConfigError("initial-q", fmt::format("'{}' is not allowed ({})", escape_for_message(text), allowed));
  }
}

/// `--goal-sweep`: "" -> -1 (off), "all" -> 0, N >= 1 -> N.
int parse_goal_sweep(const std::string& text) {
  if (text.empty()) return -1;
  if (text == "all") return 0;
  std::size_t used = 0;
  int n = 0;
  try {
    n = std::stoi(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || n < 1 || n > 100000)
    throw ConfigError("goal-sweep", fmt::format("'{}' is neither 'all' nor a cell count in [1, 100000]", text));
  return n;
}

/// A parsed and checked `train`: the comparison's configuration and the goals of each map.
struct TrainPlan {
  DownstreamConfig config;
  std::vector<std::shared_ptr<const GridMap>> maps;
  std::vector<std::vector<Cell>> map_goals;  ///< per map: the sweep's goals, or the explicit ones
  int sweep = -1;                            ///< parse_goal_sweep: -1 off, 0 all, N a sample
  long long total = 0;                       ///< progress units (episodes) of the whole command
  std::vector<figures::Format> figure_formats;
};

/// Reads the string flags into the configuration; everything is checked before any work or output.
TrainPlan plan_train(const TrainOptions& o) {
  TrainPlan plan;
  // The same names as `compare --envs` (built-in rooms and rooms-v1 generated maps), one parser.
  plan.maps = load_env_list(o.envs);
  for (const std::string& file : o.maps) plan.maps.push_back(load_map_file(file));
  check_map_names(plan.maps);
  for (const auto& map : plan.maps) require_compass_motion(*map, "train");
  if (plan.maps.empty()) throw ConfigError("envs", "no environment: give --envs NAMES and/or --map FILE");
  DownstreamConfig& config = plan.config = o.config;
  if (o.sources != "none") config.sources = expand_list("sources", o.sources, options_detail::registered_sources());
  config.learners.clear();
  {
    std::vector<std::string> names(learner_names().begin(), learner_names().end());
    for (const std::string& name : expand_list("learner", o.learners, names))
      config.learners.push_back(parse_learner(name));
  }
  plan.figure_formats = figures::parse_formats(o.output.figure_format);
  config.source_params = options_detail::source_params(o.params, config.sources);
  config.threads = o.output.threads;
  config.detection.sarsa.schedule = Schedule::preset(o.schedule);
  config.detection.experience = parse_experience(o.experience, o.experience_params, "detection-experience-param");
  config.build.construction = parse_option_construction(o.construction);
  config.build.initiation = parse_initiation_kind(o.initiation);
  config.policy = parse_policy_mode(o.policy);
  config.learner.use = parse_option_use(o.use);
  config.learner.interrupt = o.interrupt;
  config.initial_values = o.initial_q == "pessimistic" ? InitialValues::pessimistic : InitialValues::given;
  if (config.initial_values == InitialValues::given) config.learner.sarsa.initial_q = parse_initial_q(o.initial_q);
  config.transfer_goals = parse_cells(o.transfer_goals);
  config.detection_task = !o.no_detection_task;
  plan.sweep = parse_goal_sweep(o.goal_sweep);
  if (plan.sweep >= 0 && !o.transfer_goals.empty())
    throw ConfigError("goal-sweep", "--goal-sweep chooses the goals itself: drop --transfer-goals");
  // The goals of each map: the sweep's cells (the map's own goal is the detection task), or config's.
  for (const auto& map : plan.maps)
    plan.map_goals.push_back(plan.sweep >= 0 ? goal_sweep_goals(*map, plan.sweep, config.seed) : config.transfer_goals);
  config.validate();
  if (!config.transfer_goals.empty() && plan.maps.size() > 1)
    throw ConfigError("transfer-goals", "explicit transfer goals need exactly one environment");
  // Tasks per map, checked now (a bad goal is a usage error, before any work).
  for (std::size_t m = 0; m < plan.maps.size(); ++m) {
    const auto& map = plan.maps[m];
    std::size_t tasks = config.detection_task ? 1 : 0;
    if (plan.map_goals[m].empty()) tasks += default_transfer_goals(*map, config.transfer_tasks).size();
    for (Cell goal : plan.map_goals[m]) {
      (void)map->with_goal(goal);
      ++tasks;
    }
    if (tasks == 0) throw ConfigError("transfer", "no task: keep the detection task or give transfer tasks");
    const long long configurations = 2 + static_cast<long long>(config.sources.size());
    plan.total += static_cast<long long>(config.runs) * config.detection.episodes +
                  static_cast<long long>(tasks) * configurations * static_cast<long long>(config.learners.size()) *
                      config.runs * config.episodes;
  }
  check_source_selection(all_sources(), std::span(plan.maps.data(), plan.maps.size()), config.sources,
                         config.source_params, config.seed, &config.detection);
  return plan;
}

/// Map `m`'s comparison: the configuration with that map's goals.
DownstreamConfig map_config(const TrainPlan& plan, std::size_t m) {
  DownstreamConfig config = plan.config;
  config.transfer_goals = plan.map_goals[m];
  return config;
}

/// Under mpirun: this rank's block of the runs of every environment, joined on rank 0
/// (docs/mpi.md). Returns nothing on the other ranks.
std::optional<std::vector<DownstreamResult>> train_distributed(const TrainPlan& plan, ProgressBar& bar) {
  const auto [first, last] = mpi::owned_block(static_cast<std::size_t>(plan.config.runs));
  // total is linear in runs
  const long long share = plan.total / plan.config.runs * static_cast<long long>(last - first);
  long long offset = 0;
  std::vector<std::pair<std::size_t, nlohmann::json>> units;
  for (std::size_t m = 0; m < plan.maps.size() && last > first; ++m) {
    long long seen = 0;
    const DownstreamResult block =
        run_downstream(*plan.maps[m], all_sources(), mpi::run_block(map_config(plan, m), first, last - first),
                       [&bar, &seen, offset, share](long long done, long long) {
                         seen = done;
                         bar.update(offset + done, share);
                       });
    offset += seen;
    units.emplace_back(m, downstream_result_to_json(block));
  }
  const std::vector<std::pair<std::size_t, nlohmann::json>> all = mpi::gather_units(units);
  if (!mpi::is_root()) return std::nullopt;
  std::vector<std::vector<DownstreamResult>> blocks(plan.maps.size());  // per map, in rank (= run) order
  for (const auto& unit : all) blocks.at(unit.first).push_back(downstream_result_from_json(unit.second));
  std::vector<DownstreamResult> results;
  for (std::size_t m = 0; m < plan.maps.size(); ++m)
    results.push_back(mpi::merge_run_blocks(std::move(blocks[m]), map_config(plan, m)));
  return results;
}

/// A stored unit is trusted only when it is environment `m`'s comparison (not another unit copied over it).
std::optional<DownstreamResult> stored_comparison(const TrainPlan& plan, std::size_t m, const nlohmann::json& stored) {
  std::optional<DownstreamResult> unit;
  try {
    unit = downstream_result_from_json(stored);
  } catch (const std::exception&) {
    return std::nullopt;
  }
  const auto runs = static_cast<std::size_t>(plan.config.runs);
  if (unit->map_name == plan.maps[m]->name() && !unit->results.empty() && unit->detected.size() == runs &&
      std::all_of(unit->results.begin(), unit->results.end(),
                  [&](const ConfigurationResult& c) { return c.steps.size() == runs; }))
    return unit;
  return std::nullopt;
}

/// One process: each environment's comparison, stored as soon as it completes (`--resume` redoes none).
std::vector<DownstreamResult> train_local(const TrainPlan& plan, CommandRun& run, std::ostream& err) {
  std::vector<DownstreamResult> results;
  long long offset = 0;
  Checkpoints* checkpoints = run.checkpoints();
  for (std::size_t m = 0; m < plan.maps.size(); ++m) {
    if (const auto stored = checkpoints ? checkpoints->load(m) : std::nullopt) {
      if (auto unit = stored_comparison(plan, m, *stored)) {
        results.push_back(std::move(*unit));
        continue;
      }
      checkpoints->reject(m);
      err << fmt::format("note: the stored unit {} is not the comparison of environment '{}'; recomputed\n", m,
                         plan.maps[m]->name());
    }
    long long seen = 0;
    results.push_back(run_downstream(*plan.maps[m], all_sources(), map_config(plan, m), [&](long long done, long long) {
      seen = done;
      run.progress().update(offset + done, plan.total);
    }));
    offset += seen;
    if (checkpoints) checkpoints->save(m, downstream_result_to_json(results.back()));
  }
  return results;
}

/// The configuration object of results.json and the manifest, written from the configuration that ran.
nlohmann::json train_config_json(const TrainPlan& plan, const TrainOptions& o) {
  const DownstreamConfig& config = plan.config;
  const Schedule& sch = config.learner.sarsa.schedule;
  nlohmann::json config_json = {
      {"envs", nlohmann::json::array()},
      {"sources", config.sources},
      {"source_params", source_params_json(config.source_params)},
      {"learners", nlohmann::json::array()},
      {"runs", config.runs},
      {"run_seeds",
       "seed + r for run r (detection as `subgoal detect`); training streams derive_seed(derive_seed(seed + r, 1 + "
       "task), learner)"},
      {"seed", config.seed},
      {"episodes", config.episodes},
      {"max_steps", config.max_steps},
      {"detection",
       {{"episodes", config.detection.episodes},
        {"schedule", o.schedule},  // the preset Schedule::preset(schedule) made config.detection's schedule
        {"discount", config.detection.sarsa.discount}}},

      {"world",
       {{"slip", config.world.slip},
        {"step_reward", config.world.step_reward},
        {"goal_reward", config.world.goal_reward},
        {"wall_reward", config.world.wall_reward}}},
      {"options",
       {{"construction", std::string(option_construction_name(config.build.construction))},
        {"initiation", std::string(initiation_kind_name(config.build.initiation))},
        {"k", config.build.nearest_k},
        {"policy", std::string(policy_mode_name(config.policy))},
        {"use", std::string(option_use_name(config.learner.use))},
        {"ground_truth_on_model", config.oracle_on_model},
        {"interrupt", config.learner.interrupt},
        {"option_discount", config.learner.option_policy.discount},
        {"option_learning_rate", config.learner.option_policy.learning_rate},
        {"replay_passes", config.learner.option_policy.replay_passes}}},
      {"learner",
       {{"discount", config.learner.sarsa.discount},
        {"initial_q", config.initial_q()},
        {"initial_q_from", config.initial_values == InitialValues::pessimistic ? "pessimistic" : "given"},
        {"learning_rate0", sch.learning_rate0},
        {"learning_rate_decay", sch.learning_rate_decay},
        {"epsilon0", sch.epsilon0},
        {"epsilon_decay", sch.epsilon_decay},
        {"min_epsilon", sch.min_epsilon}}},
      {"near_optimal", {{"tolerance", config.near_optimal_tolerance}, {"window", config.near_optimal_window}}},
      {"converged_within", config.convergence_multiple},
      {"regime", o.regime},
      {"transfer", config.transfer_tasks},
      {"preset", o.preset},
      {"goal_sweep", o.goal_sweep},
      {"transfer_goals", nlohmann::json::array()},
      {"detection_task", config.detection_task}};
  for (const auto& map : plan.maps) config_json["envs"].push_back(map_config_json(*map));
  for (LearnerKind k : config.learners) config_json["learners"].push_back(std::string(learner_name(k)));
  for (Cell c : config.transfer_goals) config_json["transfer_goals"].push_back({c.row, c.col});
  // Absent for `task`, as in compare's results.
  if (config.detection.experience.kind != ExperienceKind::task)
    config_json["detection"]["experience"] = {{"name", experience_name(config.detection.experience.kind)},
                                              {"params", experience_params(config.detection.experience)}};
  return config_json;
}

/// What `train` reports: results.json, the CSV files, the console text, the figures and report.html.
struct TrainReport {
  nlohmann::json doc;
  std::vector<std::vector<std::string>> csv = {{"env", "task", "goal_row", "goal_col", "optimal_steps", "options_from",
                                                "learner", "options_mean", "auc_mean", "auc_lo", "auc_hi",
                                                "episodes_to_near_optimal_mean", "episodes_to_near_optimal_lo",
                                                "episodes_to_near_optimal_hi", "runs_near_optimal", "runs",
                                                "final_steps_mean", "final_steps_lo", "final_steps_hi"}};
  std::vector<std::vector<std::string>> curves_csv = {
      {"env", "task", "options_from", "learner", "episode", "mean", "lo", "hi"}};
  std::vector<std::vector<std::string>> sweep_csv = {{"env", "options_from", "learner", "goals", "beats", "share",
                                                      "share_lo", "share_hi", "median_ratio", "geomean_ratio",
                                                      "geomean_ratio_lo", "geomean_ratio_hi"}};
  std::string table;
  std::vector<std::vector<figures::Figure>> curve_figures;  // [room][page]; none for a goal sweep
  struct SweepMap {
    std::size_t room;
    std::string stem;
    figures::Figure figure;
  };
  std::vector<SweepMap> sweep_maps;
  Report report;
};

/// Room `m`'s per-(task, configuration, learner) rows: into the room's JSON, both CSV files and
/// the console table rows.
std::vector<std::vector<std::string>> room_rows(const TrainPlan& plan, const DownstreamResult& r, nlohmann::json& ej,
                                                TrainReport& out) {
  const DownstreamConfig& config = plan.config;
  std::vector<std::vector<std::string>> rows = {
      {"task", "options from", "learner", "options", "steps/episode (AUC) [95%]",
       fmt::format("episodes to {:.0f}% of optimal", 100 * config.near_optimal_tolerance),
       fmt::format("last {} episodes", config.near_optimal_window)}};
  for (const ConfigurationResult& c : r.results) {
    const TaskInfo& t = r.tasks[c.task];
    std::vector<double> built(c.options_built.begin(), c.options_built.end());
    const Interval options = mean_interval(built, non_negative);
    nlohmann::json curve = {
        {"mean", nlohmann::json::array()}, {"lo", nlohmann::json::array()}, {"hi", nlohmann::json::array()}};
    for (std::size_t e = 0; e < c.curve.size(); ++e) {
      curve["mean"].push_back(number(c.curve[e].mean));
      curve["lo"].push_back(number(c.curve[e].lo));
      curve["hi"].push_back(number(c.curve[e].hi));
      out.curves_csv.push_back({r.map_name, t.name, c.options_from, std::string(learner_name(c.learner)),
                                std::to_string(e + 1), fmt::format("{:.6g}", c.curve[e].mean),
                                fmt::format("{:.6g}", c.curve[e].lo), fmt::format("{:.6g}", c.curve[e].hi)});
    }
    ej["results"].push_back({{"task", t.name},
                             {"options_from", c.options_from},
                             {"learner", std::string(learner_name(c.learner))},
                             {"options_built", c.options_built},
                             {"area_under_curve", interval_json(c.area)},
                             {"episodes_to_near_optimal", interval_json(c.episodes_to_near_optimal)},
                             {"runs_near_optimal", c.runs_near_optimal},
                             {"final_steps", interval_json(c.final_steps)},
                             {"curve", curve},
                             {"steps", c.steps}});
    auto num = [](double v) { return std::isfinite(v) ? fmt::format("{:.6g}", v) : std::string(); };
    out.csv.push_back({r.map_name, t.name, std::to_string(t.goal.row), std::to_string(t.goal.col), num(t.optimal_steps),
                       c.options_from, std::string(learner_name(c.learner)), num(options.mean), num(c.area.mean),
                       num(c.area.lo), num(c.area.hi), num(c.episodes_to_near_optimal.mean),
                       num(c.episodes_to_near_optimal.lo), num(c.episodes_to_near_optimal.hi),
                       std::to_string(c.runs_near_optimal), std::to_string(config.runs), num(c.final_steps.mean),
                       num(c.final_steps.lo), num(c.final_steps.hi)});
    rows.push_back(
        {fmt::format("{} ({},{})", t.name, t.goal.row, t.goal.col), c.options_from,
         std::string(learner_name(c.learner)), fmt::format("{:.1f}", options.mean), fmt_interval(c.area),
         fmt::format("{} ({}/{} runs)", fmt_interval(c.episodes_to_near_optimal), c.runs_near_optimal, config.runs),
         fmt_interval(c.final_steps)});
  }
  return rows;
}

/// The training setting in one line: what a versus-primitives result holds under.
std::string setting_text(const TrainPlan& plan, const TrainOptions& o) {
  const DownstreamConfig& c = plan.config;
  const Schedule& sch = c.learner.sarsa.schedule;
  const std::string epsilon = sch.epsilon_decay == 0.0
                                  ? fmt::format("epsilon {:g}", sch.epsilon0)
                                  : fmt::format("epsilon {:g} decaying to {:g}", sch.epsilon0, sch.min_epsilon);
  return fmt::format(
      "{}rewards {:g} per step, {:g} at the goal, {:g} per bump; slip {:g}; gamma {:g}, step size {:g}, {}, initial Q "
      "{:g}; options used as {}{}",
      o.regime.empty() ? "" : "regime " + o.regime + ": ", c.world.step_reward, c.world.goal_reward,
      c.world.wall_reward, c.world.slip, c.learner.sarsa.discount, sch.learning_rate0, epsilon, c.initial_q(),
      option_use_name(c.learner.use), c.learner.interrupt ? ", interrupted" : "");
}

/// The learners that have not converged (`unconverged`): into the room's JSON, and one warning line
/// each under its tables, since a gain over such a learner is not a result.
void add_convergence_warnings(const TrainPlan& plan, const DownstreamResult& r, nlohmann::json& ej, TrainReport& out) {
  const DownstreamConfig& config = plan.config;
  ej["unconverged"] = nlohmann::json::array();
  for (const Unconverged& u : unconverged(r, config)) {
    const std::string learner(learner_name(u.learner));
    const TaskInfo& worst = r.tasks[u.worst];
    ej["unconverged"].push_back({{"options_from", u.options_from},
                                 {"learner", learner},
                                 {"tasks", u.tasks},
                                 {"of_tasks", u.of_tasks},
                                 {"worst_task", worst.name},
                                 {"worst_final_steps", u.worst_final},
                                 {"worst_converged_steps", u.worst_optimal}});
    out.table += fmt::format(
        "warning: {} with {} has not converged at {} of {} tasks: its last {} episodes average more than {:g} x the "
        "expected steps of the optimal policy explored at its final epsilon (worst: {}, {:.1f} against {:.1f}); a gain "
        "over it is not a result\n",
        u.options_from, learner, u.tasks, u.of_tasks, config.near_optimal_window, config.convergence_multiple,
        worst.name, u.worst_final, u.worst_optimal);
  }
  if (!ej["unconverged"].empty()) out.table += "\n";
}

/// A goal sweep's summary replaces the per-task table (one row per goal would be unreadable).
void add_sweep_summary(const TrainPlan& plan, std::size_t m, const DownstreamResult& r, nlohmann::json& ej,
                       TrainReport& out) {
  const DownstreamConfig& config = plan.config;
  const GridMap& map = *plan.maps[m];
  const std::vector<GoalSweepRow> summary = summarize_goal_sweep(r, config.learners);
  std::vector<std::vector<std::string>> sweep_rows = {{"options from", "learner", "goals", "beat primitives",
                                                       "share [95% Wilson]", "median ratio", "geo-mean ratio [95%]"}};
  ej["goal_sweep"] = nlohmann::json::array();
  for (const GoalSweepRow& row : summary) {
    const std::string learner(learner_name(row.learner));
    sweep_rows.push_back({row.options_from, learner, std::to_string(row.goals), std::to_string(row.beats),
                          interval_text(row.share, 2), fmt::format("{:.3f}", row.median_ratio),
                          interval_text(row.geomean_ratio, 3)});
    out.sweep_csv.push_back({r.map_name, row.options_from, learner, std::to_string(row.goals),
                             std::to_string(row.beats), fmt::format("{:.6g}", row.share.mean),
                             fmt::format("{:.6g}", row.share.lo), fmt::format("{:.6g}", row.share.hi),
                             fmt::format("{:.6g}", row.median_ratio), fmt::format("{:.6g}", row.geomean_ratio.mean),
                             fmt::format("{:.6g}", row.geomean_ratio.lo), fmt::format("{:.6g}", row.geomean_ratio.hi)});
    nlohmann::json ratios = nlohmann::json::array();
    for (double v : row.ratio) ratios.push_back(number(v));
    ej["goal_sweep"].push_back({{"options_from", row.options_from},
                                {"learner", learner},
                                {"goals", row.goals},
                                {"beats", row.beats},
                                {"share", interval_json(row.share)},
                                {"median_ratio", number(row.median_ratio)},
                                {"geomean_ratio", interval_json(row.geomean_ratio)},
                                {"ratio", ratios}});
    // log2 of the ratio per goal cell (0 = as fast as primitives, -1 = twice as fast; NaN = not a goal
    // of the sweep): on a log scale a halving and a doubling look alike.
    std::vector<double> cells(static_cast<std::size_t>(map.num_states()), std::nan(""));
    for (std::size_t t = 0; t < r.tasks.size() && t < row.ratio.size(); ++t)
      if (auto s = map.state_at(r.tasks[t].goal)) cells[static_cast<std::size_t>(*s)] = std::log2(row.ratio[t]);
    out.sweep_maps.push_back(
        {m, fmt::format("sweep-{}-{}", row.options_from, learner),
         score_map_figure(map, cells, SubgoalList{},
                          fmt::format("{}: {} / primitives, {}", r.map_name, row.options_from, learner), true, 16.0,
                          "log2 steps ratio (< 0: options faster)")});
  }
  out.table += fmt::format(
      "{}: goal sweep over {} goals, {} runs x {} episodes; beat = options' 95% interval of the "
      "mean steps per episode entirely below primitives'\n",
      r.map_name, r.tasks.size(), config.runs, config.episodes);
  out.table += format_table(sweep_rows) + "\n";
  add_convergence_warnings(plan, r, ej, out);
  out.report.tables.push_back({fmt::format("sweep-{}", m),
                               r.map_name + " goal sweep",
                               sweep_rows.front(),
                               std::vector<std::vector<std::string>>(sweep_rows.begin() + 1, sweep_rows.end()),
                               "options from",
                               {}});
}

/// A room's table of tasks and, on average over its tasks, the options against primitives (the goal
/// sweep's summary, which is defined for any task list).
void add_room_tables(const TrainPlan& plan, const TrainOptions& o, std::size_t m, const DownstreamResult& r,
                     const std::vector<std::vector<std::string>>& rows, nlohmann::json& ej, TrainReport& out) {
  const DownstreamConfig& config = plan.config;
  const std::vector<GoalSweepRow> versus = summarize_goal_sweep(r, config.learners);
  std::vector<std::vector<std::string>> versus_rows = {
      {"options from", "learner", "tasks", "faster", "geo-mean ratio [95%]", "median ratio"}};
  ej["versus_primitives"] = nlohmann::json::array();
  for (const GoalSweepRow& row : versus) {
    const std::string learner(learner_name(row.learner));
    versus_rows.push_back({row.options_from, learner, std::to_string(row.goals), std::to_string(row.beats),
                           interval_text(row.geomean_ratio, 3), fmt::format("{:.3f}", row.median_ratio)});
    ej["versus_primitives"].push_back({{"options_from", row.options_from},
                                       {"learner", learner},
                                       {"tasks", row.goals},
                                       {"faster", row.beats},
                                       {"geomean_ratio", interval_json(row.geomean_ratio)},
                                       {"median_ratio", number(row.median_ratio)}});
  }
  out.table += fmt::format("{}: {} runs x {} episodes, learners {}, option policies {}, initiation {}\n", r.map_name,
                           config.runs, config.episodes, o.learners, o.policy, o.initiation);
  out.table += "  setting: " + setting_text(plan, o) + "\n";
  for (const TaskInfo& t : r.tasks)
    out.table += fmt::format("  task {}: goal ({},{}), optimal expected steps {:.2f} ({:.2f} at the final epsilon)\n",
                             t.name, t.goal.row, t.goal.col, t.optimal_steps, t.converged_steps);
  out.table += format_table(rows) + "\n";
  out.table += fmt::format(
      "{}: versus primitives over the {} tasks (ratio = steps per episode with the options / with "
      "primitives; faster = non-overlapping intervals)\n",
      r.map_name, r.tasks.size());
  out.table += format_table(versus_rows) + "\n";
  add_convergence_warnings(plan, r, ej, out);
  out.report.tables.push_back({fmt::format("room-{}", m),
                               r.map_name,
                               rows.front(),
                               std::vector<std::vector<std::string>>(rows.begin() + 1, rows.end()),
                               "options from",
                               {}});
  out.report.tables.push_back({fmt::format("versus-{}", m),
                               r.map_name + " versus primitives",
                               versus_rows.front(),
                               std::vector<std::vector<std::string>>(versus_rows.begin() + 1, versus_rows.end()),
                               "options from",
                               {}});
}

/// The room's JSON head: tasks, ground truth and each run's detected subgoals.
nlohmann::json room_json(const TrainPlan& plan, std::size_t m, const DownstreamResult& r) {
  const GridMap& map = *plan.maps[m];
  nlohmann::json ej = {{"env", r.map_name},
                       {"configurations", r.configurations},
                       {"tasks", nlohmann::json::array()},
                       {"ground_truth", cells_json(map, r.oracle)},
                       {"detected", nlohmann::json::array()},
                       {"results", nlohmann::json::array()}};
  for (const TaskInfo& t : r.tasks)
    ej["tasks"].push_back({{"name", t.name},
                           {"goal", {t.goal.row, t.goal.col}},
                           {"transfer", t.transfer},
                           {"optimal_steps", t.optimal_steps},
                           {"converged_steps", t.converged_steps}});
  const std::vector<std::string>& sources = plan.config.sources;
  for (std::size_t run = 0; run < r.detected.size(); ++run) {
    nlohmann::json per = nlohmann::json::object();
    for (std::size_t s = 0; s < sources.size(); ++s) per[sources[s]] = cells_json(map, r.detected[run][s]);
    ej["detected"].push_back({{"run", run}, {"seed", plan.config.seed + run}, {"subgoals", per}});
  }
  return ej;
}

TrainReport train_report(const TrainPlan& plan, const TrainOptions& o, const std::vector<DownstreamResult>& results,
                         const nlohmann::json& config_json) {
  const DownstreamConfig& config = plan.config;
  TrainReport out;
  out.doc = {{"command", "train"}, {"config", config_json}, {"envs", nlohmann::json::array()}};
  out.report.title = fmt::format("subgoal train: {} room(s), learners {}", plan.maps.size(), o.learners);
  out.report.paragraphs = {
      fmt::format("{} runs x {} episodes per task; option policies {}, initiation {}.", config.runs, config.episodes,
                  o.policy, o.initiation),
      "Intervals are 95% Student-t intervals for means over runs (clipped to each metric's range: at least one step "
      "per episode); none from a single run. They replaced the earlier normal approximation; the means did not change. "
      "Lower steps per episode are better."};
  for (std::size_t m = 0; m < plan.maps.size(); ++m) {
    const DownstreamResult& r = results[m];
    nlohmann::json ej = room_json(plan, m, r);
    const std::vector<std::vector<std::string>> rows = room_rows(plan, r, ej, out);
    if (plan.sweep >= 0) {
      add_sweep_summary(plan, m, r, ej, out);
      out.doc["envs"].push_back(ej);
      out.curve_figures.emplace_back();
      continue;
    }
    add_room_tables(plan, o, m, r, rows, ej, out);
    out.doc["envs"].push_back(ej);
    // One figure per room: a panel per (learner, task), several rows and pages when there are many tasks.
    out.curve_figures.push_back(learning_curve_grid(r, config.learners, config.runs));
  }
  return out;
}

/// The result files: results first, figures after (a figure that cannot be drawn loses nothing else).
void write_train_files(const TrainPlan& plan, const std::vector<DownstreamResult>& results, TrainReport& rep,
                       const nlohmann::json& config_json, OutputSet& output, const Streams& io) {
  output.write("results.json", rep.doc.dump(1) + "\n");
  output.write("results.csv", format_csv(rep.csv));
  output.write("curves.csv", format_csv(rep.curves_csv));
  if (plan.sweep >= 0) output.write("goal-sweep.csv", format_csv(rep.sweep_csv));
  output.write("manifest.json", make_manifest("train", argv_without_resume(io.argv), config_json).dump(1) + "\n");
  std::vector<std::string> names;
  for (const auto& r : results) names.push_back(r.map_name);
  const std::vector<std::string> stems = unique_file_stems(names);
  for (std::size_t m = 0; m < plan.maps.size(); ++m) {
    for (std::size_t page = 0; page < rep.curve_figures[m].size(); ++page) {
      const std::string stem =
          page == 0 ? fmt::format("curves-{}", stems[m]) : fmt::format("curves-{}-page{}", stems[m], page + 1);
      output.write_figure(
          stem, [&, page] { return rep.curve_figures[m][page]; }, plan.figure_formats);
    }
    for (const figures::Figure& page : rep.curve_figures[m]) rep.report.figures.push_back({page.title, page});
  }
  for (const TrainReport::SweepMap& map_figure : rep.sweep_maps) {
    const std::string stem = fmt::format("{}-{}", map_figure.stem, stems[map_figure.room]);
    output.write_figure(
        stem, [&] { return map_figure.figure; }, plan.figure_formats);
    rep.report.figures.push_back({map_figure.figure.title, map_figure.figure});
  }
}

void print_train(const TrainPlan& plan, const TrainOptions& o, const TrainReport& rep, std::ostream& out) {
  const DownstreamConfig& config = plan.config;
  if (o.output.format == "json") {
    out << rep.doc.dump(1) << "\n";
    return;
  }
  if (o.output.format == "csv") {
    out << format_csv(rep.csv);
    return;
  }
  out << rep.table;
  if (plan.sweep >= 0) {
    out << "share: goals at which the options beat primitives (Wilson 95%); median ratio: median over goals of "
           "mean steps per episode with the options / with primitives (< 1: faster).\n";
    if (!o.output.out.empty())
      out << fmt::format(
          "wrote {}/results.json, results.csv, curves.csv, goal-sweep.csv, manifest.json, report.html, "
          "sweep-<options>-<learner>-<env> figures\n",
          o.output.out);
    return;
  }
  out << "steps/episode (AUC): mean steps per training episode, lower is better; episodes to near-optimal: first "
         "episode at which the\n"
         "mean of the last "
      << config.near_optimal_window << " episodes is within " << 100 * config.near_optimal_tolerance
      << "% of the optimal expected steps, over the runs that get there.\n";
  if (!o.output.out.empty())
    out << fmt::format(
        "wrote {}/results.json, results.csv, curves.csv, manifest.json, report.html, curves-<env> figures\n",
        o.output.out);
}

int run_train(TrainOptions& o, Streams& io, const CLI::App& sub) {
  apply_preset(o, sub);
  const TrainPlan plan = plan_train(o);
  if (mpi::is_root()) note_fast_kernel_fallback(source_params_json(plan.config.source_params), io.err);
  const nlohmann::json config_json = train_config_json(plan, o);
  CommandRun run({"train", &o.output, o.resume, true, resume_fingerprint("train", o, config_json),
                  [&] {
                    nlohmann::json agreement = {{"argv", argv_without_resume(io.argv)}, {"version", library_version()}};
                    for (const auto& map : plan.maps) agreement["maps"].push_back(map->to_text());
                    return agreement.dump();
                  }},
                 io);
  run.progress().update(0, plan.total);  // at once: the first report of a large run may take a while
  std::vector<DownstreamResult> results;
  if (mpi::distributed()) {
    auto gathered = train_distributed(plan, run.progress());
    if (!gathered) return 0;
    results = std::move(*gathered);
  } else {
    results = train_local(plan, run, io.err);
  }
  run.progress().finish();
  run.note_reused(plan.maps.size(), "environments");
  TrainReport rep = train_report(plan, o, results, config_json);
  int code = 0;
  if (OutputSet* output = run.output()) {
    write_train_files(plan, results, rep, config_json, *output, io);
    code = run.commit(&rep.report, 0);
  }
  print_train(plan, o, rep, io.out);
  return code;
}

}  // namespace

Command make_train_command() {
  return listed_command<TrainOptions>(
      "train", "compare learning with primitives, with each source's options and with ground-truth options", run_train);
}

}  // namespace subgoal::cli
