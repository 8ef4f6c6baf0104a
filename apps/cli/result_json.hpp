#pragma once
/// \file result_json.hpp
/// JSON views of sweep results, shared by `detect` and `compare`.

#include <span>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "subgoal/study/sweep.hpp"

namespace subgoal::cli {

/// One interval as {"mean", "lo", "hi", "n"} (NaN becomes null).
nlohmann::json interval_json(const Interval& i);
/// The interval methods of the results (the "intervals" entry of results.json).
nlohmann::json interval_methods_json();
/// One metric row, with environment, slip and source names resolved.
nlohmann::json metric_json(const SweepConfig& config, const MetricRow& row);
/// One run: per-episode summaries, final scores, subgoals and diagnostics per source, and (when
/// `with_history`) the subgoals and threshold after every episode.
/// `with_states = false` leaves out the per-state arrays (scores, diagnostics) for a sidecar.
nlohmann::json run_json(const SweepConfig& config, const RunResult& run, bool with_history = true,
                        bool with_states = true);
/// Points a run's JSON (from run_json with `with_states = false`) at its rows of the sidecars
/// that state_sidecars writes: `sources[k].scores` = {"file": "scores-{infix}{stem}.npy", "row":
/// run.run}, and the same for each diagnostic (`diagnostics-{infix}{stem}-{name}.npy`).
void point_at_state_sidecars(nlohmann::json& run_doc, const RunResult& run, const std::vector<std::string>& sources,
                             const std::vector<std::string>& source_stems, const std::string& infix);
/// The sidecars of `runs` (one setting: same map, row r = the run with run.run = r), as (file
/// name, .npy bytes): per source a float64 (runs, states) table of the final scores and one per
/// diagnostic, named as point_at_state_sidecars says (docs/result-format.md).
std::vector<std::pair<std::string, std::string>> state_sidecars(std::span<const RunResult* const> runs,
                                                                const std::vector<std::string>& source_stems,
                                                                const std::string& infix);
/// coords.npy: int32 (states, 2), the row and column of each state id; under heading motion
/// (states, 3): row, column and heading (0 up, 1 right, 2 down, 3 left).
std::string coords_npy(const GridMap& map);
/// The results.json entry that describes a coords_npy file (file, dtype, shape, columns).
nlohmann::json coords_entry(const GridMap& map, const std::string& file);

/// A cell list as [[row, col], ...].
nlohmann::json cells_json(const GridMap& map, const SubgoalList& list);
/// "(r,c) (r,c) ..." for tables.
std::string cells_text(const GridMap& map, const SubgoalList& list);
/// "0.42 [0.30, 0.54]".
std::string interval_text(const Interval& i, int digits = 2);

}  // namespace subgoal::cli
