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

struct TrainOptions {
  std::string envs = "four-rooms";
  std::vector<std::string> maps;
  std::string sources = "free-energy";
  std::string learners = "intra-option-sarsa";
  int runs = 10;
  int episodes = 200;
  int max_steps = 0;
  std::uint64_t seed = 1;
  int threads = 0;
  // detection
  int detection_episodes = 50;
  std::string schedule = "default";
  double detection_discount = 0.9;
  // world
  double slip = 0.33;
  double step_reward = -1.0;
  double goal_reward = 10.0;
  double wall_reward = -10.0;
  // options
  std::string construction = "sutton-1999";
  std::string initiation = "region";
  int k = 25;
  std::string policy = "learned";
  // learner
  double discount = 0.9;
  double learning_rate = 0.5;
  double learning_rate_decay = 0.0;
  double epsilon = 0.3;
  double epsilon_decay = 0.02;
  double min_epsilon = 0.01;
  std::string initial_q = "pessimistic";  // a number or "pessimistic" (step-reward / (1 - discount))
  // tasks
  int transfer = 2;
  std::string transfer_goals;
  bool no_detection_task = false;
  double tolerance = 0.1;
  int window = 10;
  std::vector<std::string> params;
  std::string preset;      // "" or sutton-1999 (docs/sutton-1999.md)
  std::string goal_sweep;  // "" (off), "all" or a sample size N (docs/goal-sweep.md)
  std::string out;
  std::string format = "table";
  std::string figure_format = "png,svg";
  bool progress = false;
  bool no_progress = false;
  bool resume = false;
  std::vector<std::string> argv;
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

/// `--preset sutton-1999`: every setting of `sutton_1999_config()` that the command line does not
/// give explicitly (an explicit flag wins, so the paper's task stays one flag away from variants).
void apply_preset(TrainOptions& o, const CLI::App& sub) {
  if (o.preset.empty()) return;
  if (o.preset != "sutton-1999")
    throw ConfigError("preset", fmt::format("'{}' is not a preset (allowed: sutton-1999)", o.preset));
  const DownstreamConfig p = sutton_1999_config();
  const auto unset = [&](const char* flag) { return sub.count(flag) == 0; };
  if (unset("--envs")) o.envs = "four-rooms";
  if (unset("--sources")) o.sources = "none";
  if (unset("--learner")) {
    o.learners.clear();
    for (LearnerKind k : p.learners) o.learners += (o.learners.empty() ? "" : ",") + std::string(learner_name(k));
  }
  if (unset("--runs")) o.runs = p.runs;
  if (unset("--episodes")) o.episodes = p.episodes;
  if (unset("--slip")) o.slip = p.world.slip;
  if (unset("--step-reward")) o.step_reward = p.world.step_reward;
  if (unset("--goal-reward")) o.goal_reward = p.world.goal_reward;
  if (unset("--wall-reward")) o.wall_reward = p.world.wall_reward;
  if (unset("--construction")) o.construction = std::string(option_construction_name(p.build.construction));
  if (unset("--initiation")) o.initiation = std::string(initiation_kind_name(p.build.initiation));
  if (unset("--option-policy")) o.policy = std::string(policy_mode_name(p.policy));
  const Schedule& sch = p.learner.sarsa.schedule;
  if (unset("--discount")) o.discount = p.learner.sarsa.discount;
  if (unset("--learning-rate")) o.learning_rate = sch.learning_rate0;
  if (unset("--learning-rate-decay")) o.learning_rate_decay = sch.learning_rate_decay;
  if (unset("--epsilon")) o.epsilon = sch.epsilon0;
  if (unset("--epsilon-decay")) o.epsilon_decay = sch.epsilon_decay;
  if (unset("--min-epsilon")) o.min_epsilon = sch.min_epsilon;
  if (unset("--initial-q")) o.initial_q = fmt::format("{}", p.learner.sarsa.initial_q);
  if (unset("--no-detection-task")) o.no_detection_task = !p.detection_task;
  if (unset("--transfer-goals") && unset("--goal-sweep")) {
    o.transfer_goals.clear();
    for (Cell c : p.transfer_goals)
      o.transfer_goals += fmt::format("{}{},{}", o.transfer_goals.empty() ? "" : ";", c.row, c.col);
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

int run_train(const TrainOptions& o, Streams& io) {
  // Parse and check everything before any work or output.
  // The same names as `compare --envs` (built-in rooms and rooms-v1 generated maps), one parser.
  std::vector<std::shared_ptr<const GridMap>> maps = load_env_list(o.envs);
  for (const std::string& file : o.maps) maps.push_back(load_map_file(file));
  check_map_names(maps);
  if (maps.empty()) throw ConfigError("envs", "no environment: give --envs NAMES and/or --map FILE");
  std::vector<std::string> sources;
  if (o.sources != "none") sources = expand_list("sources", o.sources, options_detail::registered_sources());
  std::vector<LearnerKind> learners;
  {
    std::vector<std::string> names(learner_names().begin(), learner_names().end());
    for (const std::string& name : expand_list("learner", o.learners, names)) learners.push_back(parse_learner(name));
  }
  if (o.format != "table" && o.format != "json" && o.format != "csv")
    throw ConfigError("format", fmt::format("'{}' is not allowed (allowed: table, json, csv)", o.format));
  const std::vector<figures::Format> figure_formats = figures::parse_formats(o.figure_format);

  DownstreamConfig config;
  config.sources = sources;
  config.source_params = options_detail::source_params(o.params, sources);
  config.learners = learners;
  config.runs = o.runs;
  config.episodes = o.episodes;
  config.max_steps = o.max_steps;
  config.seed = o.seed;
  config.threads = o.threads;
  config.detection.episodes = o.detection_episodes;
  config.detection.sarsa.schedule = Schedule::preset(o.schedule);
  config.detection.sarsa.discount = o.detection_discount;
  config.world.slip = o.slip;
  config.world.step_reward = o.step_reward;
  config.world.goal_reward = o.goal_reward;
  config.world.wall_reward = o.wall_reward;
  config.build.construction = parse_option_construction(o.construction);
  config.build.initiation = parse_initiation_kind(o.initiation);
  config.build.nearest_k = o.k;
  config.policy = parse_policy_mode(o.policy);
  config.learner.sarsa.discount = o.discount;
  config.initial_values = o.initial_q == "pessimistic" ? InitialValues::pessimistic : InitialValues::given;
  if (config.initial_values == InitialValues::given) config.learner.sarsa.initial_q = parse_initial_q(o.initial_q);
  config.learner.sarsa.schedule.learning_rate0 = o.learning_rate;
  config.learner.sarsa.schedule.learning_rate_decay = o.learning_rate_decay;
  config.learner.sarsa.schedule.epsilon0 = o.epsilon;
  config.learner.sarsa.schedule.epsilon_decay = o.epsilon_decay;
  config.learner.sarsa.schedule.min_epsilon = o.min_epsilon;
  config.transfer_tasks = o.transfer;
  config.transfer_goals = parse_cells(o.transfer_goals);
  config.detection_task = !o.no_detection_task;
  config.near_optimal_tolerance = o.tolerance;
  config.near_optimal_window = o.window;
  const int sweep = parse_goal_sweep(o.goal_sweep);
  if (sweep >= 0 && !o.transfer_goals.empty())
    throw ConfigError("goal-sweep", "--goal-sweep chooses the goals itself: drop --transfer-goals");
  // The goals of each map: the sweep's cells (the map's own goal is the detection task), or config's.
  std::vector<std::vector<Cell>> map_goals;
  for (const auto& map : maps)
    map_goals.push_back(sweep >= 0 ? goal_sweep_goals(*map, sweep, o.seed) : config.transfer_goals);
  config.validate();
  if (!config.transfer_goals.empty() && maps.size() > 1)
    throw ConfigError("transfer-goals", "explicit transfer goals need exactly one environment");
  // Tasks per map, checked now (a bad goal is a usage error, before any work).
  long long total = 0;
  for (std::size_t m = 0; m < maps.size(); ++m) {
    const auto& map = maps[m];
    std::size_t tasks = config.detection_task ? 1 : 0;
    if (map_goals[m].empty()) tasks += default_transfer_goals(*map, config.transfer_tasks).size();
    for (Cell goal : map_goals[m]) {
      (void)map->with_goal(goal);
      ++tasks;
    }
    if (tasks == 0) throw ConfigError("transfer", "no task: keep the detection task or give transfer tasks");
    const long long configurations = 2 + static_cast<long long>(sources.size());
    total += static_cast<long long>(config.runs) * config.detection.episodes +
             static_cast<long long>(tasks) * configurations * static_cast<long long>(learners.size()) * config.runs *
                 config.episodes;
  }

  {
    const std::shared_ptr<const GridMap>* first = maps.data();
    check_source_selection(all_sources(), std::span(first, maps.size()), config.sources, config.source_params,
                           config.seed, &config.detection);
  }
  if (mpi::is_root()) note_fast_kernel_fallback(source_params_json(config.source_params), io.err);
  if (o.resume && o.out.empty())
    throw ConfigError("resume", "--resume needs --out DIR (the checkpoints live beside it)");
  if (o.resume && mpi::distributed())
    throw ConfigError("resume",
                      "--resume does not combine with mpirun (each rank would need the checkpoints of "
                      "the others); rerun it without mpirun, or rerun the whole comparison");
  std::optional<OutputSet> output;  // the output folder is checked before any work
  std::optional<Checkpoints> checkpoints;
  if (!o.out.empty() && mpi::is_root()) {  // only rank 0 writes (docs/mpi.md)
    output.emplace(o.out, &io.err);
    nlohmann::json fingerprint = {
        {"command", "train"}, {"argv", argv_without_resume(o.argv)}, {"version", library_version()}};
    for (const auto& map : maps) fingerprint["maps"].push_back(map->to_text());
    checkpoints.emplace(o.out, fingerprint, o.resume);
  }

  try {
    // Every rank checked its input and runs the same comparison: the work starts.
    mpi::all_ready([&] {
      nlohmann::json configuration = {{"argv", argv_without_resume(o.argv)}, {"version", library_version()}};
      for (const auto& map : maps) configuration["maps"].push_back(map->to_text());
      return configuration.dump();
    });
  } catch (const mpi::PeerFailure&) {
    if (checkpoints) checkpoints->remove();  // made for nothing: another rank refused the input
    throw;
  }

  ProgressBar bar(io.err, "train", progress_enabled(io.err, o.progress ? 1 : (o.no_progress ? -1 : 0)));
  bar.update(0, total);  // at once: the first report of a large run may take a while
  long long offset = 0;
  std::vector<DownstreamResult> results;
  if (mpi::distributed()) {
    // Under mpirun: this rank's block of the runs of every environment, joined on rank 0 (docs/mpi.md).
    const auto [first, last] = mpi::owned_block(static_cast<std::size_t>(config.runs));
    const long long share = total / config.runs * static_cast<long long>(last - first);  // total is linear in runs
    std::vector<std::pair<std::size_t, nlohmann::json>> units;
    for (std::size_t m = 0; m < maps.size() && last > first; ++m) {
      DownstreamConfig map_config = config;
      map_config.transfer_goals = map_goals[m];
      long long seen = 0;
      const DownstreamResult block =
          run_downstream(*maps[m], all_sources(), mpi::run_block(map_config, first, last - first),
                         [&bar, &seen, offset, share](long long done, long long) {
                           seen = done;
                           bar.update(offset + done, share);
                         });
      offset += seen;
      units.emplace_back(m, downstream_result_to_json(block));
    }
    const std::vector<std::pair<std::size_t, nlohmann::json>> all = mpi::gather_units(units);
    if (!mpi::is_root()) return 0;
    std::vector<std::vector<DownstreamResult>> blocks(maps.size());  // per map, in rank (= run) order
    for (const auto& unit : all) blocks.at(unit.first).push_back(downstream_result_from_json(unit.second));
    for (std::size_t m = 0; m < maps.size(); ++m) {
      DownstreamConfig map_config = config;
      map_config.transfer_goals = map_goals[m];
      results.push_back(mpi::merge_run_blocks(std::move(blocks[m]), map_config));
    }
  }
  // Each environment's comparison is stored as soon as it completes (`--resume` redoes none).
  for (std::size_t m = 0; m < maps.size() && !mpi::distributed(); ++m) {
    if (const auto stored = checkpoints ? checkpoints->load(m) : std::nullopt) {
      // Trusted only when it is this environment's comparison (not another unit copied over it).
      std::optional<DownstreamResult> unit;
      try {
        unit = downstream_result_from_json(*stored);
      } catch (const std::exception&) {
      }
      const auto runs = static_cast<std::size_t>(config.runs);
      if (unit && unit->map_name == maps[m]->name() && !unit->results.empty() && unit->detected.size() == runs &&
          std::all_of(unit->results.begin(), unit->results.end(),
                      [&](const ConfigurationResult& c) { return c.steps.size() == runs; })) {
        results.push_back(std::move(*unit));
        continue;
      }
      checkpoints->reject(m);
      io.err << fmt::format("note: the stored unit {} is not the comparison of environment '{}'; recomputed\n", m,
                            maps[m]->name());
    }
    long long seen = 0;
    DownstreamConfig map_config = config;
    map_config.transfer_goals = map_goals[m];
    results.push_back(run_downstream(*maps[m], all_sources(), map_config, [&](long long done, long long) {
      seen = done;
      bar.update(offset + done, total);
    }));
    offset += seen;
    if (checkpoints) checkpoints->save(m, downstream_result_to_json(results.back()));
  }
  bar.finish();
  if (o.resume && checkpoints)
    io.err << fmt::format("resume: {} of {} environments reused from the checkpoints, {} computed\n",
                          checkpoints->loaded(), maps.size(), maps.size() - checkpoints->loaded());

  // Reports.
  const Schedule& sch = config.learner.sarsa.schedule;
  nlohmann::json config_json = {
      {"envs", nlohmann::json::array()},
      {"sources", sources},
      {"source_params", nlohmann::json::object()},
      {"learners", nlohmann::json::array()},
      {"runs", config.runs},
      {"run_seeds",
       "seed + r for run r (detection as `subgoal detect`); training streams derive_seed(derive_seed(seed + r, 1 + "
       "task), learner)"},
      {"seed", config.seed},
      {"episodes", config.episodes},
      {"max_steps", config.max_steps},
      {"detection",
       {{"episodes", config.detection.episodes}, {"schedule", o.schedule}, {"discount", o.detection_discount}}},
      {"world",
       {{"slip", o.slip},
        {"step_reward", o.step_reward},
        {"goal_reward", o.goal_reward},
        {"wall_reward", o.wall_reward}}},
      {"options",
       {{"construction", o.construction},
        {"initiation", o.initiation},
        {"k", o.k},
        {"policy", o.policy},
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
      {"transfer", o.transfer},
      {"preset", o.preset},
      {"goal_sweep", o.goal_sweep},
      {"transfer_goals", nlohmann::json::array()},
      {"detection_task", config.detection_task}};
  for (const auto& map : maps) config_json["envs"].push_back(map_config_json(*map));
  for (LearnerKind k : learners) config_json["learners"].push_back(std::string(learner_name(k)));
  for (Cell c : config.transfer_goals) config_json["transfer_goals"].push_back({c.row, c.col});
  config_json["source_params"] = source_params_json(config.source_params);

  nlohmann::json doc = {{"command", "train"}, {"config", config_json}, {"envs", nlohmann::json::array()}};
  std::vector<std::vector<std::string>> csv = {{"env", "task", "goal_row", "goal_col", "optimal_steps", "options_from",
                                                "learner", "options_mean", "auc_mean", "auc_lo", "auc_hi",
                                                "episodes_to_near_optimal_mean", "episodes_to_near_optimal_lo",
                                                "episodes_to_near_optimal_hi", "runs_near_optimal", "runs",
                                                "final_steps_mean", "final_steps_lo", "final_steps_hi"}};
  std::vector<std::vector<std::string>> curves_csv = {
      {"env", "task", "options_from", "learner", "episode", "mean", "lo", "hi"}};
  std::string table;
  std::vector<std::vector<figures::Figure>> curve_figures;  // [room][page]; none for a goal sweep
  struct SweepMap {
    std::size_t room;
    std::string stem;
    figures::Figure figure;
  };
  std::vector<SweepMap> sweep_maps;
  std::vector<std::vector<std::string>> sweep_csv = {{"env", "options_from", "learner", "goals", "beats", "share",
                                                      "share_lo", "share_hi", "median_ratio", "geomean_ratio",
                                                      "geomean_ratio_lo", "geomean_ratio_hi"}};
  Report report;
  report.title = fmt::format("subgoal train: {} room(s), learners {}", maps.size(), o.learners);
  report.paragraphs = {
      fmt::format("{} runs x {} episodes per task; option policies {}, initiation {}.", config.runs, config.episodes,
                  o.policy, o.initiation),
      "Intervals are 95% Student-t intervals for means over runs (clipped to each metric's range: at least one step "
      "per episode); none from a single run. They replaced the earlier normal approximation; the means did not change. "
      "Lower steps per episode are better."};
  for (std::size_t m = 0; m < maps.size(); ++m) {
    const GridMap& map = *maps[m];
    const DownstreamResult& r = results[m];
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
                             {"optimal_steps", t.optimal_steps}});
    for (std::size_t run = 0; run < r.detected.size(); ++run) {
      nlohmann::json per = nlohmann::json::object();
      for (std::size_t s = 0; s < sources.size(); ++s) per[sources[s]] = cells_json(map, r.detected[run][s]);
      ej["detected"].push_back({{"run", run}, {"seed", config.seed + run}, {"subgoals", per}});
    }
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
        curves_csv.push_back({r.map_name, t.name, c.options_from, std::string(learner_name(c.learner)),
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
      csv.push_back({r.map_name, t.name, std::to_string(t.goal.row), std::to_string(t.goal.col), num(t.optimal_steps),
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
    if (sweep >= 0) {
      // The goal sweep's summary replaces the per-task table (one row per goal would be unreadable).
      const std::vector<GoalSweepRow> summary = summarize_goal_sweep(r, learners);
      std::vector<std::vector<std::string>> sweep_rows = {{"options from", "learner", "goals", "beat primitives",
                                                           "share [95% Wilson]", "median ratio",
                                                           "geo-mean ratio [95%]"}};
      ej["goal_sweep"] = nlohmann::json::array();
      for (const GoalSweepRow& row : summary) {
        const std::string learner(learner_name(row.learner));
        sweep_rows.push_back({row.options_from, learner, std::to_string(row.goals), std::to_string(row.beats),
                              interval_text(row.share, 2), fmt::format("{:.3f}", row.median_ratio),
                              interval_text(row.geomean_ratio, 3)});
        sweep_csv.push_back({r.map_name, row.options_from, learner, std::to_string(row.goals),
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
        sweep_maps.push_back(
            {m, fmt::format("sweep-{}-{}", row.options_from, learner),
             score_map_figure(map, cells, SubgoalList{},
                              fmt::format("{}: {} / primitives, {}", r.map_name, row.options_from, learner), true, 16.0,
                              "log2 steps ratio (< 0: options faster)")});
      }
      table += fmt::format(
          "{}: goal sweep over {} goals, {} runs x {} episodes; beat = options' 95% interval of the "
          "mean steps per episode entirely below primitives'\n",
          r.map_name, r.tasks.size(), config.runs, config.episodes);
      table += format_table(sweep_rows) + "\n";
      report.tables.push_back({fmt::format("sweep-{}", m),
                               r.map_name + " goal sweep",
                               sweep_rows.front(),
                               std::vector<std::vector<std::string>>(sweep_rows.begin() + 1, sweep_rows.end()),
                               "options from",
                               {}});
      doc["envs"].push_back(ej);
      curve_figures.emplace_back();
      continue;
    }
    // On average over this room's tasks: the goal sweep's summary, which is defined for any task list.
    const std::vector<GoalSweepRow> versus = summarize_goal_sweep(r, learners);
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
    doc["envs"].push_back(ej);
    table += fmt::format("{}: {} runs x {} episodes, learners {}, option policies {}, initiation {}\n", r.map_name,
                         config.runs, config.episodes, o.learners, o.policy, o.initiation);
    for (const TaskInfo& t : r.tasks)
      table += fmt::format("  task {}: goal ({},{}), optimal expected steps {:.2f}\n", t.name, t.goal.row, t.goal.col,
                           t.optimal_steps);
    table += format_table(rows) + "\n";
    table += fmt::format(
        "{}: versus primitives over the {} tasks (ratio = steps per episode with the options / with "
        "primitives; faster = non-overlapping intervals)\n",
        r.map_name, r.tasks.size());
    table += format_table(versus_rows) + "\n";
    report.tables.push_back({fmt::format("room-{}", m),
                             r.map_name,
                             rows.front(),
                             std::vector<std::vector<std::string>>(rows.begin() + 1, rows.end()),
                             "options from",
                             {}});
    report.tables.push_back({fmt::format("versus-{}", m),
                             r.map_name + " versus primitives",
                             versus_rows.front(),
                             std::vector<std::vector<std::string>>(versus_rows.begin() + 1, versus_rows.end()),
                             "options from",
                             {}});

    // One figure per room: a panel per (learner, task), several rows and pages when there are many tasks.
    curve_figures.push_back(learning_curve_grid(r, learners, config.runs));
  }

  int code = 0;
  if (output) {
    // Results first, figures after: a figure that cannot be drawn loses nothing else.
    output->write("results.json", doc.dump(1) + "\n");
    output->write("results.csv", format_csv(csv));
    output->write("curves.csv", format_csv(curves_csv));
    if (sweep >= 0) output->write("goal-sweep.csv", format_csv(sweep_csv));
    output->write("manifest.json", make_manifest("train", argv_without_resume(o.argv), config_json).dump(1) + "\n");
    std::vector<std::string> names;
    for (const auto& r : results) names.push_back(r.map_name);
    const std::vector<std::string> stems = unique_file_stems(names);
    for (std::size_t m = 0; m < maps.size(); ++m) {
      for (std::size_t page = 0; page < curve_figures[m].size(); ++page) {
        const std::string stem =
            page == 0 ? fmt::format("curves-{}", stems[m]) : fmt::format("curves-{}-page{}", stems[m], page + 1);
        output->write_figure(
            stem, [&, page] { return curve_figures[m][page]; }, figure_formats);
      }
      for (const figures::Figure& page : curve_figures[m]) report.figures.push_back({page.title, page});
    }
    for (const SweepMap& map_figure : sweep_maps) {
      const std::string stem = fmt::format("{}-{}", map_figure.stem, stems[map_figure.room]);
      output->write_figure(
          stem, [&] { return map_figure.figure; }, figure_formats);
      report.figures.push_back({map_figure.figure.title, map_figure.figure});
    }
    try {
      write_report(report, output->path("report.html"));
    } catch (const std::exception& e) {
      io.err << "warning: report.html not written: " << e.what() << "\n";
      code = 1;
    }
    output->commit();
    checkpoints->remove();
    code = std::max(code, report_figure_failures(*output, io.err));
  }
  if (o.format == "json")
    io.out << doc.dump(1) << "\n";
  else if (o.format == "csv")
    io.out << format_csv(csv);
  else {
    io.out << table;
    if (sweep >= 0) {
      io.out << "share: goals at which the options beat primitives (Wilson 95%); median ratio: median over goals of "
                "mean steps per episode with the options / with primitives (< 1: faster).\n";
      if (!o.out.empty())
        io.out << fmt::format(
            "wrote {}/results.json, results.csv, curves.csv, goal-sweep.csv, manifest.json, report.html, "
            "sweep-<options>-<learner>-<env> figures\n",
            o.out);
      return code;
    }
    io.out << "steps/episode (AUC): mean steps per training episode, lower is better; episodes to near-optimal: first "
              "episode at which the\n"
              "mean of the last "
           << config.near_optimal_window << " episodes is within " << 100 * config.near_optimal_tolerance
           << "% of the optimal expected steps, over the runs that get there.\n";
    if (!o.out.empty())
      io.out << fmt::format(
          "wrote {}/results.json, results.csv, curves.csv, manifest.json, report.html, curves-<env> figures\n", o.out);
  }
  return code;
}

}  // namespace

Command make_train_command() {
  return {
      "train", "compare learning with primitives, with each source's options and with ground-truth options",
      [](CLI::App& sub, Streams& io) -> std::function<int()> {
        auto o = std::make_shared<TrainOptions>();
        sub.add_option("--envs", o->envs,
                       "built-in rooms (comma-separated, or all, or none) and/or generated maps: rooms-v1:seed=N, "
                       "rooms-v1:seeds=A..B, rooms-v1:dev, rooms-v1:test (docs/held-out.md)")
            ->capture_default_str();
        sub.add_option("--map", o->maps, "a map file (repeatable)");
        sub.add_option("--sources", o->sources, "sources whose subgoals become options (comma-separated, all, or none)")
            ->capture_default_str();
        sub.add_option("--learner", o->learners,
                       "learners: intra-option-sarsa, intra-option-q, smdp-sarsa, smdp-q (comma-separated, or all)")
            ->capture_default_str();
        sub.add_option("--runs", o->runs, "independent runs, in [1, 100000]; run r uses seed + r")
            ->capture_default_str();
        sub.add_option("--episodes", o->episodes, "training episodes per task, in [1, 1000000]")->capture_default_str();
        sub.add_option("--max-steps", o->max_steps, "training episode cap (0 = the map's cap)")->capture_default_str();
        sub.add_option("--seed", o->seed, "base seed")->capture_default_str();
        sub.add_option("--threads", o->threads, "worker threads (0 = all cores); results do not depend on it")
            ->capture_default_str();
        sub.add_option("--detection-episodes", o->detection_episodes, "episodes of each detection run (>= 1)")
            ->capture_default_str();
        sub.add_option("--schedule", o->schedule, "detection SARSA schedule preset: default or paper-literal")
            ->capture_default_str();
        sub.add_option("--detection-discount", o->detection_discount, "detection SARSA discount, in [0, 1]")
            ->capture_default_str();
        sub.add_option("--slip", o->slip, "probability p that an action fails, in [0, 1]")->capture_default_str();
        sub.add_option("--step-reward", o->step_reward, "reward of an ordinary step")->capture_default_str();
        sub.add_option("--goal-reward", o->goal_reward, "reward of the step into the goal")->capture_default_str();
        sub.add_option("--wall-reward", o->wall_reward, "reward of a wall bump")->capture_default_str();
        sub.add_option("--construction", o->construction,
                       "option construction: sutton-1999 (options ignore the goal) or goal-excluding")
            ->capture_default_str();
        sub.add_option("--initiation", o->initiation, "initiation sets: region or nearest")->capture_default_str();
        sub.add_option("--k", o->k, "k of --initiation nearest, in [1, 100000]")->capture_default_str();
        sub.add_option("--option-policy", o->policy, "learned (from experience) or planned (exact, fixed)")
            ->capture_default_str();
        sub.add_option("--discount", o->discount, "learner discount gamma, in [0, 1]")->capture_default_str();
        sub.add_option("--learning-rate", o->learning_rate, "learner step size lr0, in (0, 1]")->capture_default_str();
        sub.add_option("--learning-rate-decay", o->learning_rate_decay, "d in lr0 / (1 + d t)")->capture_default_str();
        sub.add_option("--epsilon", o->epsilon, "initial exploration rate, in [0, 1]")->capture_default_str();
        sub.add_option("--epsilon-decay", o->epsilon_decay, "per-episode exponential decay rate of epsilon")
            ->capture_default_str();
        sub.add_option("--min-epsilon", o->min_epsilon, "floor of epsilon, in [0, 1]")->capture_default_str();
        sub.add_option("--initial-q", o->initial_q,
                       "initial Q of every (state, option): a number, or pessimistic = step-reward / (1 - discount), "
                       "the return of never reaching the goal")
            ->capture_default_str();
        sub.add_option("--transfer", o->transfer, "number of automatic transfer goals, in [0, 3]")
            ->capture_default_str();
        sub.add_option("--transfer-goals", o->transfer_goals,
                       "explicit transfer goals ROW,COL;ROW,COL (one environment)");
        sub.add_flag("--no-detection-task", o->no_detection_task, "train on the transfer tasks only");
        sub.add_option("--tolerance", o->tolerance, "near-optimal tolerance (0.1 = within 10%), in (0, 10]")
            ->capture_default_str();
        sub.add_option("--window", o->window, "moving-average window of the near-optimal test, in [1, episodes]")
            ->capture_default_str();
        sub.add_option("--param", o->params,
                       "source parameter SOURCE.KEY=VALUE (KEY=VALUE with one source); repeatable; the keys: subgoal "
                       "list --params SOURCE");
        sub.add_option("--preset", o->preset,
                       "named task family: sutton-1999 (the 1999 rooms benchmark; explicit flags override it)");
        sub.add_option(
            "--goal-sweep", o->goal_sweep,
            "every free cell as the goal (all) or a seeded sample of N cells; prints the per-source summary");
        sub.add_option("--out", o->out, "directory for results.json, results.csv, curves.csv, manifest.json and PNGs");
        sub.add_option("--format", o->format, "stdout format: table, json or csv")->capture_default_str();
        sub.add_option("--figure-format", o->figure_format, "figure files: comma-separated png, svg, pdf")
            ->capture_default_str();
        sub.add_flag("--progress", o->progress, "always draw the progress bar on stderr");
        sub.add_flag("--no-progress", o->no_progress, "never draw the progress bar");
        sub.add_flag("--resume", o->resume,
                     "continue a killed run with the same arguments: completed environments are loaded, not redone");
        return [o, &io, &sub]() {
          o->argv = io.argv;
          apply_preset(*o, sub);
          return run_train(*o, io);
        };
      }};
}

}  // namespace subgoal::cli
