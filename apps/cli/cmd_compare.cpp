// `subgoal compare`: every selected source on every selected room and slip level, fed the same
// experience per run; a metrics table, JSON/CSV results, a manifest and a figure grid per room.
#include <cmath>
#include <ostream>

#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include "cli/checkpoint.hpp"
#include "cli/command.hpp"
#include "cli/common.hpp"
#include "cli/figures.hpp"
#include "cli/output_set.hpp"
#include "cli/result_json.hpp"
#include "cli/run_options.hpp"
#include "cli/validate.hpp"
#include "subgoal/benchmark_rooms.hpp"
#include "subgoal/error.hpp"
#include "subgoal/io.hpp"
#include "subgoal/study/parallel.hpp"

namespace subgoal::cli {
namespace {

struct CompareOptions {
  std::string envs = "all";
  std::vector<std::string> map_files;
  std::string sources = "all";
  std::string slips = "0,0.1,0.33,0.5";
  std::string checkpoints;
  bool save_history = false;
  bool resume = false;
  RunOptions run;
};

std::string slip_label(double p) { return fmt::format("{:g}", p); }

int run_compare(CompareOptions o, Streams& io) {
  std::vector<std::string> room_names;
  for (const auto& room : benchmark_rooms()) room_names.emplace_back(room.name);
  for (const auto& room : benchmark_rooms()) room_names.emplace_back(room.alias);
  std::vector<std::shared_ptr<const GridMap>> maps;
  if (!o.envs.empty() && o.envs != "none") {
    std::vector<std::string> canonical;
    for (const auto& name : expand_list("envs", o.envs, room_names)) {
      const std::string c = canonical_room_name(name);
      if (std::find(canonical.begin(), canonical.end(), c) == canonical.end()) canonical.push_back(c);
    }
    // "all" lists versioned names and aliases; keep each room once, in the suite's order.
    for (const auto& room : benchmark_rooms())
      if (std::find(canonical.begin(), canonical.end(), std::string(room.name)) != canonical.end())
        maps.push_back(std::make_shared<const GridMap>(load_benchmark_room(room.name)));
  }
  for (const auto& file : o.map_files) maps.push_back(load_map_file(file));
  check_map_names(maps);
  std::vector<std::string> all_names;
  for (const auto& e : all_sources().entries()) all_names.push_back(e.name);
  const auto sources = expand_list("sources", o.sources, all_names);
  const std::vector<double> slips = parse_real_list("slips", o.slips, 0.0, 1.0);
  require_unique_reals("slips", slips);  // a repeated level would be a duplicate row
  SweepConfig config = make_sweep(o.run, maps, sources, slips);
  if (!o.checkpoints.empty())
    for (double c : parse_real_list("checkpoints", o.checkpoints, 1, config.run.episodes)) {
      if (std::find(config.checkpoints.begin(), config.checkpoints.end(), static_cast<int>(c)) !=
          config.checkpoints.end())
        throw ConfigError("checkpoints", fmt::format("{} is listed twice (each value may appear once)", c));
      if (c != std::floor(c)) throw ConfigError("checkpoints", fmt::format("{} is not an episode number", c));
      config.checkpoints.push_back(static_cast<int>(c));
    }
  config.validate();
  check_source_selection(all_sources(), config.maps, config.sources, config.source_params, config.seed);
  if (o.resume && o.run.out.empty())
    throw ConfigError("resume", "--resume needs --out DIR (the checkpoints live beside it)");
  // The output folder is checked (and its staging folder made) before any work.
  std::optional<OutputSet> output;
  std::optional<Checkpoints> checkpoints;
  if (!o.run.out.empty()) {
    output.emplace(o.run.out);
    checkpoints.emplace(
        o.run.out,
        nlohmann::json({{"command", "compare"}, {"config", sweep_to_json(config)}, {"version", library_version()}}),
        o.resume);
  }

  ProgressBar bar(io.err, "compare", progress_enabled(io.err, o.run.progress ? 1 : (o.run.no_progress ? -1 : 0)));
  // Every run is stored as soon as it completes, so `--resume` after a kill redoes none of them.
  const std::size_t total = sweep_task_count(config);
  std::vector<RunResult> completed(total);
  std::vector<std::size_t> missing;
  for (std::size_t t = 0; t < total; ++t) {
    const auto stored = checkpoints ? checkpoints->load(t) : std::nullopt;
    if (stored)
      completed[t] = run_result_from_json(*stored);
    else
      missing.push_back(t);
  }
  study::ProgressReporter reporter(static_cast<long long>(total),
                                   [&](long long done, long long all) { bar.update(done, all); });
  reporter.add(static_cast<long long>(total - missing.size()));
  study::for_each_run(missing.size(), config.threads, [&](std::size_t i) {
    const std::size_t t = missing[i];
    completed[t] = run_sweep_task(config, all_sources(), t);
    if (checkpoints) checkpoints->save(t, run_result_to_json(completed[t]));
    reporter.add(1);
  });
  const SweepResult result = score_sweep(config, std::move(completed));
  bar.finish();

  // The table: one row per (room, slip, source) at the last checkpoint.
  const int last_checkpoint = config.checkpoints.empty() ? config.run.episodes : config.checkpoints.back();
  std::vector<std::vector<std::string>> table = {{"env", "p", "source", "F1@1", "P@1", "R@1", "F1@0", "path-R@1",
                                                  "hit@1", "subgoals", "latency@1", "change-rate"}};
  std::vector<std::vector<std::string>> csv = {{"env", "slip", "source", "episode", "metric", "mean", "lo", "hi", "n"}};
  nlohmann::json metrics = nlohmann::json::array();
  for (const MetricRow& row : result.metrics) {
    const std::string env = config.maps[row.map_index]->name();
    const std::string slip = slip_label(config.slips[row.slip_index]);
    const std::string& source = config.sources[row.source_index];
    metrics.push_back(metric_json(config, row));
    auto add_csv = [&](const std::string& metric, const Interval& i) {
      csv.push_back({env, slip, source, std::to_string(row.checkpoint), metric, fmt::format("{:.6g}", i.mean),
                     fmt::format("{:.6g}", i.lo), fmt::format("{:.6g}", i.hi), std::to_string(i.n)});
    };
    for (int tol = 0; tol < 2; ++tol) {
      add_csv(fmt::format("precision_r{}", tol), row.precision[tol]);
      add_csv(fmt::format("recall_r{}", tol), row.recall[tol]);
      add_csv(fmt::format("f1_r{}", tol), row.f1[tol]);
      add_csv(fmt::format("path_recall_r{}", tol), row.path_recall[tol]);
    }
    add_csv("detected", row.detected);
    add_csv("latency_r1", row.latency);
    add_csv("change_rate", row.change_rate);
    add_csv("doorway_hit_r1", row.hit);
    if (row.checkpoint != last_checkpoint) continue;
    table.push_back({env, slip, source, interval_text(row.f1[1]), interval_text(row.precision[1]),
                     interval_text(row.recall[1]), interval_text(row.f1[0]), interval_text(row.path_recall[1]),
                     interval_text(row.hit), interval_text(row.detected, 1),
                     row.latency_defined > 0
                         ? fmt::format("{} ({:.0f}%)", interval_text(row.latency, 1), 100 * row.latency_defined)
                         : "never",
                     interval_text(row.change_rate)});
  }

  nlohmann::json doc = {{"command", "compare"}, {"config", sweep_to_json(config)}, {"metrics", metrics}};
  nlohmann::json runs = nlohmann::json::array();
  for (const RunResult& run : result.runs) runs.push_back(run_json(config, run, o.save_history));
  doc["runs"] = std::move(runs);

  int code = 0;
  if (output) {
    // Results first, figures after: a figure that cannot be drawn loses nothing else.
    output->write("results.json", doc.dump(1) + "\n");
    output->write("results.csv", format_csv(csv));
    output->write("manifest.json",
                  make_manifest("compare", argv_without_resume(io.argv), sweep_to_json(config)).dump(1) + "\n");
    // A figure grid per room and slip (the paper's Figure 9): rows = sources, columns = the scaled
    // score map and the detected subgoals, for run 0.
    std::vector<std::string> names;
    for (const auto& map : config.maps) names.push_back(map->name());
    const std::vector<std::string> stems = unique_file_stems(names);
    for (std::size_t m = 0; m < config.maps.size(); ++m) {
      for (std::size_t p = 0; p < config.slips.size(); ++p) {
        const RunResult& run = result.runs[(m * config.slips.size() + p) * static_cast<std::size_t>(config.runs)];
        output->write_figure(fmt::format("figure-{}-p{}.png", stems[m], slip_label(config.slips[p])), [&] {
          std::vector<std::vector<plot::Image>> panels;
          for (std::size_t k = 0; k < sources.size(); ++k) {
            const auto& subgoals = run.history[k].back().subgoals;
            panels.push_back({render_score_map(*config.maps[m], run.final_scores[k], {}, "", true, 14),
                              render_score_map(*config.maps[m], run.final_scores[k], subgoals, "", false, 14)});
          }
          const std::string title = fmt::format("{}, p = {}, episode {}, run 0 (seed {})", config.maps[m]->name(),
                                                slip_label(config.slips[p]), config.run.episodes, run.seed);
          return plot::compose_grid(panels, sources, {"scaled score", "detected subgoals"}, title);
        });
      }
    }
    output->commit();
    checkpoints->remove();
    code = report_figure_failures(*output, io.err);
  }

  if (o.run.format == "json") {
    io.out << nlohmann::json({{"config", doc["config"]}, {"metrics", doc["metrics"]}}).dump(1) << "\n";
  } else if (o.run.format == "csv") {
    io.out << format_csv(csv);
  } else {
    io.out << fmt::format(
        "{} sources x {} rooms x {} slip levels x {} runs x {} episodes (seed {}, schedule {}); "
        "mean [95% interval] over runs at episode {}\n",
        sources.size(), config.maps.size(), config.slips.size(), config.runs, config.run.episodes, config.seed,
        o.run.schedule, last_checkpoint);
    io.out << format_table(table);
    if (!o.run.out.empty())
      io.out << fmt::format("wrote {}/results.json, results.csv, manifest.json and {} figures\n", o.run.out,
                            config.maps.size() * config.slips.size() - output->figure_failures().size());
  }
  return code;
}

}  // namespace

Command make_compare_command() {
  return {"compare", "compare sources on the benchmark rooms and slip levels, on the same experience",
          [](CLI::App& sub, Streams& io) -> std::function<int()> {
            auto o = std::make_shared<CompareOptions>();
            o->run.runs = 10;
            sub.add_option("--envs", o->envs, "comma-separated built-in rooms, or all")->capture_default_str();
            sub.add_option("--map", o->map_files, "also a map file (repeatable; use --envs none for files only)");
            sub.add_option("--sources", o->sources, "comma-separated sources, or all (see `subgoal list`)")
                ->capture_default_str();
            sub.add_option("--slips", o->slips, "comma-separated slip probabilities, each in [0, 1]")
                ->capture_default_str();
            sub.add_option("--checkpoints", o->checkpoints,
                           "comma-separated episodes at which to score (default: the last)");
            sub.add_flag("--save-history", o->save_history,
                         "also store every run's subgoals after every episode in results.json");
            sub.add_flag("--resume", o->resume,
                         "continue a killed run with the same arguments: completed runs are loaded, not redone");
            add_run_options(sub, o->run);
            return [o, &io]() { return run_compare(*o, io); };
          }};
}

}  // namespace subgoal::cli
