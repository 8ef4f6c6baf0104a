// `subgoal compare`: every selected source on every selected room and slip level, fed the same
// experience per run; a metrics table, JSON/CSV results, a manifest and a figure grid per room.
#include <algorithm>
#include <cmath>
#include <limits>
#include <ostream>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <CLI/CLI.hpp>

#include "cli/checkpoint.hpp"
#include "cli/command.hpp"
#include "cli/command_run.hpp"
#include "cli/common.hpp"
#include "cli/figures.hpp"
#include "cli/mpi.hpp"
#include "cli/output_set.hpp"
#include "cli/report.hpp"
#include "cli/result_json.hpp"
#include "cli/run_options.hpp"
#include "cli/validate.hpp"
#include "subgoal/benchmark_rooms.hpp"
#include "subgoal/error.hpp"
#include "subgoal/io.hpp"
#include "subgoal/room_generator.hpp"
#include "subgoal/study/parallel.hpp"
#include "subgoal/study/pooled.hpp"

namespace subgoal::cli {
namespace {

/// The names of the metrics of the console table, results.csv and `--sort`.
const FlagChoices& metric_names();

struct CompareOptions {
  std::string envs = "all";
  std::vector<std::string> map_files;
  std::string sources = "all";
  std::string slips = "0,0.1,0.33,0.5";  // the paper's four levels (Figure 9)
  std::string checkpoints;
  bool resume = false;
  RunOptions run = [] {
    RunOptions r;
    r.runs = 10;  // a leaderboard needs intervals
    return r;
  }();
  std::string table = "leaderboard";
  std::string metrics;  ///< empty: the default columns of the chosen table
  std::string sort = "f1_r1";
  bool save_history = false;

