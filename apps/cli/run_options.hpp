#pragma once
/// \file run_options.hpp
/// The flag listings `detect` and `compare` share (the detection run and the output), parsed into
/// a SweepConfig.

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli/flag_table.hpp"
#include "subgoal/experiment.hpp"
#include "subgoal/sarsa.hpp"
#include "subgoal/study/parallel.hpp"
#include "subgoal/study/sweep.hpp"

namespace subgoal::cli {

/// The names of the SARSA schedule presets, as flag choices.
const FlagChoices& schedule_names();
/// The names of the experience protocols (experience.hpp), `logged` included, as flag choices.
const FlagChoices& experience_names();

/// Where and how a command shows its results: the flags of the `output` group, shared by every
/// command that writes a result set. `formats` are the stdout formats the command offers.
struct OutputFlags {
  FlagChoices formats{"table", "json", "csv"};
  std::string out;
  std::string format = "table";
  std::string figure_format = "png,svg";  ///< --figure-format: png, svg and/or pdf
  int threads = 0;
  bool progress = false;
  bool no_progress = false;
  bool threaded = true;  ///< whether the command lists --threads and the progress flags

  template <class V>
  void visit(V& v) {
    v.group(FlagGroup::output);
    v.text("out", out, "directory for the result files (created; the set is replaced as a whole)");
    v.choice("format", format, formats, "stdout format");
    v.text("figure-format", figure_format, "figure files: comma-separated png, svg, pdf");
    if (!threaded) return;
    v.integer("threads", threads, ParamRange::closed(0, study::max_threads),
              "worker threads (0 = all cores); results do not depend on it");
    v.flag("progress", progress, "always draw the progress bar on stderr");
    v.flag("no-progress", no_progress, "never draw the progress bar");
  }
  /// +1 (--progress), -1 (--no-progress) or 0 (draw when stderr is a terminal).
  int progress_mode() const { return progress ? 1 : (no_progress ? -1 : 0); }
};

/// The detection-run flags `detect` and `compare` share (episodes, runs, seed, schedule, learner
/// overrides, start, acting, source parameters) and the output flags. Defaults come from the
/// library's configs (RunConfig, SarsaConfig).
struct RunOptions {
  int episodes = DetectionRunConfig{}.episodes;
  int runs = SweepConfig{}.runs;
  std::uint64_t seed = SweepConfig{}.seed;
  std::string schedule = "default";
  double epsilon = std::numeric_limits<double>::quiet_NaN();  ///< overrides of the preset
  double epsilon_decay = std::numeric_limits<double>::quiet_NaN();
  double learning_rate = std::numeric_limits<double>::quiet_NaN();
  double learning_rate_decay = std::numeric_limits<double>::quiet_NaN();
  double discount = SarsaConfig{}.discount;
  std::string start = "map";
  std::string acting = "epsilon-greedy";
  int max_steps = DetectionRunConfig{}.max_steps;
  std::string experience = "task";
  std::vector<std::string> experience_params;  ///< KEY=VALUE of the protocol
  std::vector<std::string> params;             ///< SOURCE.KEY=VALUE, or KEY=VALUE with a single source
  OutputFlags output;

  template <class V>
  void visit(V& v) {
    v.integer("episodes", episodes, ParamRange::closed(1, 10'000'000), "episodes per run");
    v.integer("runs", runs, ParamRange::closed(1, 1'000'000), "independent runs; run r uses seed + r");
    v.seed("seed", seed, "base seed of the reference random stream");
    v.choice("schedule", schedule, schedule_names(),
             "SARSA schedule preset: default (epsilon 0.3) or paper-literal (0.3 exp(-0.3 e))");
    v.optional_real("epsilon", epsilon, ParamRange::closed(0, 1), "override the preset's initial epsilon");
    v.optional_real("epsilon-decay", epsilon_decay, ParamRange::closed(0, 1e6),
                    "override the preset's per-episode exponential epsilon decay rate");
    v.optional_real("learning-rate", learning_rate, ParamRange::closed(1e-12, 1),
                    "override the preset's initial learning rate");
    v.optional_real("learning-rate-decay", learning_rate_decay, ParamRange::closed(0, 1e6),
                    "override d in lr0 / (1 + d t)");
    v.real("discount", discount, ParamRange::closed(0, 1), "discount factor gamma");
    v.choice("start", start, {"map", "random-corner"}, "episode start: map (the S cell) or random-corner");
    v.choice("acting", acting, {"epsilon-greedy", "free-energy"},
             "behaviour: epsilon-greedy or free-energy (sample pi*(.|s, m*))");
    v.integer("max-steps", max_steps, ParamRange::closed(0, 100'000'000), "episode cap (0 = the map's cap)");
    v.choice("experience", experience, experience_names(),
             "experience protocol every source sees: task (the default), random-walk, random-starts, multi-goal, "
             "explorer; logged = --transitions of detect (docs/experience.md)");
    v.texts("experience-param", experience_params,
            "protocol parameter KEY=VALUE (multi-goal: period, goals; explorer: bonus); repeatable");
    v.texts("param", params,
            "source parameter SOURCE.KEY=VALUE (or KEY=VALUE with one source); repeatable; the keys: subgoal list "
            "--params SOURCE");
    output.visit(v);
  }
};

/// The protocol `name` with the KEY=VALUE texts of `flag` (e.g. --experience-param). Throws
/// ConfigError naming the flag for a malformed or repeated entry, else as make_experience.
ExperienceProtocol parse_experience(const std::string& name, const std::vector<std::string>& params,
                                    const std::string& flag);

/// ", experience NAME K=V ..." for a protocol other than task, "" for task (so the default
/// protocol's console output is the output made before protocols existed).
std::string experience_note(const ExperienceProtocol& protocol);

/// Builds the sweep: validates everything (ConfigError naming the parameter) before any work.
SweepConfig make_sweep(const RunOptions& options, std::vector<std::shared_ptr<const GridMap>> maps,
                       std::vector<std::string> sources, std::vector<double> slips);

/// The resolved configuration as JSON (for results and manifests).
nlohmann::json sweep_to_json(const SweepConfig& config);

}  // namespace subgoal::cli
