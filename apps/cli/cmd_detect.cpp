// `subgoal detect`: run one or more sources on one environment, score the subgoals against the
// map's ground truth, and write JSON, a manifest and heatmaps.
#include <cmath>
#include <ostream>

#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include "cli/command.hpp"
#include "cli/common.hpp"
#include "cli/figures.hpp"
#include "cli/result_json.hpp"
#include "cli/run_options.hpp"
#include "subgoal/error.hpp"
#include "subgoal/io.hpp"

namespace subgoal::cli {
namespace {

struct DetectOptions {
  std::string env;
  std::string map;
  std::string source = "free-energy";
  double slip = 0.33;
  RunOptions run;
  std::vector<std::string> argv;
};

std::vector<std::string> source_names() {
  std::vector<std::string> names;
  for (const auto& e : all_sources().entries()) names.push_back(e.name);
  return names;
}

int run_detect(const DetectOptions& o, Streams& io) {
  auto map = resolve_map(o.env, o.map);
  const auto sources = expand_list("source", o.source, source_names());
  require_in_range("slip", o.slip, 0.0, 1.0);
  SweepConfig config = make_sweep(o.run, {map}, sources, {o.slip});

  ProgressBar bar(io.err, "detect", progress_enabled(io.err, o.run.progress ? 1 : (o.run.no_progress ? -1 : 0)));
  const long long total_episodes = static_cast<long long>(config.runs) * config.run.episodes;
  const SweepResult result = run_sweep(config, all_sources(), [&](int done, int) {
    bar.update(static_cast<long long>(done) * config.run.episodes, total_episodes);
  });
  bar.finish();

  const GroundTruth& truth = result.truths.front();
  nlohmann::json doc = {{"command", "detect"}, {"config", sweep_to_json(config)}};
  doc["coords"] = nlohmann::json::array();
  for (StateId s = 0; s < map->num_states(); ++s) doc["coords"].push_back({map->cell(s).row, map->cell(s).col});
  doc["ground_truth"] = nlohmann::json::array();
  for (const auto& group : map->bottleneck_groups()) doc["ground_truth"].push_back(cells_json(*map, group));
  doc["runs"] = nlohmann::json::array();
  std::vector<std::vector<std::string>> csv = {
      {"source", "run", "seed", "tolerance", "detected", "correct", "precision", "recall", "f1", "path_recall"}};
  for (const RunResult& run : result.runs) {
    nlohmann::json rj = run_json(config, run);
    for (std::size_t k = 0; k < sources.size(); ++k) {
      std::vector<Cell> cells;
      for (StateId s : run.history[k].back().subgoals) cells.push_back(map->cell(s));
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

  // Files: everything is computed; now write, each file atomically.
  if (!o.run.out.empty()) {
    ensure_directory(o.run.out);
    const std::vector<figures::Format> figure_formats = figures::parse_formats(o.run.figure_format);
    for (std::size_t k = 0; k < sources.size(); ++k) {
      const RunResult& first = result.runs.front();
      figures::write_figure(score_map_figure(*map, first.final_scores[k], first.history[k].back().subgoals,
                                             fmt::format("{} on {}, p={}, episode {}, seed {}", sources[k], map->name(),
                                                         o.slip, config.run.episodes, first.seed),
                                             true, 12.0, fmt::format("{} score", sources[k])),
                            fmt::format("{}/heatmap-{}", o.run.out, sources[k]), figure_formats);
      if (result.runs.size() > 1) {
        std::vector<double> mean(static_cast<std::size_t>(map->num_states()), 0.0);
        for (const RunResult& run : result.runs)
          for (std::size_t s = 0; s < mean.size(); ++s)
            mean[s] += run.final_scores[k][s] / static_cast<double>(result.runs.size());
        figures::write_figure(score_map_figure(*map, mean, {},
                                               fmt::format("{} on {}: mean score over {} runs", sources[k], map->name(),
                                                           result.runs.size()),
                                               true, 12.0, fmt::format("mean {} score", sources[k])),
                              fmt::format("{}/heatmap-{}-mean", o.run.out, sources[k]), figure_formats);
      }
    }
    write_json(o.run.out + "/result.json", doc);
    write_json(o.run.out + "/manifest.json", make_manifest("detect", o.argv, sweep_to_json(config)));
  }

  if (o.run.format == "json") {
    io.out << doc.dump(1) << "\n";
    return 0;
  }
  if (o.run.format == "csv") {
    io.out << format_csv(csv);
    return 0;
  }
  for (std::size_t k = 0; k < sources.size(); ++k) {
    io.out << fmt::format("{} on {} (p = {}, {} episodes, {} run{}, seed {}, schedule {})\n", sources[k], map->name(),
                          o.slip, config.run.episodes, config.runs, config.runs == 1 ? "" : "s", config.seed,
                          o.run.schedule);
    std::vector<std::vector<std::string>> rows = {{"run", "seed",
                                                   fmt::format("subgoals after episode {}", config.run.episodes), "P@0",
                                                   "R@0", "F1@0", "P@1", "R@1", "F1@1"}};
    for (const RunResult& run : result.runs) {
      std::vector<Cell> cells;
      for (StateId s : run.history[k].back().subgoals) cells.push_back(map->cell(s));
      const DetectionScore s0 = score_detection(cells, truth, 0), s1 = score_detection(cells, truth, 1);
      rows.push_back(
          {std::to_string(run.run), std::to_string(run.seed), cells_text(*map, run.history[k].back().subgoals),
           fmt::format("{:.2f}", s0.precision), fmt::format("{:.2f}", s0.recall), fmt::format("{:.2f}", s0.f1),
           fmt::format("{:.2f}", s1.precision), fmt::format("{:.2f}", s1.recall), fmt::format("{:.2f}", s1.f1)});
    }
    io.out << format_table(rows);
    const MetricRow& m = result.metrics[k];
    if (config.runs > 1) {
      io.out << fmt::format(
          "mean [95% interval] over {} runs: precision@1 {}, recall@1 {}, F1@1 {}, F1@0 {}, doorway hit@1 {}\n",
          config.runs, interval_text(m.precision[1]), interval_text(m.recall[1]), interval_text(m.f1[1]),
          interval_text(m.f1[0]), interval_text(m.hit));
    }
    io.out << fmt::format("detection latency (tolerance 1): {} (persistent in {:.0f}% of runs)\n",
                          interval_text(m.latency, 1), 100.0 * m.latency_defined);
    io.out << fmt::format("\nhow the subgoals evolved (run 0, seed {}):\n", result.runs.front().seed);
    std::vector<std::vector<std::string>> evolution = {{"episode", "steps", "threshold", "subgoals"}};
    const RunResult& first = result.runs.front();
    for (std::size_t e = 0; e < first.history[k].size(); ++e) {
      const auto& h = first.history[k][e];
      evolution.push_back({std::to_string(e + 1), std::to_string(first.episodes[e].steps),
                           h.threshold ? fmt::format("{:g}", *h.threshold) : "-", cells_text(*map, h.subgoals)});
    }
    io.out << format_table(evolution) << "\n";
  }
  if (!o.run.out.empty()) io.out << fmt::format("wrote {}/result.json, manifest.json and heatmaps\n", o.run.out);
  return 0;
}

}  // namespace

Command make_detect_command() {
  return {
      "detect", "run subgoal sources on one environment and score them against its ground truth",
      [](CLI::App& sub, Streams& io) -> std::function<int()> {
        auto o = std::make_shared<DetectOptions>();
        sub.add_option("--env", o->env, "built-in environment (see `subgoal list`)");
        sub.add_option("--map", o->map, "map file (format: docs/map-format.md)");
        sub.add_option("--source", o->source, "source name, or a comma-separated list, or all")->capture_default_str();
        sub.add_option("--slip", o->slip, "probability p that an action fails, in [0, 1]")->capture_default_str();
        add_run_options(sub, o->run);
        return [o, &io]() {
          o->argv = io.argv;
          return run_detect(*o, io);
        };
      }};
}

}  // namespace subgoal::cli