  template <class V>
  void visit(V& v) {
    v.text("envs", envs, envs_flag_help);
    v.texts("map", map_files, "also a map file (repeatable; use --envs none for files only)");
    v.text("sources", sources, "comma-separated sources, or all (see `subgoal list`)");
    v.text("slips", slips, "comma-separated slip probabilities, each in [0, 1]");
    v.text("checkpoints", checkpoints, "comma-separated episodes at which to score (default: the last)");
    run.visit(v);  // ends with the output group
    v.flag("resume", resume, "continue a killed run with the same arguments: completed runs are loaded, not redone");
    v.choice("table", table, {"leaderboard", "full"},
             "console table: leaderboard (one row per source) or full (every room, slip, source)");
    v.text("metrics", metrics, "comma-separated metric columns (results.csv names, e.g. f1_r1,doorway_hit_r1)");
    v.choice("sort", sort, metric_names(), "the metric that ranks the sources");
    v.flag("save-history", save_history, "also store every run's subgoals after every episode in results.json");
  }
};

std::string slip_label(double p) { return fmt::format("{:g}", p); }

/// A metric of a MetricRow by its results.csv name.
struct MetricInfo {
  std::string_view key;
  std::string_view header;  ///< short console name
  bool higher_is_better;
  bool proportion;  ///< Wilson interval (otherwise Student-t)
  int digits;
  const Interval& (*get)(const MetricRow&);
};

const std::vector<MetricInfo>& metric_infos() {
  static const std::vector<MetricInfo> infos = {
      {"f1_r1", "F1@1", true, false, 2, [](const MetricRow& r) -> const Interval& { return r.f1[1]; }},
      {"precision_r1", "P@1", true, false, 2, [](const MetricRow& r) -> const Interval& { return r.precision[1]; }},
      {"recall_r1", "R@1", true, false, 2, [](const MetricRow& r) -> const Interval& { return r.recall[1]; }},
      {"f1_r0", "F1@0", true, false, 2, [](const MetricRow& r) -> const Interval& { return r.f1[0]; }},
      {"precision_r0", "P@0", true, false, 2, [](const MetricRow& r) -> const Interval& { return r.precision[0]; }},
      {"recall_r0", "R@0", true, false, 2, [](const MetricRow& r) -> const Interval& { return r.recall[0]; }},
      {"path_recall_r1", "path-R@1", true, false, 2,
       [](const MetricRow& r) -> const Interval& { return r.path_recall[1]; }},
      {"path_recall_r0", "path-R@0", true, false, 2,
       [](const MetricRow& r) -> const Interval& { return r.path_recall[0]; }},
      {"doorway_hit_r1", "hit@1", true, true, 2, [](const MetricRow& r) -> const Interval& { return r.hit; }},
      {"detected", "subgoals", true, false, 1, [](const MetricRow& r) -> const Interval& { return r.detected; }},
      {"latency_r1", "latency@1", false, false, 1, [](const MetricRow& r) -> const Interval& { return r.latency; }},
      {"change_rate", "change-rate", false, false, 2,
       [](const MetricRow& r) -> const Interval& { return r.change_rate; }},
  };
  return infos;
}

const FlagChoices& metric_names() {
  static const FlagChoices names = [] {
    FlagChoices out;
    for (const MetricInfo& m : metric_infos()) out.push_back(m.key);
    return out;
  }();
  return names;
}

const MetricInfo& metric_info(const std::string& key, const std::string& parameter) {
  std::string allowed;
  for (const MetricInfo& m : metric_infos()) {
    if (m.key == key) return m;
    allowed += (allowed.empty() ? "" : ", ") + std::string(m.key);
  }
  throw ConfigError(parameter, fmt::format("'{}' is not a metric (allowed: {})", key, allowed));
}

std::vector<const MetricInfo*> parse_metrics(const std::string& list, const std::string& fallback) {
  std::vector<const MetricInfo*> out;
  const std::string& text = list.empty() ? fallback : list;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = text.find(',', start);
    out.push_back(
        &metric_info(text.substr(start, comma == std::string::npos ? std::string::npos : comma - start), "metrics"));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

bool is_anchor(const std::string& source) { return source == "oracle" || source == "random"; }

std::string mean_text(double v, int digits) { return std::isfinite(v) ? fmt::format("{:.{}f}", v, digits) : "n/a"; }

/// One source's row of the leaderboard: each metric's unweighted mean over the (room, slip)
/// settings of the per-setting means, and in how many settings it is the best non-anchor source.
struct LeaderRow {
  std::string source;
  std::vector<double> means;  ///< per chosen metric
  double sort_value = 0.0;
  int best_in = 0;
};

/// The leaderboard: console text and the same rows for the report.
struct Leaderboard {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;           ///< ranked sources, then the anchors
  std::vector<std::string> sources;                     ///< the rows' source names
  std::vector<std::vector<std::string>> best_per_room;  ///< room, best source, its value, oracle, random
  std::string text;
};

Leaderboard make_leaderboard(const SweepConfig& config, const std::vector<MetricRow>& rows, int checkpoint,
                             const std::vector<const MetricInfo*>& columns, const MetricInfo& sort) {
  const std::size_t settings = config.maps.size() * config.slips.size();
  std::vector<LeaderRow> board;
  // best[m][p]: the sort metric's best value among non-anchor sources.
  std::vector<double> best(settings, std::numeric_limits<double>::quiet_NaN());
  const auto better = [&](double a, double b) { return sort.higher_is_better ? a > b : a < b; };
  for (const MetricRow& r : rows) {
    if (r.checkpoint != checkpoint || is_anchor(config.sources[r.source_index])) continue;
    const double v = sort.get(r).mean;
    double& b = best[r.map_index * config.slips.size() + r.slip_index];
    if (std::isfinite(v) && (std::isnan(b) || better(v, b))) b = v;
  }
  for (std::size_t k = 0; k < config.sources.size(); ++k) {
    LeaderRow lr{config.sources[k], std::vector<double>(columns.size(), 0.0), 0.0, 0};
    std::vector<int> counted(columns.size(), 0);
    int sort_count = 0;
    for (const MetricRow& r : rows) {
      if (r.checkpoint != checkpoint || static_cast<std::size_t>(r.source_index) != k) continue;
      for (std::size_t c = 0; c < columns.size(); ++c) {
        const double v = columns[c]->get(r).mean;
        if (std::isfinite(v)) lr.means[c] += v, ++counted[c];
      }
      const double v = sort.get(r).mean;
      if (std::isfinite(v)) lr.sort_value += v, ++sort_count;
      if (std::isfinite(v) && v == best[r.map_index * config.slips.size() + r.slip_index]) ++lr.best_in;
    }
    for (std::size_t c = 0; c < columns.size(); ++c)
      lr.means[c] = counted[c] ? lr.means[c] / counted[c] : std::numeric_limits<double>::quiet_NaN();
    lr.sort_value = sort_count ? lr.sort_value / sort_count : std::numeric_limits<double>::quiet_NaN();
    board.push_back(std::move(lr));
  }
  std::stable_sort(board.begin(), board.end(), [&](const LeaderRow& a, const LeaderRow& b) {
    if (is_anchor(a.source) != is_anchor(b.source)) return !is_anchor(a.source);
    if (std::isnan(a.sort_value) != std::isnan(b.sort_value)) return !std::isnan(a.sort_value);
    return better(a.sort_value, b.sort_value);
  });
  Leaderboard out;
  out.header = {"rank", "source"};
  for (const MetricInfo* m : columns) out.header.emplace_back(m->header);
  out.header.push_back(fmt::format("best in (of {})", settings));
  int rank = 0;
  for (const LeaderRow& lr : board) {
    std::vector<std::string> row = {is_anchor(lr.source) ? "" : std::to_string(++rank),
                                    lr.source == "oracle"   ? "oracle (ceiling)"
                                    : lr.source == "random" ? "random (chance)"
                                                            : lr.source};
    for (std::size_t c = 0; c < columns.size(); ++c) row.push_back(mean_text(lr.means[c], columns[c]->digits));
    row.push_back(is_anchor(lr.source) ? "" : std::to_string(lr.best_in));
    out.rows.push_back(std::move(row));
    out.sources.push_back(lr.source);
  }
  // Best non-anchor source per room, by the sort metric averaged over the slip levels.
  for (std::size_t m = 0; m < config.maps.size(); ++m) {
    std::vector<double> value(config.sources.size(), 0.0);
    std::vector<int> count(config.sources.size(), 0);
    for (const MetricRow& r : rows) {
      if (r.checkpoint != checkpoint || static_cast<std::size_t>(r.map_index) != m) continue;
      const double v = sort.get(r).mean;
      if (std::isfinite(v)) value[r.source_index] += v, ++count[r.source_index];
    }
    std::string best_source = "-";
    double best_value = std::numeric_limits<double>::quiet_NaN();
    std::string oracle = "-", random = "-";
    for (std::size_t k = 0; k < config.sources.size(); ++k) {
      if (count[k] == 0) continue;
      const double v = value[k] / count[k];
      if (config.sources[k] == "oracle") oracle = mean_text(v, sort.digits);
      if (config.sources[k] == "random") random = mean_text(v, sort.digits);
      if (is_anchor(config.sources[k])) continue;
      if (std::isnan(best_value) || better(v, best_value)) best_value = v, best_source = config.sources[k];
    }
    out.best_per_room.push_back(
        {config.maps[m]->name(), best_source, mean_text(best_value, sort.digits), oracle, random});
  }
  out.text = fmt::format(
      "leaderboard: mean over {} room(s) x {} slip(s) of each setting's mean over runs, ranked\n"
      "by {} ({} is better); oracle and random are the ceiling and chance anchors\n",
      config.maps.size(), config.slips.size(), sort.header, sort.higher_is_better ? "higher" : "lower");
  std::vector<std::vector<std::string>> table = {out.header};
  table.insert(table.end(), out.rows.begin(), out.rows.end());
  out.text += format_table(table);
  out.text += fmt::format("best source per room by {} (mean over slip levels; oracle, random):\n", sort.header);
  for (const auto& b : out.best_per_room)
    out.text += fmt::format("  {:<24} {} {} (oracle {}, random {})\n", b[0], b[1], b[2], b[3], b[4]);
  return out;
}

/// Every run of the sweep not stored in `checkpoints`, on this process's threads; each stored as
/// soon as it completes, so `--resume` after a kill redoes none of them.
void compute_missing_runs(const SweepConfig& config, Checkpoints* checkpoints, std::vector<RunResult>& completed,
                          ProgressBar& bar, std::ostream& err) {
  const std::size_t total = completed.size();
  std::vector<std::size_t> missing;
  for (std::size_t t = 0; t < total; ++t) {
    if (const auto stored = checkpoints ? checkpoints->load(t) : std::nullopt) {
      // A stored unit is trusted only when it is this task's run (not another's file copied over it).
      if (auto run = run_result_from_stored(*stored); run && run_result_fits(config, t, *run)) {
        completed[t] = std::move(*run);
        continue;
      }
      checkpoints->reject(t);
      err << fmt::format("note: the stored unit {} is not run {} of this sweep; recomputed\n", t, t);
    }
    missing.push_back(t);
  }
  study::ProgressReporter reporter(static_cast<long long>(total),
                                   [&](long long done, long long all) { bar.update(done, all); });
  reporter.add(static_cast<long long>(total - missing.size()));
  const std::vector<World> worlds = missing.empty() ? std::vector<World>{} : sweep_worlds(config);
  study::for_each_run(missing.size(), config.threads, [&](std::size_t i) {
    const std::size_t t = missing[i];
    completed[t] = run_sweep_task(config, all_sources(), t, worlds);
    if (checkpoints) checkpoints->save(t, run_result_to_json(completed[t]));
    reporter.add(1);
  });
}

/// A parsed and checked `compare`: the sweep and the console choices.
struct ComparePlan {
  SweepConfig config;
  std::vector<std::string> generated;  ///< the generated maps' names (pooled table, no figures)
  const MetricInfo* sort = nullptr;
  std::vector<const MetricInfo*> columns;
  std::vector<figures::Format> figure_formats;
};

ComparePlan plan_compare(const CompareOptions& o) {
  ComparePlan plan;
  std::vector<std::shared_ptr<const GridMap>> maps = load_env_list(o.envs);
  // The generated maps (pooled table, figure count); the list holds only built-in and generated maps.
  for (const auto& m : maps)
    if (is_generated_rooms_name(without_heading_prefix(m->name()))) plan.generated.push_back(m->name());
  for (const auto& file : o.map_files) maps.push_back(load_map_file(file));
  check_map_names(maps);
  const auto sources = expand_list("sources", o.sources, all_sources().names());
  const std::vector<double> slips = parse_real_list("slips", o.slips, 0.0, 1.0);
  require_unique_reals("slips", slips);  // a repeated level would be a duplicate row
  SweepConfig& config = plan.config = make_sweep(o.run, maps, sources, slips);
  if (!o.checkpoints.empty())
    for (double c : parse_real_list("checkpoints", o.checkpoints, 1, config.run.episodes)) {
      if (std::find(config.checkpoints.begin(), config.checkpoints.end(), static_cast<int>(c)) !=
          config.checkpoints.end())
        throw ConfigError("checkpoints", fmt::format("{} is listed twice (each value may appear once)", c));
      if (c != std::floor(c)) throw ConfigError("checkpoints", fmt::format("{} is not an episode number", c));
      config.checkpoints.push_back(static_cast<int>(c));
    }
  config.validate();
  plan.sort = &metric_info(o.sort, "sort");
  plan.columns =
      parse_metrics(o.metrics, o.table == "full" ? "f1_r1,precision_r1,recall_r1,f1_r0,path_recall_r1,doorway_hit_r1,"
                                                   "detected,latency_r1,change_rate"
                                                 : "f1_r1,precision_r1,recall_r1,f1_r0,doorway_hit_r1,detected");
  plan.figure_formats = figures::parse_formats(o.run.output.figure_format);
  check_source_selection(all_sources(), config.maps, config.sources, config.source_params, config.seed, &config.run);
  return plan;
}

/// The metric tables of a scored sweep: results.csv, the metrics of results.json and the full
/// console table (one row per room, slip and source at the last checkpoint, sorted within a group).
struct CompareTables {
  std::vector<std::vector<std::string>> csv;
  nlohmann::json metrics = nlohmann::json::array();
  std::vector<std::vector<std::string>> full;
};

CompareTables metric_tables(const ComparePlan& plan, const SweepResult& result, int last_checkpoint) {
  const SweepConfig& config = plan.config;
  const MetricInfo& sort_metric = *plan.sort;
  CompareTables out;
  out.full = {{"env", "p", "source"}};
  for (const MetricInfo* m : plan.columns) out.full[0].emplace_back(m->header);
  std::vector<const MetricRow*> table_rows;
  out.csv = {{"env", "slip", "source", "episode", "metric", "mean", "lo", "hi", "n", "interval"}};
  for (const MetricRow& row : result.metrics) {
    const std::string env = config.maps[row.map_index]->name();
    const std::string slip = slip_label(config.slips[row.slip_index]);
    const std::string& source = config.sources[row.source_index];
    out.metrics.push_back(metric_json(config, row));
    auto add_csv = [&](const std::string& metric, const Interval& i) {
      out.csv.push_back({env, slip, source, std::to_string(row.checkpoint), metric, fmt::format("{:.6g}", i.mean),
                         fmt::format("{:.6g}", i.lo), fmt::format("{:.6g}", i.hi), std::to_string(i.n),
                         metric_info(metric, "metric").proportion ? "wilson95" : "student-t95"});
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
    if (row.checkpoint == last_checkpoint) table_rows.push_back(&row);
  }
  // The full table: rows grouped by room and slip, sorted within a group by the --sort metric.
  std::stable_sort(table_rows.begin(), table_rows.end(), [&](const MetricRow* a, const MetricRow* b) {
    if (a->map_index != b->map_index) return a->map_index < b->map_index;
    if (a->slip_index != b->slip_index) return a->slip_index < b->slip_index;
    const double x = sort_metric.get(*a).mean, y = sort_metric.get(*b).mean;
    if (std::isnan(x) || std::isnan(y)) return !std::isnan(x) && std::isnan(y);
    return sort_metric.higher_is_better ? x > y : x < y;
  });
  for (const MetricRow* row : table_rows) {
    std::vector<std::string> line = {config.maps[row->map_index]->name(), slip_label(config.slips[row->slip_index]),
                                     config.sources[row->source_index]};
    for (const MetricInfo* m : plan.columns) {
      if (m->key == "latency_r1")
        line.push_back(row->latency_defined > 0
                           ? fmt::format("{} ({:.0f}%)", interval_text(row->latency, 1), 100 * row->latency_defined)
                           : "never");
      else
        line.push_back(interval_text(m->get(*row), m->digits));
    }
    out.full.push_back(std::move(line));
  }
  return out;
}

/// Maps of more states than this keep their runs' per-state arrays (score maps, diagnostics) in
/// .npy sidecars, as `detect` does: inline, the five score maps of two runs on a 10^6-state map
/// made a 161 MB results.json. The built-in and generated rooms stay inline (docs/result-format.md).
constexpr int inline_state_limit = 65'536;

/// Where a large map's per-state arrays go: file stems per map and source.
struct SidecarNames {
  std::vector<std::string> map_stems;
  std::vector<std::string> source_stems;
  const SweepConfig* config;
  bool inline_states(std::size_t m) const { return config->maps[m]->num_states() <= inline_state_limit; }
  std::string infix(std::size_t m, std::size_t p) const {
    return fmt::format("{}-p{}-", map_stems[m], slip_label(config->slips[p]));
  }
};

SidecarNames sidecar_names(const SweepConfig& config) {
  std::vector<std::string> names;
  for (const auto& map : config.maps) names.push_back(map->name());
  return {unique_file_stems(names), unique_file_stems(config.sources), &config};
}

/// results.json: the configuration, the metrics, the interval methods and every run.
nlohmann::json results_document(const CompareOptions& o, const SweepConfig& config, const nlohmann::json& config_json,
                                const CompareTables& tables, const SweepResult& result, const SidecarNames& files) {
  nlohmann::json doc = {{"command", "compare"}, {"config", config_json}, {"metrics", tables.metrics}};
  doc["intervals"] = interval_methods_json();
  nlohmann::json runs = nlohmann::json::array();
  for (const RunResult& run : result.runs) {
    const auto m = static_cast<std::size_t>(run.map_index), p = static_cast<std::size_t>(run.slip_index);
    nlohmann::json rj = run_json(config, run, o.save_history, files.inline_states(m));
    if (!files.inline_states(m))
      point_at_state_sidecars(rj, run, config.sources, files.source_stems, files.infix(m, p));
    runs.push_back(std::move(rj));
  }
  doc["runs"] = std::move(runs);
  for (std::size_t m = 0; m < config.maps.size(); ++m)
    if (!files.inline_states(m))
      doc["coords"][config.maps[m]->name()] =
          coords_entry(*config.maps[m], fmt::format("coords-{}.npy", files.map_stems[m]));
  return doc;
}

/// Generated maps: the table pooled over maps with the count-matched chance level
/// (docs/held-out.md), as console text and pooled.csv rows; both empty without generated maps.
std::pair<std::string, std::vector<std::vector<std::string>>> pooled_tables(const ComparePlan& plan,
                                                                            const SweepResult& result) {
  const SweepConfig& config = plan.config;
  if (plan.generated.empty()) return {};
  std::vector<std::vector<std::string>> rows = {{"p", "source", "maps", "F1@0", "chance", "F1@1", "chance", "P@1",
                                                 "chance", "R@1", "chance", "path-R@1", "subgoals"}};
  std::vector<std::vector<std::string>> csv = {{"slip", "source", "maps", "metric", "mean", "lo", "hi"}};
  for (const PooledRow& row : pool_over_maps(config, result)) {
    const std::string slip = slip_label(config.slips[row.slip_index]);
    const std::string& source = config.sources[row.source_index];
    rows.push_back({slip, source, std::to_string(row.maps), interval_text(row.f1[0]), interval_text(row.chance_f1[0]),
                    interval_text(row.f1[1]), interval_text(row.chance_f1[1]), interval_text(row.precision[1]),
                    interval_text(row.chance_precision[1]), interval_text(row.recall[1]),
                    interval_text(row.chance_recall[1]), interval_text(row.path_recall[1]),
                    interval_text(row.detected, 1)});
    auto add = [&](const std::string& metric, const Interval& i) {
      csv.push_back({slip, source, std::to_string(row.maps), metric, fmt::format("{:.6g}", i.mean),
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
  return {fmt::format("pooled over the {} generated maps (mean [95% interval] over maps of the per-map mean "
                      "over runs; chance = as many random non-goal cells):\n{}",
                      plan.generated.size(), format_table(rows)),
          std::move(csv)};
}

/// The report: the leaderboard, the best source per room and the full table.
Report compare_report(const CompareOptions& o, const SweepConfig& config, const Leaderboard& leaderboard,
                      const CompareTables& tables, const MetricInfo& sort_metric, int last_checkpoint) {
  Report report;
  report.title = fmt::format("subgoal compare: {} sources on {} rooms x {} slip levels", config.sources.size(),
                             config.maps.size(), config.slips.size());
  report.paragraphs = {
      fmt::format("{} runs x {} episodes (seed {}, schedule {}{}), scored at episode {}.", config.runs,
                  config.run.episodes, config.seed, o.run.schedule, experience_note(config.run.experience),
                  last_checkpoint),
      "Intervals are 95%: Student-t for means over runs (clipped to the metric's range; none from a single "
      "run), Wilson score intervals for the proportion hit@1; they replaced the earlier normal approximation "
      "(mean +- 1.96 sd / sqrt(n)), the means did not change. The full table with every metric is results.csv.",
      "Leaderboard: each metric's unweighted mean over the (room, slip) settings of the per-setting means; "
      "oracle and random are the ceiling and chance anchors."};
  report.tables.push_back(
      {"leaderboard", "Leaderboard", leaderboard.header, leaderboard.rows, "source", leaderboard.sources});
  report.tables.push_back({"best-per-room",
                           fmt::format("Best source per room by {}", sort_metric.header),
                           {"room", "best source", std::string(sort_metric.header), "oracle", "random"},
                           leaderboard.best_per_room,
                           "room",
                           {}});
  ReportTable full{
      "full", "Every room, slip level and source: mean [95% interval] over runs", tables.full.front(), {}, "source",
      {}};
  full.rows.assign(tables.full.begin() + 1, tables.full.end());
  report.tables.push_back(std::move(full));
  return report;
}

/// A figure per room and slip (the paper's Figure 9): a panel per source with its scaled score
/// map, the ground truth and its detected subgoals, for run 0. Returns 1 when one could not be drawn.
int write_compare_figures(const ComparePlan& plan, const SweepResult& result, const SidecarNames& files,
                          OutputSet& output, Report& report, std::ostream& err) {
  const SweepConfig& config = plan.config;
  int code = 0;
  for (std::size_t m = 0; m < config.maps.size(); ++m) {
    if (is_generated_rooms_name(without_heading_prefix(config.maps[m]->name())))
      continue;  // hundreds of maps: no figures
    for (std::size_t p = 0; p < config.slips.size(); ++p) {
      const RunResult& run = result.runs[(m * config.slips.size() + p) * static_cast<std::size_t>(config.runs)];
      std::vector<SubgoalList> subgoals;
      for (std::size_t k = 0; k < config.sources.size(); ++k) subgoals.push_back(run.history[k].back().subgoals);
      const std::string title = fmt::format("{}, p = {}, episode {}, run 0 (seed {})", config.maps[m]->name(),
                                            slip_label(config.slips[p]), config.run.episodes, run.seed);
      std::vector<figures::Figure> pages;
      try {
        pages = comparison_grid(*config.maps[m], config.sources, run.final_scores, subgoals, title);
      } catch (const std::exception& e) {
        err << "warning: the figure of " << escape_for_message(config.maps[m]->name()) << " not drawn: " << e.what()
            << "\n";
        code = 1;
      }
      const std::string stem = fmt::format("figure-{}-p{}", files.map_stems[m], slip_label(config.slips[p]));
      for (std::size_t page = 0; page < pages.size(); ++page)
        output.write_figure(
            page == 0 ? stem : fmt::format("{}-page{}", stem, page + 1), [&, page] { return pages[page]; },
            plan.figure_formats);
      for (const figures::Figure& page : pages) report.figures.push_back({page.title, page});
    }
  }
  return code;
}

/// The result files: results first, figures after (a figure that cannot be drawn loses nothing else).
void write_compare_files(const SweepConfig& config, const SweepResult& result, const nlohmann::json& doc,
                         const CompareTables& tables, const std::vector<std::vector<std::string>>& pooled_csv,
                         const SidecarNames& files, const nlohmann::json& config_json, OutputSet& output,
                         const Streams& io) {
  output.write("results.json", doc.dump(1) + "\n");
  output.write("results.csv", format_csv(tables.csv));
  if (!pooled_csv.empty()) output.write("pooled.csv", format_csv(pooled_csv));
  for (std::size_t m = 0; m < config.maps.size(); ++m) {
    if (files.inline_states(m)) continue;
    output.write(fmt::format("coords-{}.npy", files.map_stems[m]), coords_npy(*config.maps[m]));
    for (std::size_t p = 0; p < config.slips.size(); ++p) {
      std::vector<const RunResult*> setting;
      for (std::size_t r = 0; r < static_cast<std::size_t>(config.runs); ++r)
        setting.push_back(&result.runs[(m * config.slips.size() + p) * static_cast<std::size_t>(config.runs) + r]);
      for (const auto& [name, bytes] : state_sidecars(setting, files.source_stems, files.infix(m, p)))
        output.write(name, bytes);
    }
  }
  output.write("manifest.json", make_manifest("compare", argv_without_resume(io.argv), config_json).dump(1) + "\n");
}

void print_compare(const CompareOptions& o, const ComparePlan& plan, const nlohmann::json& config_json,
                   const CompareTables& tables, const Leaderboard& leaderboard, const std::string& pooled_table,
                   int last_checkpoint, const OutputSet* output, std::ostream& out) {
  const SweepConfig& config = plan.config;
  if (o.run.output.format == "json") {
    out << nlohmann::json({{"config", config_json}, {"metrics", tables.metrics}}).dump(1) << "\n";
    return;
  }
  if (o.run.output.format == "csv") {
    out << format_csv(tables.csv);
    return;
  }
  out << fmt::format(
      "{} sources x {} rooms x {} slips x {} runs x {} episodes (seed {}, {} schedule{}), "
      "at episode {}\n",
      config.sources.size(), config.maps.size(), config.slips.size(), config.runs, config.run.episodes, config.seed,
      o.run.schedule, experience_note(config.run.experience), last_checkpoint);
  if (plan.generated.empty()) {
    if (o.table == "full") {
      out << "mean [95% interval] over runs: Student-t for means (clipped to the metric's range), Wilson for "
             "hit@1\n";
      out << format_table(tables.full);
    } else {
      out << leaderboard.text;
      out << "intervals: Student-t 95% for means over runs, Wilson 95% for hit@1; every room, slip, source\n"
             "and metric with its interval: `--table full`, and results.csv with --out\n";
    }
  }
  out << pooled_table;
  if (!o.run.output.out.empty())
    out << fmt::format("wrote results.json, results.csv, manifest.json, report.html and {} figures to\n  {}\n",
                       (config.maps.size() - plan.generated.size()) * config.slips.size() -
                           (output ? output->figure_failures().size() : 0),
                       o.run.output.out);
}

int run_compare(const CompareOptions& o, Streams& io, const CLI::App&) {
  const ComparePlan plan = plan_compare(o);
  const SweepConfig& config = plan.config;
  if (mpi::is_root()) note_fast_kernel_fallback(source_params_json(config.source_params), io.err);
  // The configuration as recorded everywhere (checkpoints, the ranks' agreement, results, manifest):
  // made once, since a large map's entry costs a pass over its cells.
  const nlohmann::json config_json = sweep_to_json(config);
  CommandRun run({"compare", &o.run.output, o.resume, true, resume_fingerprint("compare", o, config_json),
                  [&] {
                    return nlohmann::json({{"config", config_json}, {"version", library_version()}}).dump();
                  }},
                 io);
  const std::size_t total = sweep_task_count(config);
  std::vector<RunResult> completed(total);
  if (mpi::distributed()) {
    // Under mpirun: this rank's share of the runs, then every run on rank 0 (docs/mpi.md).
    if (!mpi::distributed_sweep(config, completed, run.progress())) return 0;
  } else {
    compute_missing_runs(config, run.checkpoints(), completed, run.progress(), io.err);
  }
  const SweepResult result = score_sweep(config, std::move(completed));
  run.progress().finish();
  run.note_reused(total, "runs");

  const int last_checkpoint = config.checkpoints.empty() ? config.run.episodes : config.checkpoints.back();
  const CompareTables tables = metric_tables(plan, result, last_checkpoint);
  const Leaderboard leaderboard = make_leaderboard(config, result.metrics, last_checkpoint, plan.columns, *plan.sort);
  const auto [pooled_table, pooled_csv] = pooled_tables(plan, result);
  int code = 0;
  if (OutputSet* output = run.output()) {
    const SidecarNames files = sidecar_names(config);
    write_compare_files(config, result, results_document(o, config, config_json, tables, result, files), tables,
                        pooled_csv, files, config_json, *output, io);
    Report report = compare_report(o, config, leaderboard, tables, *plan.sort, last_checkpoint);
    code = write_compare_figures(plan, result, files, *output, report, io.err);
    code = run.commit(&report, code);
  }
  print_compare(o, plan, config_json, tables, leaderboard, pooled_table, last_checkpoint, run.output(), io.out);
  return code;
}

}  // namespace

Command make_compare_command() {
  return listed_command<CompareOptions>(
      "compare", "compare sources on the benchmark rooms and slip levels, on the same experience", run_compare);
}

}  // namespace subgoal::cli
