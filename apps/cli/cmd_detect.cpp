// `subgoal detect`: run one or more sources on one environment, score the subgoals against the
// map's ground truth, and write JSON, a manifest and heatmaps.
#include <cmath>
#include <ostream>

#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include "cli/command.hpp"
#include "cli/command_run.hpp"
#include "cli/common.hpp"
#include "cli/figures.hpp"
#include "cli/mpi.hpp"
#include "cli/npy.hpp"
#include "cli/output_set.hpp"
#include "cli/result_json.hpp"
#include "cli/run_options.hpp"
#include "cli/validate.hpp"
#include "subgoal/error.hpp"
#include "subgoal/io.hpp"
#include "subgoal/logged_experience.hpp"
#include "subgoal/study/replay.hpp"

namespace subgoal::cli {
namespace {

struct DetectOptions {
  std::string env;
  std::string map;
  std::string source = "free-energy";
  std::string transitions;
  bool allow_impossible_moves = false;
  double slip = GridWorldConfig{}.slip;
  std::string states = "npy";
  RunOptions run;

  template <class V>
  void visit(V& v) {
    v.text("env", env, "built-in environment or generated map name (see `subgoal list`)");
    v.text("map", map, "map file (format: docs/map-format.md)");
    v.text("source", source, "source name, or a comma-separated list, or all");
    v.text("transitions", transitions,
           "CSV transition log to replay instead of running the built-in agent (format: "
           "docs/transitions-format.md); --env/--map give its geometry and ground truth");
    v.flag("allow-impossible-moves", allow_impossible_moves,
           "with --transitions: replay a log whose moves the map does not allow (counted in a note) instead of "
           "refusing it");
    v.real("slip", slip, ParamRange::closed(0, 1), "probability p that an action fails");
    run.visit(v);
    v.choice("states", states, {"npy", "json"},
             "per-state arrays (scores, diagnostics, coordinates): npy (sidecar files) or json (inline)");
  }
};

/// Every logged move must be one the map allows (a move through a wall or between non-neighbours
/// means the log and the map disagree): refused at the first one, or with --allow-impossible-moves
/// counted in a note and replayed as logged.
void check_logged_moves(const LoggedExperience& log, std::shared_ptr<const GridMap> map, const DetectOptions& o,
                        std::ostream& err) {
  const std::vector<std::size_t> rows = impossible_moves(log.columns(), GridWorld(map));
  if (rows.empty()) return;
  const std::size_t first = rows.front();
  const std::string what = fmt::format(
      "{} of {} logged moves are impossible on '{}' (through a wall or between non-neighbours), the first from "
      "state {} to {}",
      rows.size(), log.size(), map->name(), log.state[first], log.next_state[first]);
  if (!o.allow_impossible_moves)
    throw ParseError(log.source_name, first < log.lines.size() ? log.lines[first] : 0, 0,
                     what +
                         "; check that the log belongs to this map, or replay it anyway with "
                         "--allow-impossible-moves");
  err << "note: " << escape_for_message(log.source_name) << ": " << what << "; replayed as logged\n";
}

/// Runs the detection: under mpirun this rank's share of the runs, a replayed log, or the
/// built-in agent. Returns nothing on MPI ranks other than 0 (they end without output).
std::optional<SweepResult> detect_runs(const DetectOptions& o, SweepConfig& config,
                                       const std::shared_ptr<const GridMap>& map, CommandRun& run, Streams& io) {
  if (mpi::distributed()) {
    // Under mpirun: this rank's share of the runs, then every run on rank 0 (docs/mpi.md).
    std::vector<RunResult> completed(sweep_task_count(config));
    if (!mpi::distributed_sweep(config, completed, run.progress())) return std::nullopt;
    SweepResult result = score_sweep(config, std::move(completed));
    run.progress().finish();
    return result;
  }
  if (!o.transitions.empty()) {
    // Logged experience (docs/transitions-format.md) instead of the built-in agent: the sources
    // see a SARSA learner with this run's settings replayed on the log.
    if (config.runs != 1) throw ConfigError("runs", "--transitions replays one log: --runs must be 1");
    const LoggedExperience log = load_transitions_csv(o.transitions);
    validate_transitions_file(log, map->num_states(), map->num_actions());
    check_logged_moves(log, map, o, io.err);
    config.run.episodes = std::max(1, count_episodes(log.columns()));
    return replay_detection(config, all_sources(), log.columns());
  }
  const long long total_episodes = static_cast<long long>(config.runs) * config.run.episodes;
  SweepResult result = run_sweep(config, all_sources(), [&](int done, int) {
    run.progress().update(static_cast<long long>(done) * config.run.episodes, total_episodes);
  });
  run.progress().finish();
  return result;
}

/// How the experience came about, for titles: the slip of a run, or the replayed log.
std::string setting_text(const DetectOptions& o) {
  return o.transitions.empty() ? fmt::format("p={}", o.slip) : std::string("replayed log");
}

/// result.json and the CSV rows of stdout: every run's subgoals and scores, and the summary.
struct DetectDocument {
  nlohmann::json config;  ///< the configuration that ran (a replay sets the episodes)
  nlohmann::json doc;
  std::vector<std::vector<std::string>> csv;
};

DetectDocument detect_document(const DetectOptions& o, const SweepConfig& config, const SweepResult& result,
                               const GridMap& map) {
  const std::vector<std::string>& sources = config.sources;
  const bool states_in_json = o.states == "json";
  const TruthIndex truth(result.truths.front());
  const nlohmann::json config_json = sweep_to_json(config);  // after a replay set the episodes
  nlohmann::json doc = {{"command", "detect"}, {"config", config_json}};
  if (!o.transitions.empty()) doc["transitions"] = o.transitions;
  // Per-state arrays: inline with --states json, else in .npy sidecars (docs/result-format.md).
  const std::vector<std::string> source_stems = unique_file_stems(sources);
  if (states_in_json) {
    doc["coords"] = nlohmann::json::array();
    for (StateId s = 0; s < map.num_states(); ++s) {
      if (map.motion() == Motion::heading)
        for (int h = 0; h < 4; ++h) doc["coords"].push_back({map.cell(s).row, map.cell(s).col, h});
      else
        doc["coords"].push_back({map.cell(s).row, map.cell(s).col});
    }
  } else {
    doc["coords"] = coords_entry(map, "coords.npy");
  }
  // The doorway cells (under heading motion: the cells, whatever the heading).
  doc["ground_truth"] = nlohmann::json::array();
  for (const auto& group : map.bottleneck_groups()) {
    nlohmann::json cells = nlohmann::json::array();
    for (StateId s : group) cells.push_back({map.cell(s).row, map.cell(s).col});
    doc["ground_truth"].push_back(std::move(cells));
  }
  doc["runs"] = nlohmann::json::array();
  std::vector<std::vector<std::string>> csv = {
      {"source", "run", "seed", "tolerance", "detected", "correct", "precision", "recall", "f1", "path_recall"}};
  for (const RunResult& run : result.runs) {
    nlohmann::json rj = run_json(config, run, true, states_in_json);
    if (!states_in_json) point_at_state_sidecars(rj, run, sources, source_stems, "");
    for (std::size_t k = 0; k < sources.size(); ++k) {
      const std::vector<Cell> cells = subgoal_cells(map, run.history[k].back().subgoals);  // heading: the cells
      nlohmann::json metrics = nlohmann::json::object();
      for (int tol = 0; tol < 2; ++tol) {
        const DetectionScore sc = score_detection(cells, truth, tol);
        metrics[fmt::format("r{}", tol)] = {
            {"detected", sc.detected}, {"correct", sc.correct}, {"precision", sc.precision},
            {"recall", sc.recall},     {"f1", sc.f1},           {"path_recall", sc.path_recall}};
        csv.push_back({sources[k], std::to_string(run.run), std::to_string(run.seed), std::to_string(tol),
                       std::to_string(sc.detected), std::to_string(sc.correct), fmt::format("{:.6g}", sc.precision),
                       fmt::format("{:.6g}", sc.recall), fmt::format("{:.6g}", sc.f1),
                       fmt::format("{:.6g}", sc.path_recall)});
      }
      rj["sources"][sources[k]]["metrics"] = metrics;
    }
    doc["runs"].push_back(rj);
  }
  doc["summary"] = nlohmann::json::array();
  for (const MetricRow& row : result.metrics) doc["summary"].push_back(metric_json(config, row));

  return {config_json, std::move(doc), std::move(csv)};
}

/// The result set: result.json, the manifest, the per-state sidecars and the heatmaps, committed as a whole.
void write_detect_files(const DetectOptions& o, const SweepConfig& config, const SweepResult& result,
                        const DetectDocument& d, const GridMap& map, OutputSet& out, const Streams& io) {
  const std::vector<std::string>& sources = config.sources;
  const bool states_in_json = o.states == "json";
  const std::vector<std::string> source_stems = unique_file_stems(sources);
  const std::vector<figures::Format> figure_formats = figures::parse_formats(o.run.output.figure_format);
  // Everything is computed: results first, then the sidecars and the figures.
  out.write("result.json", d.doc.dump(1) + "\n");
  out.write("manifest.json", make_manifest("detect", io.argv, d.config).dump(1) + "\n");
  if (!states_in_json) {
    out.write("coords.npy", coords_npy(map));
    std::vector<const RunResult*> runs;
    for (const RunResult& run : result.runs) runs.push_back(&run);
    for (const auto& [name, bytes] : state_sidecars(runs, source_stems, "")) out.write(name, bytes);
  }
  for (std::size_t k = 0; k < sources.size(); ++k) {
    const RunResult& first = result.runs.front();
    out.write_figure(
        fmt::format("heatmap-{}", source_stems[k]),
        [&] {
          return score_map_figure(map, first.final_scores[k], first.history[k].back().subgoals,
                                  fmt::format("{} on {}, {}, episode {}, seed {}", sources[k], map.name(),
                                              setting_text(o), config.run.episodes, first.seed),
                                  true, 12.0, fmt::format("{} score", sources[k]));
        },
        figure_formats);
    if (result.runs.size() > 1) {
      out.write_figure(
          fmt::format("heatmap-{}-mean", source_stems[k]),
          [&] {
            std::vector<double> mean(first.final_scores[k].size(), 0.0);
            for (const RunResult& run : result.runs)
              for (std::size_t s = 0; s < mean.size(); ++s)
                mean[s] += run.final_scores[k][s] / static_cast<double>(result.runs.size());
            return score_map_figure(
                map, mean, {},
                fmt::format("{} on {}: mean score over {} runs", sources[k], map.name(), result.runs.size()), true,
                12.0, fmt::format("mean {} score", sources[k]));
          },
          figure_formats);
    }
  }
}

/// The console table per source: each run's subgoals and scores, the intervals, the evolution of run 0.
void print_detect(const DetectOptions& o, const SweepConfig& config, const SweepResult& result, const DetectDocument& d,
                  const GridMap& map, std::ostream& out) {
  const std::vector<std::string>& sources = config.sources;
  const bool states_in_json = o.states == "json";
  const TruthIndex truth(result.truths.front());
  if (o.run.output.format == "json") {
    out << d.doc.dump(1) << "\n";
    return;
  }
  if (o.run.output.format == "csv") {
    out << format_csv(d.csv);
    return;
  }
  for (std::size_t k = 0; k < sources.size(); ++k) {
    // A replayed log was not run here: no slip, its own episodes (the schedule drives the replayed SARSA).
    if (o.transitions.empty())
      out << fmt::format("{} on {} (p = {}, {} episodes, {} run{}, seed {}, schedule {}{})\n", sources[k], map.name(),
                         o.slip, config.run.episodes, config.runs, config.runs == 1 ? "" : "s", config.seed,
                         o.run.schedule, experience_note(config.run.experience));
    else
      out << fmt::format("{} on {} (replayed log {}: {} episodes, seed {}, schedule {})\n", sources[k], map.name(),
                         escape_for_message(o.transitions), config.run.episodes, config.seed, o.run.schedule);
    std::vector<std::vector<std::string>> rows = {{"run", "seed",
                                                   fmt::format("subgoals after episode {}", config.run.episodes), "P@0",
                                                   "R@0", "F1@0", "P@1", "R@1", "F1@1"}};
    for (const RunResult& run : result.runs) {
      const std::vector<Cell> cells = subgoal_cells(map, run.history[k].back().subgoals);
      const DetectionScore s0 = score_detection(cells, truth, 0), s1 = score_detection(cells, truth, 1);
      rows.push_back(
          {std::to_string(run.run), std::to_string(run.seed), cells_text(map, run.history[k].back().subgoals),
           fmt::format("{:.2f}", s0.precision), fmt::format("{:.2f}", s0.recall), fmt::format("{:.2f}", s0.f1),
           fmt::format("{:.2f}", s1.precision), fmt::format("{:.2f}", s1.recall), fmt::format("{:.2f}", s1.f1)});
    }
    out << format_table(rows);
    const MetricRow& m = result.metrics[k];
    if (config.runs > 1) {
      out << fmt::format(
          "mean [95% interval] over {} runs: precision@1 {}, recall@1 {}, F1@1 {}, F1@0 {}, doorway hit@1 {}\n",
          config.runs, interval_text(m.precision[1]), interval_text(m.recall[1]), interval_text(m.f1[1]),
          interval_text(m.f1[0]), interval_text(m.hit));
    }
    out << fmt::format("detection latency (tolerance 1): {} (persistent in {:.0f}% of runs)\n",
                       interval_text(m.latency, 1), 100.0 * m.latency_defined);
    out << fmt::format("\nhow the subgoals evolved (run 0, seed {}):\n", result.runs.front().seed);
    std::vector<std::vector<std::string>> evolution = {{"episode", "steps", "threshold", "subgoals"}};
    const RunResult& first = result.runs.front();
    for (std::size_t e = 0; e < first.history[k].size(); ++e) {
      const auto& h = first.history[k][e];
      evolution.push_back({std::to_string(e + 1), std::to_string(first.episodes[e].steps),
                           h.threshold ? fmt::format("{:g}", *h.threshold) : "-", cells_text(map, h.subgoals)});
    }
    out << format_table(evolution) << "\n";
  }
  if (!o.run.output.out.empty())
    out << fmt::format("wrote {}/result.json, manifest.json, {}heatmaps\n", o.run.output.out,
                       states_in_json ? "" : "per-state .npy files and ");
}

/// The flags of a run that a replayed log does not have (it was not run here): refused with
/// --transitions rather than silently ignored.
void refuse_run_flags_with_a_log(const DetectOptions& o, const CLI::App& sub) {
  if (o.transitions.empty()) return;
  for (const char* flag : {"slip", "episodes", "start", "acting", "max-steps", "experience", "experience-param"})
    if (sub.count(std::string("--") + flag) > 0)
      throw ConfigError(flag, fmt::format("--{} describes a run, and a replayed log was not run here (its episodes "
                                          "and moves are the log's): drop --{} or --transitions",
                                          flag, flag));
}

int run_detect(const DetectOptions& o, Streams& io, const CLI::App& sub) {
  refuse_run_flags_with_a_log(o, sub);
  auto map = resolve_map(o.env, o.map);
  if (!o.transitions.empty() && map->motion() == Motion::heading)
    throw ConfigError("transitions",
                      fmt::format("'{}' has heading motion: a log of (cell, heading) states is replayed through "
                                  "Python's Source on the rooms' state graph (docs/heading-rooms.md), not by "
                                  "--transitions",
                                  map->name()));
  const auto sources = expand_list("source", o.source, all_sources().names());
  SweepConfig config = make_sweep(o.run, {map}, sources, {o.slip});
  if (o.allow_impossible_moves && o.transitions.empty())
    throw ConfigError("allow-impossible-moves", "applies to a replayed log only: give --transitions FILE");
  // A replayed log's length, not episodes x cap, bounds what it shows the sources.
  check_source_selection(all_sources(), config.maps, config.sources, config.source_params, config.seed,
                         o.transitions.empty() ? &config.run : nullptr);
  if (mpi::is_root()) note_fast_kernel_fallback(source_params_json(config.source_params), io.err);
  if (!o.transitions.empty() && mpi::distributed())
    throw ConfigError("transitions", "--transitions replays one log in one process: run it without mpirun");
  if (mpi::distributed()) config.validate();  // run_sweep's own check, before the ranks start work
  CommandRun run({"detect",
                  &o.run.output,
                  false,
                  false,
                  {},
                  [&] {
                    return nlohmann::json({{"config", sweep_to_json(config)}, {"version", library_version()}}).dump();
                  }},
                 io);
  const std::optional<SweepResult> result = detect_runs(o, config, map, run, io);
  if (!result) return 0;
  const DetectDocument document = detect_document(o, config, *result, *map);
  int code = 0;
  if (OutputSet* output = run.output()) {
    write_detect_files(o, config, *result, document, *map, *output, io);
    code = run.commit(nullptr, 0);
  }
  print_detect(o, config, *result, document, *map, io.out);
  return code;
}

}  // namespace

Command make_detect_command() {
  return listed_command<DetectOptions>(
      "detect", "run subgoal sources on one environment and score them against its ground truth", run_detect);
}

}  // namespace subgoal::cli
