#pragma once
/// \file run_options.hpp
/// The options `detect` and `compare` share (episodes, runs, seed, schedule, slip, source
/// parameters, output), parsed into a SweepConfig.

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "subgoal/study/sweep.hpp"

namespace CLI {
class App;
}

namespace subgoal::cli {

struct RunOptions {
  int episodes = 50;
  int runs = 1;
  std::uint64_t seed = 1;
  std::string schedule = "default";
  double epsilon = std::numeric_limits<double>::quiet_NaN();  ///< overrides of the preset
  double epsilon_decay = std::numeric_limits<double>::quiet_NaN();
  double learning_rate = std::numeric_limits<double>::quiet_NaN();
  double learning_rate_decay = std::numeric_limits<double>::quiet_NaN();
  double discount = 0.9;
  std::string start = "map";
  std::string acting = "epsilon-greedy";
  int max_steps = 0;
  std::vector<std::string> params;  ///< SOURCE.KEY=VALUE, or KEY=VALUE with a single source
  std::string out;
  std::string format = "table";
  std::string figure_format = "png,svg";  ///< --figure-format: png, svg and/or pdf
  int threads = 0;
  bool progress = false;
  bool no_progress = false;
};

/// Declares the shared options on `app`.
void add_run_options(CLI::App& app, RunOptions& options);

/// Builds the sweep: validates everything (ConfigError naming the parameter) before any work.
SweepConfig make_sweep(const RunOptions& options, std::vector<std::shared_ptr<const GridMap>> maps,
                       std::vector<std::string> sources, std::vector<double> slips);

/// The resolved configuration as JSON (for results and manifests).
nlohmann::json sweep_to_json(const SweepConfig& config);

/// Checks --format against the allowed values.
void check_format(const std::string& format);

}  // namespace subgoal::cli
