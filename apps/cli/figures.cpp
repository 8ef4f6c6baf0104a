#include "cli/figures.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "subgoal/experiment.hpp"
#include "subgoal/figures/grid.hpp"
#include "subgoal/figures/heatmap.hpp"
#include "subgoal/figures/line_plot.hpp"

namespace subgoal::cli {

namespace {
/// A cell's value; under heading motion the largest over its four headings (scores hold one
/// value per (cell, heading) state there), NaN-free headings first.
double cell_value(const GridMap& map, std::span<const double> scores, StateId cell) {
  if (map.motion() == Motion::compass || scores.size() != static_cast<std::size_t>(world_num_states(map)))
    return static_cast<std::size_t>(cell) < scores.size() ? scores[static_cast<std::size_t>(cell)]
                                                          : std::numeric_limits<double>::quiet_NaN();
  double best = std::numeric_limits<double>::quiet_NaN();
  for (int h = 0; h < 4; ++h) {
    const double v = scores[static_cast<std::size_t>(4 * cell + h)];
    if (!std::isnan(v) && !(v <= best)) best = v;
  }
  return best;
}

figures::GridHeatmap score_map_spec(const GridMap& map, std::span<const double> scores, const SubgoalList& subgoals) {
  figures::GridHeatmap spec;
  spec.rows = map.rows();
  spec.cols = map.cols();
  spec.wall.assign(static_cast<std::size_t>(map.rows() * map.cols()), true);
  spec.value.assign(spec.wall.size(), std::numeric_limits<double>::quiet_NaN());
  for (StateId s = 0; s < map.num_states(); ++s) {
    const Cell c = map.cell(s);
    const auto k = static_cast<std::size_t>(c.row * map.cols() + c.col);
    spec.wall[k] = false;
    spec.value[k] = cell_value(map, scores, s);
  }
  spec.start = map.cell(map.start());
  spec.goal = map.cell(map.goal());
  for (const auto& group : map.bottleneck_groups())
    for (StateId s : group) spec.ground_truth.push_back(map.cell(s));
  // Under heading motion a subgoal (cell, heading) is drawn at its cell.
  for (StateId s : subgoals) spec.subgoals.push_back(state_cell(map, s));
  return spec;
}
}  // namespace

figures::Figure score_map_figure(const GridMap& map, std::span<const double> scores, const SubgoalList& subgoals,
                                 const std::string& title, bool show_values, double cell_size,
                                 const std::string& value_label) {
  figures::GridHeatmap spec = score_map_spec(map, scores, subgoals);
  spec.show_values = show_values;
  spec.title = title;
  spec.value_label = value_label;
  spec.cell_size = cell_size;
  spec.colorbar = show_values;
  return figures::heatmap_figure(spec);
}

std::vector<figures::Figure> comparison_grid(const GridMap& map, std::span<const std::string> sources,
                                             std::span<const std::vector<double>> scores,
                                             std::span<const SubgoalList> subgoals, const std::string& title) {
  figures::Grid grid;
  grid.title = title;
  grid.max_columns = 5;
  grid.panels.emplace_back();
  const double cell = std::clamp(150.0 / std::max(map.rows(), map.cols()), 4.0, 12.0);
  for (std::size_t k = 0; k < sources.size(); ++k) {
    // Each panel is scaled to its source's range; they share one colour bar and one legend below.
    figures::GridHeatmap spec = score_map_spec(map, scores[k], subgoals[k]);
    spec.cell_size = cell;
    spec.colorbar = false;
    spec.legend = false;
    figures::Figure panel = figures::heatmap_figure(spec);
    panel.names = {sources[k]};
    grid.panels.back().push_back(std::move(panel));
    grid.column_labels.push_back(sources[k]);
  }
  grid.footers.push_back(figures::colorbar_figure("score, scaled to each source's range", 0.0, 1.0, 160.0));
  grid.footers.push_back(figures::marker_legend_figure(!map.bottleneck_groups().empty(), true, false));
  return figures::compose_grid(grid);
}

std::vector<figures::Figure> learning_curve_grid(const options::DownstreamResult& r,
                                                 std::span<const options::LearnerKind> learners, int runs) {
  figures::Grid grid;
  grid.title = fmt::format("{}: steps per episode, mean and 95% Student-t band over {} runs", r.map_name, runs);
  grid.max_columns = 4;
  for (const options::TaskInfo& t : r.tasks)
    grid.column_labels.push_back(fmt::format("{} ({},{})", t.name, t.goal.row, t.goal.col));
  std::vector<figures::Series> legend_series;
  for (std::size_t i = 0; i < r.configurations.size(); ++i)
    legend_series.push_back({r.configurations[i], {}, {}, {}, {}, static_cast<int>(i)});
  for (options::LearnerKind k : learners) {
    grid.row_labels.emplace_back(learner_name(k));
    grid.panels.emplace_back();
    for (std::size_t task = 0; task < r.tasks.size(); ++task) {
      figures::LinePlot plot;
      plot.title = fmt::format("optimal {:.1f} steps", r.tasks[task].optimal_steps);
      plot.x_label = "episode";
      plot.y_label = "steps per episode";
      plot.log_y = true;
      plot.legend = false;
      plot.width = 250;
      plot.height = 170;
      for (std::size_t i = 0; i < r.configurations.size(); ++i) {
        const options::ConfigurationResult* c = r.find(task, r.configurations[i], k);
        if (c == nullptr) continue;
        figures::Series s;
        s.label = r.configurations[i];
        s.style = static_cast<int>(i);
        for (std::size_t e = 0; e < c->curve.size(); ++e) {
          s.x.push_back(static_cast<double>(e + 1));
          s.y.push_back(c->curve[e].mean);
          s.lo.push_back(c->curve[e].lo);
          s.hi.push_back(c->curve[e].hi);
        }
        plot.series.push_back(std::move(s));
      }
      plot.references.push_back({r.tasks[task].optimal_steps, "optimal expected steps"});
      grid.panels.back().push_back(figures::line_plot_figure(plot));
    }
  }
  grid.footers.push_back(
      figures::legend_figure(legend_series, {{0.0, "optimal expected steps (per task)"}}, 4 * 260.0));
  return figures::compose_grid(grid);
}

figures::Figure binned_map_figure(const continuous::RoomsGeometry& g, const continuous::BinGrid& bins,
                                  std::span<const double> values, std::span<const Cell> subgoals,
                                  const std::string& title) {
  using namespace continuous;
  figures::ArenaMap spec;
  spec.width = g.width;
  spec.height = g.height;
  for (int r = 0; r < bins.rows; ++r)
    for (int c = 0; c < bins.cols; ++c) {
      const Rect b = bins.rect(Cell{r, c});
      spec.bins.push_back({b.x0, b.y0, std::min(b.x1, g.width), std::min(b.y1, g.height)});
      const auto i = static_cast<std::size_t>(bins.index(Cell{r, c}));
      spec.bin_values.push_back(i < values.size() ? values[i] : 0.0);
    }
  for (const Rect& w : g.wall_rects) spec.wall_boxes.push_back({w.x0, w.y0, w.x1, w.y1});
  for (const Segment& w : g.wall_segments) spec.wall_segments.push_back({w.a.x, w.a.y, w.b.x, w.b.y});
  spec.goal = figures::Box{g.goal.x0, g.goal.y0, g.goal.x1, g.goal.y1};
  for (const Rect& d : g.doorways) spec.doorways.push_back({d.x0, d.y0, d.x1, d.y1});
  for (const Vec2 s : g.starts) spec.starts.emplace_back(s.x, s.y);
  for (const Cell c : subgoals) {
    const Vec2 m = bins.rect(c).center();
    spec.subgoals.emplace_back(m.x, m.y);
  }
  spec.subgoal_radius = 0.22 * bins.bin_size;
  spec.title = title;
  spec.value_label = "model changes";
  return figures::arena_figure(spec);
}

std::vector<std::string> write_pages(const std::vector<figures::Figure>& pages, const std::string& directory,
                                     const std::string& stem, std::span<const figures::Format> formats) {
  std::vector<std::string> written;
  for (std::size_t p = 0; p < pages.size(); ++p) {
    const std::string name = p == 0 ? stem : fmt::format("{}-page{}", stem, p + 1);
    figures::write_figure(pages[p], directory + "/" + name, formats);
    for (figures::Format f : formats) written.push_back(fmt::format("{}.{}", name, figures::format_extension(f)));
  }
  return written;
}

}  // namespace subgoal::cli
