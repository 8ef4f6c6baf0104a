// `subgoal compare`: every selected source on every selected room and slip level, fed the same
// experience per run; a metrics table, JSON/CSV results, a manifest and a figure grid per room.
#include <cmath>
#include <ostream>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <CLI/CLI.hpp>

#include "cli/command.hpp"
#include "cli/common.hpp"
#include "cli/figures.hpp"
#include "cli/result_json.hpp"
#include "cli/run_options.hpp"
#include "subgoal/benchmark_rooms.hpp"
#include "subgoal/error.hpp"
#include "subgoal/io.hpp"
#include "subgoal/room_generator.hpp"
#include "subgoal/study/pooled.hpp"

namespace subgoal::cli {
namespace {

struct CompareOptions {
  std::string envs = "all";
  std::vector<std::string> map_files;
  std::string sources = "all";
  std::string slips = "0,0.1,0.33,0.5";
  std::string checkpoints;
  bool save_history = false;
  RunOptions run;
};

std::string slip_label(double p) { return fmt::format("{:g}", p); }

// The comma-separated items of an --envs list, trimmed, empty ones dropped.
std::vector<std::string> split_env_items(const std::string& text) {
  std::vector<std::string> items;
  std::size_t begin = 0;
  while (begin <= text.size()) {
    const std::size_t end = std::min(text.find(',', begin), text.size());
    std::string item = text.substr(begin, end - begin);
    item.erase(0, item.find_first_not_of(' '));
    item.erase(item.find_last_not_of(' ') + 1);
    if (!item.empty()) items.push_back(std::move(item));
    begin = end + 1;
  }
  return items;
}

int run_compare(CompareOptions o, Streams& io) {
  std::vector<std::string> room_names;
  for (const auto& room : benchmark_rooms()) room_names.emplace_back(room.name);
  for (const auto& room : benchmark_rooms()) room_names.emplace_back(room.alias);
  // Generated maps (rooms-v1:seed=N, :seeds=A..B, :dev, :test) are split off first; the rest of
  // the list names built-in rooms as before.
  std::vector<std::string> generated, builtin;
  for (const auto& item : split_env_items(o.envs)) {
    if (!is_generated_rooms_name(item)) {
      builtin.push_back(item);
      continue;
    }
    for (auto& name : expand_generated_rooms(item))
      if (std::find(generated.begin(), generated.end(), name) == generated.end()) generated.push_back(std::move(name));
  }
  if (!generated.empty()) o.envs = builtin.empty() ? "none" : fmt::format("{}", fmt::join(builtin, ","));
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
  for (const auto& name : generated) maps.push_back(std::make_shared<const GridMap>(load_generated_rooms(name)));
  for (const auto& file : o.map_files) maps.push_back(std::make_shared<const GridMap>(GridMap::load(file)));
  std::vector<std::string> all_names;
  for (const auto& e : all_sources().entries()) all_names.push_back(e.name);
  const auto sources = expand_list("sources", o.sources, all_names);
  SweepConfig config = make_sweep(o.run, maps, sources, parse_real_list("slips", o.slips, 0.0, 1.0));
  if (!o.checkpoints.empty())
    for (double c : parse_real_list("checkpoints", o.checkpoints, 1, config.run.episodes)) {
      if (c != std::floor(c)) throw ConfigError("checkpoints", fmt::format("{} is not an episode number", c));
      config.checkpoints.push_back(static_cast<int>(c));
    }
  config.validate();

  ProgressBar bar(io.err, "compare", progress_enabled(io.err, o.run.progress ? 1 : (o.run.no_progress ? -1 : 0)));
  const SweepResult result = run_sweep(config, all_sources(), [&](int done, int total) { bar.update(done, total); });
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

  if (!o.run.out.empty()) {
    ensure_directory(o.run.out);
    // A figure grid per room and slip (the paper's Figure 9): rows = sources, columns = the scaled
    // score map and the detected subgoals, for run 0.
    for (std::size_t m = 0; m < config.maps.size(); ++m) {
      if (is_generated_rooms_name(config.maps[m]->name())) continue;  // hundreds of maps: no figures
      for (std::size_t p = 0; p < config.slips.size(); ++p) {
        const RunResult& run = result.runs[(m * config.slips.size() + p) * static_cast<std::size_t>(config.runs)];
        std::vector<std::vector<plot::Image>> panels;
        for (std::size_t k = 0; k < sources.size(); ++k) {
          const auto& subgoals = run.history[k].back().subgoals;
          panels.push_back({render_score_map(*config.maps[m], run.final_scores[k], {}, "", true, 14),
                            render_score_map(*config.maps[m], run.final_scores[k], subgoals, "", false, 14)});
        }
        const std::string title = fmt::format("{}, p = {}, episode {}, run 0 (seed {})", config.maps[m]->name(),
                                              slip_label(config.slips[p]), config.run.episodes, run.seed);
        write_png(plot::compose_grid(panels, sources, {"scaled score", "detected subgoals"}, title),
                  fmt::format("{}/figure-{}-p{}.png", o.run.out, config.maps[m]->name(), slip_label(config.slips[p])));
      }
    }
    write_json(o.run.out + "/results.json", doc);
    write_file_atomically(o.run.out + "/results.csv", format_csv(csv));
    write_json(o.run.out + "/manifest.json", make_manifest("compare", io.argv, sweep_to_json(config)));
  }

  // Generated maps: the table pooled over maps with the count-matched chance level (docs/held-out.md).
  std::string pooled_table;
  if (!generated.empty()) {
    std::vector<std::vector<std::string>> rows = {{"p", "source", "maps", "F1@0", "chance", "F1@1", "chance", "P@1",
                                                   "chance", "R@1", "chance", "path-R@1", "subgoals"}};
    std::vector<std::vector<std::string>> pooled_csv = {{"slip", "source", "maps", "metric", "mean", "lo", "hi"}};
    for (const PooledRow& row : pool_over_maps(config, result)) {
      const std::string slip = slip_label(config.slips[row.slip_index]);
      const std::string& source = config.sources[row.source_index];
      rows.push_back({slip, source, std::to_string(row.maps), interval_text(row.f1[0]), interval_text(row.chance_f1[0]),
                      interval_text(row.f1[1]), interval_text(row.chance_f1[1]), interval_text(row.precision[1]),
                      interval_text(row.chance_precision[1]), interval_text(row.recall[1]),
                      interval_text(row.chance_recall[1]), interval_text(row.path_recall[1]),
                      interval_text(row.detected, 1)});
      auto add = [&](const std::string& metric, const Interval& i) {
        pooled_csv.push_back({slip, source, std::to_string(row.maps), metric, fmt::format("{:.6g}", i.mean),
                              fmt::format("{:.6g}", i.lo), fmt::format("{:.6g}", i.hi)});
      };
      for (int tol = 0; tol < 2; ++tol) {
        add(fmt::format("f1_r{}", tol), row.f1[tol]);
        add(fmt::format("precision_r{}", tol), row.precision[tol]);
        add(fmt::format("recall_r{}", tol), row.recall[tol]);
        add(fmt::format("path_recall_r{}", tol), row.path_recall[tol]);
        add(fmt::format("chance_f1_r{}", tol), row.chance_f1[tol]);
        add(fmt::format("chance_precision_r{}", tol), row.chance_precision[tol]);
        add(fmt::format("chance_recall_r{}", tol), row.chance_recall[tol]);
      }
      add("detected", row.detected);
    }
    pooled_table = fmt::format(
        "pooled over the {} generated maps (mean [95% interval] over maps of the per-map mean "
        "over runs; chance = as many random non-goal cells):\n{}",
        generated.size(), format_table(rows));
    if (!o.run.out.empty()) write_file_atomically(o.run.out + "/pooled.csv", format_csv(pooled_csv));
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
    if (generated.empty()) io.out << format_table(table);
    io.out << pooled_table;
    if (!o.run.out.empty())
      io.out << fmt::format("wrote {}/results.json, results.csv, manifest.json and {} figures\n", o.run.out,
                            (config.maps.size() - generated.size()) * config.slips.size());
  }
  return 0;
}

}  // namespace

Command make_compare_command() {
  return {"compare", "compare sources on the benchmark rooms and slip levels, on the same experience",
          [](CLI::App& sub, Streams& io) -> std::function<int()> {
            auto o = std::make_shared<CompareOptions>();
            o->run.runs = 10;
            sub.add_option("--envs", o->envs,
                           "comma-separated built-in rooms, or all, and/or generated maps: rooms-v1:seed=N, "
                           "rooms-v1:seeds=A..B, rooms-v1:dev, rooms-v1:test (docs/held-out.md)")
                ->capture_default_str();
            sub.add_option("--map", o->map_files, "also a map file (repeatable; use --envs none for files only)");
            sub.add_option("--sources", o->sources, "comma-separated sources, or all (see `subgoal list`)")
                ->capture_default_str();
            sub.add_option("--slips", o->slips, "comma-separated slip probabilities, each in [0, 1]")
                ->capture_default_str();
            sub.add_option("--checkpoints", o->checkpoints,
                           "comma-separated episodes at which to score (default: the last)");
            sub.add_flag("--save-history", o->save_history,
                         "also store every run's subgoals after every episode in results.json");
            add_run_options(sub, o->run);
            return [o, &io]() { return run_compare(*o, io); };
          }};
}

}  // namespace subgoal::cli
