#pragma once
/// \file figures.hpp
/// Figures shared by the subcommands: a source's score map on its grid with the ground truth and
/// the detected subgoals, and the per-environment figure grid of `compare`.

#include <span>
#include <string>

#include "subgoal/figures/plot.hpp"
#include "subgoal/grid_map.hpp"
#include "subgoal/study/continuous_experiment.hpp"

namespace subgoal::cli {

/// The score map of one source on its map (walls, start, goal, ground truth outlined, subgoals
/// dotted), like the paper's Figures 3 and 5. `show_values = false` draws only the subgoals.
plot::Image render_score_map(const GridMap& map, std::span<const double> scores, const SubgoalList& subgoals,
                             const std::string& title, bool show_values = true, int cell_pixels = 24);

/// Renders a binned map like the paper's Figure 10: bins shaded from white to red by value / max,
/// walls (segments as lines, rectangles filled), the goal region (green), the ground-truth doorway
/// regions (blue outline), start points ("S") and `subgoals` (black dots), with a title and the
/// maximum value. `pixels_per_unit` scales the arena.
plot::Image render_binned_map(const continuous::RoomsGeometry& geometry, const continuous::BinGrid& bins,
                              std::span<const double> values, std::span<const Cell> subgoals, const std::string& title,
                              int pixels_per_unit = 200);

}  // namespace subgoal::cli
