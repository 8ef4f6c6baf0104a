#include "cli/run_options.hpp"

#include <cmath>

#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include "cli/common.hpp"
#include "cli/validate.hpp"
#include "subgoal/error.hpp"
#include "subgoal/figures/figure.hpp"

namespace subgoal::cli {

void add_run_options(CLI::App& app, RunOptions& o) {
  app.add_option("--episodes", o.episodes, "episodes per run (>= 1)")->capture_default_str();
  app.add_option("--runs", o.runs, "independent runs; run r uses seed + r (>= 1)")->capture_default_str();
  app.add_option("--seed", o.seed, "base seed of the reference random stream")->capture_default_str();
  app.add_option("--schedule", o.schedule,
                 "SARSA schedule preset: default (epsilon 0.3) or paper-literal (0.3 exp(-0.3 e))")
      ->capture_default_str();
  app.add_option("--epsilon", o.epsilon, "override the preset's initial epsilon, in [0, 1]");
  app.add_option("--epsilon-decay", o.epsilon_decay,
                 "override the preset's per-episode exponential epsilon decay rate");
  app.add_option("--learning-rate", o.learning_rate, "override the initial learning rate, in (0, 1]");
  app.add_option("--learning-rate-decay", o.learning_rate_decay, "override d in lr0 / (1 + d t)");
  app.add_option("--discount", o.discount, "discount factor gamma, in [0, 1]")->capture_default_str();
  app.add_option("--start", o.start, "episode start: map (the S cell) or random-corner")->capture_default_str();
  app.add_option("--acting", o.acting, "behaviour: epsilon-greedy or free-energy (sample pi*(.|s, m*))")
      ->capture_default_str();
  app.add_option("--max-steps", o.max_steps, "episode cap (0 = the map's cap)")->capture_default_str();
  app.add_option("--param", o.params,
                 "source parameter SOURCE.KEY=VALUE (or KEY=VALUE with one source); repeatable; the keys: subgoal list "
                 "--params SOURCE");
  app.add_option("--out", o.out, "directory for result files (created; files are replaced atomically)");
  app.add_option("--format", o.format, "stdout format: table, json or csv")->capture_default_str();
  app.add_option("--figure-format", o.figure_format, "figure files: comma-separated png, svg, pdf")
      ->capture_default_str();
  app.add_option("--threads", o.threads, "worker threads (0 = all cores); results do not depend on it")
      ->capture_default_str();
  app.add_flag("--progress", o.progress, "always draw the progress bar on stderr");
  app.add_flag("--no-progress", o.no_progress, "never draw the progress bar");
}

void check_format(const std::string& format) {
  if (format != "table" && format != "json" && format != "csv")
    throw ConfigError("format", fmt::format("'{}' is not allowed (allowed: table, json, csv)", format));
}

SweepConfig make_sweep(const RunOptions& o, std::vector<std::shared_ptr<const GridMap>> maps,
                       std::vector<std::string> sources, std::vector<double> slips) {
  check_format(o.format);
  figures::parse_formats(o.figure_format);
  SweepConfig c;
  c.maps = std::move(maps);
  c.sources = std::move(sources);
  c.slips = std::move(slips);
  c.runs = o.runs;
  c.seed = o.seed;
  c.threads = o.threads;
  if (o.episodes < 1) throw ConfigError("episodes", fmt::format("{} must be at least 1", o.episodes));
  if (o.runs < 1) throw ConfigError("runs", fmt::format("{} must be at least 1", o.runs));
  c.run.episodes = o.episodes;
  c.run.max_steps = o.max_steps;
  c.run.sarsa.discount = o.discount;
  c.run.sarsa.schedule = Schedule::preset(o.schedule);
  if (!std::isnan(o.epsilon)) c.run.sarsa.schedule.epsilon0 = o.epsilon;
  if (!std::isnan(o.epsilon_decay)) c.run.sarsa.schedule.epsilon_decay = o.epsilon_decay;
  if (!std::isnan(o.learning_rate)) c.run.sarsa.schedule.learning_rate0 = o.learning_rate;
  if (!std::isnan(o.learning_rate_decay)) c.run.sarsa.schedule.learning_rate_decay = o.learning_rate_decay;
  if (o.start == "map")
    c.start = StartMode::map_start;
  else if (o.start == "random-corner")
    c.start = StartMode::random_corner;
  else
    throw ConfigError("start", fmt::format("'{}' is not allowed (allowed: map, random-corner)", o.start));
  if (o.acting == "epsilon-greedy")
    c.run.acting = ActingMode::epsilon_greedy;
  else if (o.acting == "free-energy")
    c.run.acting = ActingMode::free_energy;
  else
    throw ConfigError("acting", fmt::format("'{}' is not allowed (allowed: epsilon-greedy, free-energy)", o.acting));
  c.source_params = parse_source_params(o.params, c.sources, all_sources().names());
  c.validate();
  return c;
}

nlohmann::json sweep_to_json(const SweepConfig& c) {
  nlohmann::json maps = nlohmann::json::array();
  for (const auto& m : c.maps) maps.push_back(map_config_json(*m));
  const Schedule& s = c.run.sarsa.schedule;
  return {{"maps", maps},
          {"sources", c.sources},
          {"source_params", source_params_json(c.source_params)},
          {"slips", c.slips},
          {"runs", c.runs},
          {"seed", c.seed},
          {"run_seeds", "seed + r for run r"},
          {"episodes", c.run.episodes},
          {"max_steps", c.run.max_steps},
          {"start", c.start == StartMode::map_start ? "map" : "random-corner"},
          {"acting", c.run.acting == ActingMode::epsilon_greedy ? "epsilon-greedy" : "free-energy"},
          {"sarsa",
           {{"discount", c.run.sarsa.discount},
            {"epsilon0", s.epsilon0},
            {"epsilon_decay", s.epsilon_decay},
            {"min_epsilon", s.min_epsilon},
            {"learning_rate0", s.learning_rate0},
            {"learning_rate_decay", s.learning_rate_decay}}}};
}

}  // namespace subgoal::cli
