#pragma once
/// \file result_json.hpp
/// JSON views of sweep results, shared by `detect` and `compare`.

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
/// A cell list as [[row, col], ...].
nlohmann::json cells_json(const GridMap& map, const SubgoalList& list);
/// "(r,c) (r,c) ..." for tables.
std::string cells_text(const GridMap& map, const SubgoalList& list);
/// "0.42 [0.30, 0.54]".
std::string interval_text(const Interval& i, int digits = 2);

}  // namespace subgoal::cli
