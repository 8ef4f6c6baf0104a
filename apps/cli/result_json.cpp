#include "cli/result_json.hpp"

#include <cmath>
#include <cstdint>

#include <fmt/format.h>

#include "cli/npy.hpp"
#include "cli/validate.hpp"
#include "subgoal/experiment.hpp"

namespace subgoal::cli {
namespace {
nlohmann::json number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }
}  // namespace

nlohmann::json interval_json(const Interval& i) {
  return {{"mean", number(i.mean)}, {"lo", number(i.lo)}, {"hi", number(i.hi)}, {"n", i.n}};
}

nlohmann::json interval_methods_json() {
  return {{"level", 0.95},
          {"means", "Student-t: mean +- t(0.975; n-1) sd / sqrt(n), clipped to the metric's range; none for n < 2"},
          {"proportions", "Wilson score interval"},
          {"proportion_metrics", {"doorway_hit_r1", "success"}}};
}

nlohmann::json cells_json(const GridMap& map, const SubgoalList& list) {
  nlohmann::json out = nlohmann::json::array();
  for (StateId s : list) {
    if (map.motion() == Motion::heading) {  // (row, col, heading): docs/result-format.md
      const Cell c = state_cell(map, s);
      out.push_back({c.row, c.col, s % 4});
    } else {
      out.push_back({map.cell(s).row, map.cell(s).col});
    }
  }
  return out;
}

std::string cells_text(const GridMap& map, const SubgoalList& list) {
  std::string out;
  for (StateId s : list) {
    if (!out.empty()) out += ' ';
    if (map.motion() == Motion::heading)
      out += fmt::format("({},{},{})", state_cell(map, s).row, state_cell(map, s).col, "URDL"[s % 4]);
    else
      out += fmt::format("({},{})", map.cell(s).row, map.cell(s).col);
  }
  return out.empty() ? "-" : out;
}

std::string interval_text(const Interval& i, int digits) {
  if (!std::isfinite(i.mean)) return "n/a";
  if (i.n <= 1) return fmt::format("{:.{}f}", i.mean, digits);
  return fmt::format("{:.{}f} [{:.{}f}, {:.{}f}]", i.mean, digits, i.lo, digits, i.hi, digits);
}

nlohmann::json metric_json(const SweepConfig& config, const MetricRow& row) {
  nlohmann::json out = {{"env", config.maps[row.map_index]->name()},
                        {"slip", config.slips[row.slip_index]},
                        {"source", config.sources[row.source_index]},
                        {"episode", row.checkpoint}};
  for (int tol = 0; tol < 2; ++tol) {
    const std::string suffix = fmt::format("_r{}", tol);
    out["precision" + suffix] = interval_json(row.precision[tol]);
    out["recall" + suffix] = interval_json(row.recall[tol]);
    out["f1" + suffix] = interval_json(row.f1[tol]);
    out["path_recall" + suffix] = interval_json(row.path_recall[tol]);
  }
  out["detected"] = interval_json(row.detected);
  out["latency_r1"] = interval_json(row.latency);
  out["latency_defined_fraction"] = row.latency_defined;
  out["change_rate"] = interval_json(row.change_rate);
  out["doorway_hit_r1"] = interval_json(row.hit);
  return out;
}

nlohmann::json run_json(const SweepConfig& config, const RunResult& run, bool with_history, bool with_states) {
  const GridMap& map = *config.maps[run.map_index];
  nlohmann::json out = {
      {"env", map.name()}, {"slip", config.slips[run.slip_index]}, {"run", run.run}, {"seed", run.seed}};
  nlohmann::json episodes = nlohmann::json::array();
  for (std::size_t e = 0; e < run.episodes.size(); ++e)
    episodes.push_back({{"episode", e + 1},
                        {"steps", run.episodes[e].steps},
                        {"return", run.episodes[e].total_reward},
                        {"reached_goal", run.episodes[e].terminated},
                        {"epsilon", run.epsilons[e]}});
  out["episodes"] = episodes;
  nlohmann::json sources = nlohmann::json::object();
  for (std::size_t k = 0; k < config.sources.size(); ++k) {
    nlohmann::json history = nlohmann::json::array();
    for (std::size_t e = 0; with_history && e < run.history[k].size(); ++e) {
      const auto& h = run.history[k][e];
      history.push_back({{"episode", e + 1},
                         {"threshold", h.threshold ? nlohmann::json(*h.threshold) : nlohmann::json(nullptr)},
                         {"subgoals", cells_json(map, h.subgoals)}});
    }
    nlohmann::json diagnostics = nlohmann::json::object();
    if (with_states)
      for (const NamedMap& d : run.diagnostics[k]) diagnostics[d.name] = d.values;
    nlohmann::json entry = {{"scores", with_states ? nlohmann::json(run.final_scores[k]) : nlohmann::json(nullptr)},
                            {"subgoals", cells_json(map, run.history[k].back().subgoals)},
                            {"diagnostics", diagnostics}};
    if (with_history) entry["history"] = std::move(history);
    sources[config.sources[k]] = std::move(entry);
  }
  out["sources"] = sources;
  return out;
}

