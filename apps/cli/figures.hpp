#pragma once
/// \file figures.hpp
/// The figures the subcommands draw, built from their results with the figure kinds of
/// subgoal::figures: a source's score map, compare's per-room comparison grid, train's learning
/// curves and continuous's binned maps. Figures are written in the formats of --figure-format.

#include <span>
#include <string>
#include <vector>

#include "subgoal/figures/figure.hpp"
#include "subgoal/grid_map.hpp"
#include "subgoal/options/learners.hpp"
#include "subgoal/study/continuous_experiment.hpp"
#include "subgoal/study/downstream.hpp"

namespace subgoal::cli {

/// The formats figures are written in unless --figure-format says otherwise.
inline constexpr const char* default_figure_formats = "png,svg";

/// The score map of one source on its map (walls, start, goal, ground truth outlined, subgoals
/// dotted), like the paper's Figures 3 and 5. `show_values = false` draws only the markers.
figures::Figure score_map_figure(const GridMap& map, std::span<const double> scores, const SubgoalList& subgoals,
                                 const std::string& title, bool show_values = true, double cell_size = 12.0,
                                 const std::string& value_label = "score");

/// compare's figure for one room and slip (the paper's Figure 9): a panel per source (its score
/// map scaled to its own range, the ground truth outlined, its subgoals dotted), five per row,
/// with one colour bar and one marker legend below. Several pages if the grid is too tall.
std::vector<figures::Figure> comparison_grid(const GridMap& map, std::span<const std::string> sources,
                                             std::span<const std::vector<double>> scores,
                                             std::span<const SubgoalList> subgoals, const std::string& title);

/// train's figure for one room: a panel per (learner, task) with the steps per episode of every
/// configuration (mean and 95% band over runs, log axis) and the optimal expected steps as a
/// dashed line; tasks wrap four to a row, the legend is shared below. Several pages for many tasks.
std::vector<figures::Figure> learning_curve_grid(const options::DownstreamResult& result,
                                                 std::span<const options::LearnerKind> learners, int runs);

/// A binned continuous map like the paper's Figure 10: bins shaded by value / max, walls, the goal
/// region, the ground-truth doorways, start points and `subgoals` (bin cells) as dots.
figures::Figure binned_map_figure(const continuous::RoomsGeometry& geometry, const continuous::BinGrid& bins,
                                  std::span<const double> values, std::span<const Cell> subgoals,
                                  const std::string& title);

/// Writes `pages` as `stem` (first page) and `stem-page2`, `stem-page3`, ..., each in every format;
/// returns the file names written (without directory), in order.
std::vector<std::string> write_pages(const std::vector<figures::Figure>& pages, const std::string& directory,
                                     const std::string& stem, std::span<const figures::Format> formats);

}  // namespace subgoal::cli