void point_at_state_sidecars(nlohmann::json& run_doc, const RunResult& run, const std::vector<std::string>& sources,
                             const std::vector<std::string>& source_stems, const std::string& infix) {
  for (std::size_t k = 0; k < sources.size(); ++k) {
    nlohmann::json& entry = run_doc["sources"][sources[k]];
    entry["scores"] = {{"file", fmt::format("scores-{}{}.npy", infix, source_stems[k])}, {"row", run.run}};
    for (const NamedMap& d : run.diagnostics[k])
      entry["diagnostics"][d.name] = {
          {"file", fmt::format("diagnostics-{}{}-{}.npy", infix, source_stems[k], file_stem(d.name))},
          {"row", run.run}};
  }
}

std::vector<std::pair<std::string, std::string>> state_sidecars(std::span<const RunResult* const> runs,
                                                                const std::vector<std::string>& source_stems,
                                                                const std::string& infix) {
  std::vector<std::pair<std::string, std::string>> files;
  if (runs.empty()) return files;
  const std::size_t rows = runs.size();
  std::vector<double> table;
  for (std::size_t k = 0; k < source_stems.size(); ++k) {
    table.clear();
    for (const RunResult* run : runs)
      table.insert(table.end(), run->final_scores[k].begin(), run->final_scores[k].end());
    files.emplace_back(fmt::format("scores-{}{}.npy", infix, source_stems[k]),
                       npy_float64(table, {rows, table.size() / rows}));
    for (std::size_t d = 0; d < runs.front()->diagnostics[k].size(); ++d) {
      table.clear();
      for (const RunResult* run : runs)
        table.insert(table.end(), run->diagnostics[k][d].values.begin(), run->diagnostics[k][d].values.end());
      files.emplace_back(fmt::format("diagnostics-{}{}-{}.npy", infix, source_stems[k],
                                     file_stem(runs.front()->diagnostics[k][d].name)),
                         npy_float64(table, {rows, table.size() / rows}));
    }
  }
  return files;
}

nlohmann::json coords_entry(const GridMap& map, const std::string& file) {
  const bool heading = map.motion() == Motion::heading;
  nlohmann::json columns = heading ? nlohmann::json{"row", "col", "heading"} : nlohmann::json{"row", "col"};
  return {{"file", file},
          {"dtype", "int32"},
          {"shape", {world_num_states(map), heading ? 3 : 2}},
          {"columns", std::move(columns)}};
}

std::string coords_npy(const GridMap& map) {
  if (map.motion() == Motion::heading) {  // (4 cells, 3): row, col, heading of each state id
    std::vector<std::int32_t> coords;
    for (StateId c = 0; c < map.num_states(); ++c)
      for (int h = 0; h < 4; ++h) coords.insert(coords.end(), {map.cell(c).row, map.cell(c).col, h});
    return npy_int32(coords, {static_cast<std::size_t>(world_num_states(map)), 3});
  }
  std::vector<std::int32_t> coords;
  coords.reserve(2 * static_cast<std::size_t>(map.num_states()));
  for (StateId s = 0; s < map.num_states(); ++s) {
    coords.push_back(map.cell(s).row);
    coords.push_back(map.cell(s).col);
  }
  return npy_int32(coords, {static_cast<std::size_t>(map.num_states()), 2});
}

}  // namespace subgoal::cli
