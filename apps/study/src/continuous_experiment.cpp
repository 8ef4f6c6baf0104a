#include "subgoal/study/continuous_experiment.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>
#include <sstream>
#include <string>

#include "subgoal/checked_cast.hpp"
#include "subgoal/error.hpp"
#include "subgoal/study/parallel.hpp"

namespace subgoal::continuous {

namespace {

GroundTruth doorway_truth(const std::vector<std::vector<Cell>>& doorway_bins) {
  GroundTruth truth;
  truth.doorways = doorway_bins;
  // With one doorway every start-goal path uses it; for user layouts with several we do not know,
  // and path recall is reported equal to recall.
  truth.on_shortest_path.assign(doorway_bins.size(), true);
  truth.goal = Cell{-1'000'000, -1'000'000};  // the goal is a region here; no bin is "the goal"
  return truth;
}

std::vector<std::vector<Cell>> doorway_bin_groups(const RoomsGeometry& g, const BinGrid& bins) {
  std::vector<std::vector<Cell>> groups;
  for (const Rect& d : g.doorways) {
    std::vector<Cell> cells;
    for (int r = 0; r < bins.rows; ++r)
      for (int c = 0; c < bins.cols; ++c)
        if (bins.rect(Cell{r, c}).overlaps(d)) cells.push_back(Cell{r, c});
    groups.push_back(std::move(cells));
  }
  return groups;
}

std::vector<double> bin_events(const std::vector<ModelChangeEvent>& events, int before_episode, const BinGrid& bins) {
  std::vector<double> binned(static_cast<std::size_t>(bins.size()), 0.0);
  for (const ModelChangeEvent& e : events)
    if (e.episode < before_episode) binned[static_cast<std::size_t>(bins.index(bins.cell_of(e.position)))] += 1.0;
  return binned;
}

template <class Items, class Position>
double share_within(const RoomsGeometry& g, const Items& items, int before_episode, double radius, Position position) {
  long long total = 0;
  long long within = 0;
  for (const auto& item : items) {
    if (item.episode >= before_episode) continue;
    ++total;
    if (g.doorway_distance(position(item)) <= radius) ++within;
  }
  return total == 0 ? std::numeric_limits<double>::quiet_NaN()
                    : static_cast<double>(within) / static_cast<double>(total);
}

// The statistic of each visit before `before_episode`, with the goal exclusion applied
// (free-energy-margin.md: phi(goal) scores 0 once the goal has been reached).
std::vector<double> visit_statistics(const ContinuousExperimentConfig& config, const std::vector<Visit>& visits,
                                     int before_episode, bool goal_reached) {
  std::vector<double> values;
  for (const Visit& v : visits) {
    if (v.episode >= before_episode) continue;
    const bool near_goal = config.exclude_goal && goal_reached &&
                           config.geometry.goal.distance_to(v.position) <= config.detector.aggregation_radius;
    values.push_back(near_goal ? 0.0 : v.statistic);
  }
  return values;
}

// Per-bin mean of the statistic, 0 for bins with fewer than min_visits evaluated states.
std::vector<double> bin_statistics(const std::vector<Visit>& visits, const std::vector<double>& values,
                                   const BinGrid& bins, int min_visits) {
  std::vector<double> sum(static_cast<std::size_t>(bins.size()), 0.0);
  std::vector<long long> count(sum.size(), 0);
  for (std::size_t i = 0; i < values.size(); ++i) {
    const auto b = static_cast<std::size_t>(bins.index(bins.cell_of(visits[i].position)));
    sum[b] += values[i];
    ++count[b];
  }
  for (std::size_t b = 0; b < sum.size(); ++b)
    sum[b] = count[b] >= min_visits ? sum[b] / static_cast<double>(count[b]) : 0.0;
  return sum;
}

double statistic_share_within(const RoomsGeometry& g, const std::vector<Visit>& visits,
                              const std::vector<double>& values, double radius) {
  double total = 0.0;
  double within = 0.0;
  for (std::size_t i = 0; i < values.size(); ++i) {
    total += values[i];
    if (g.doorway_distance(visits[i].position) <= radius) within += values[i];
  }
  return total > 0.0 ? within / total : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace

BinGrid BinGrid::over(const RoomsGeometry& geometry, double bin_size) {
  if (!(std::isfinite(bin_size) && bin_size > 0))
    throw ConfigError("bin_size", "must be a finite number > 0, got " + std::to_string(bin_size));
  // At least one bin per side before the product, so that no side escapes the bound.
  const double cols = std::max(1.0, std::ceil(geometry.width / bin_size - 1e-9));
  const double rows = std::max(1.0, std::ceil(geometry.height / bin_size - 1e-9));
  if (!(cols * rows <= 1e6)) throw ConfigError("bin_size", "too small: more than 10^6 bins");
  BinGrid b;
  b.bin_size = bin_size;
  b.cols = static_cast<int>(cols);
  b.rows = static_cast<int>(rows);
  b.height = geometry.height;
  return b;
}

Cell BinGrid::cell_of(Vec2 p) const noexcept {
  const int c = clamped_floor(p.x / bin_size, 0, cols - 1);
  const int r_from_bottom = clamped_floor(p.y / bin_size, 0, rows - 1);
  return Cell{rows - 1 - r_from_bottom, c};
}

Rect BinGrid::rect(Cell c) const noexcept {
  const double x0 = c.col * bin_size;
  const double y0 = (rows - 1 - c.row) * bin_size;
  return Rect{x0, y0, x0 + bin_size, y0 + bin_size};
}

void ContinuousExperimentConfig::validate() const {
  env.validate();
  geometry.validate(env.step_length);
  dqn.validate();
  detector.validate();
  postprocess.validate();
  require_in_range("episodes", episodes, 1, 100000);
  require_in_range("max_steps", max_steps, 1, 1e6);
  require_in_range("runs", runs, 1, 10000);
  require_run_seeds(seed, runs);
  require_in_range("min_visits", min_visits, 1, 1000000);
  study::validate_threads(threads);
  if (checkpoints.empty()) throw ConfigError("checkpoints", "at least one checkpoint episode is required");
  for (std::size_t i = 0; i < checkpoints.size(); ++i) {
    if (checkpoints[i] < 1 || checkpoints[i] > episodes)
      throw ConfigError("checkpoints", "each checkpoint must be in [1, episodes] = [1, " + std::to_string(episodes) +
                                           "], got " + std::to_string(checkpoints[i]));
    if (i > 0 && checkpoints[i] <= checkpoints[i - 1])
      throw ConfigError("checkpoints", "checkpoints must be strictly increasing");
  }
  (void)BinGrid::over(geometry, bin_size);
  if (radii.empty()) throw ConfigError("radii", "at least one radius is required");
  for (const double r : radii) require_positive("radii", r);
}

double doorway_area_share(const RoomsGeometry& g, double radius) {
  if (g.doorways.empty()) return std::numeric_limits<double>::quiet_NaN();
  // Midpoint rule on a grid with square cells, about 2e5 points.
  const double h = std::sqrt(g.width * g.height / 2e5);
  const int nx = std::max(1, static_cast<int>(std::ceil(g.width / h)));
  const int ny = std::max(1, static_cast<int>(std::ceil(g.height / h)));
  long long free_points = 0;
  long long within = 0;
  for (int i = 0; i < nx; ++i) {
    for (int j = 0; j < ny; ++j) {
      const Vec2 p{(i + 0.5) * g.width / nx, (j + 0.5) * g.height / ny};
      if (!g.is_free(p)) continue;
      ++free_points;
      if (g.doorway_distance(p) <= radius) ++within;
    }
  }
  return free_points == 0 ? std::numeric_limits<double>::quiet_NaN()
                          : static_cast<double>(within) / static_cast<double>(free_points);
}

std::vector<bool> free_bin_mask(const RoomsGeometry& g, const BinGrid& bins) {
  std::vector<bool> mask(static_cast<std::size_t>(bins.size()), false);
  for (int r = 0; r < bins.rows; ++r) {
    for (int c = 0; c < bins.cols; ++c) {
      const Rect b = bins.rect(Cell{r, c});
      bool any = false;
      for (int i = 0; i < 5 && !any; ++i)
        for (int j = 0; j < 5 && !any; ++j)
          any = g.is_free(Vec2{b.x0 + (i + 0.5) * b.width() / 5, b.y0 + (j + 0.5) * b.height() / 5});
      mask[static_cast<std::size_t>(bins.index(Cell{r, c}))] = any;
    }
  }
  return mask;
}

std::pair<std::vector<Cell>, std::optional<double>> detect_regions(std::span<const double> binned, const BinGrid& bins,
                                                                   const std::vector<bool>& free_bins,
                                                                   const PostprocessConfig& config) {
  std::vector<double> scores;
  std::vector<Cell> cells;
  for (int r = 0; r < bins.rows; ++r) {
    for (int c = 0; c < bins.cols; ++c) {
      const auto i = static_cast<std::size_t>(bins.index(Cell{r, c}));
      if (!free_bins[i]) continue;
      scores.push_back(binned[i]);
      cells.push_back(Cell{r, c});
    }
  }
  const Detection d = detect_subgoals(scores, cells, bins.rows, bins.cols, config);
  std::vector<Cell> out;
  out.reserve(d.subgoals.size());
  for (const StateId s : d.subgoals) out.push_back(cells[static_cast<std::size_t>(s)]);
  return {std::move(out), d.threshold};
}

ContinuousRunResult run_continuous_once(const ContinuousExperimentConfig& config, int run,
                                        const std::function<void()>& episode_done) {
  const auto started = std::chrono::steady_clock::now();
  ContinuousRunResult result;
  result.run = run;
  result.seed = config.seed + static_cast<std::uint64_t>(run);
  const std::uint64_t s = result.seed;

  const ContinuousRooms env(config.geometry, config.env);
  Dqn agent(config.geometry, config.dqn, derive_seed(s, 1));
  ContinuousModelChanges detector(env, config.detector, derive_seed(s, 2));
  Rng rng(derive_seed(s, 0));

  const BinGrid bins = BinGrid::over(config.geometry, config.bin_size);
  const std::vector<bool> free_bins = free_bin_mask(config.geometry, bins);
  const GroundTruth truth = doorway_truth(doorway_bin_groups(config.geometry, bins));

  std::size_t next_checkpoint = 0;
  for (int e = 0; e < config.episodes; ++e) {
    result.epsilon.push_back(config.dqn.epsilon(e));
    const EpisodeSummary summary = run_episode(env, agent, rng, config.max_steps, detector);
    result.episodes.push_back(summary);
    result.steps += summary.steps;
    if (next_checkpoint < config.checkpoints.size() && e + 1 == config.checkpoints[next_checkpoint]) {
      CheckpointResult cp;
      cp.episode = e + 1;
      const auto& events = detector.events();
      cp.events = static_cast<long long>(events.size());
      const bool with_statistic = config.detector.statistic != ContinuousStatistic::model_changes;
      bool goal_reached = false;
      for (const EpisodeSummary& done : result.episodes) goal_reached = goal_reached || done.terminated;
      // Visits are recorded in order, so the first values.size() of them are those counted.
      const std::vector<double> values =
          with_statistic ? visit_statistics(config, detector.visits(), e + 1, goal_reached) : std::vector<double>{};
      cp.binned = with_statistic ? bin_statistics(detector.visits(), values, bins, config.min_visits)
                                 : bin_events(events, e + 1, bins);
      auto [subgoals, threshold] = detect_regions(cp.binned, bins, free_bins, config.postprocess);
      cp.subgoals = std::move(subgoals);
      cp.threshold = threshold;
      cp.exact = score_detection(cp.subgoals, truth, 0);
      cp.near = score_detection(cp.subgoals, truth, 1);
      for (const double radius : config.radii) {
        Concentration c;
        c.radius = radius;
        c.mass_share = with_statistic ? statistic_share_within(config.geometry, detector.visits(), values, radius)
                                      : share_within(config.geometry, events, e + 1, radius,
                                                     [](const ModelChangeEvent& ev) { return ev.position; });
        c.visit_share =
            share_within(config.geometry, detector.visits(), e + 1, radius, [](const Visit& v) { return v.position; });
        cp.concentration.push_back(c);
      }
      result.checkpoints.push_back(std::move(cp));
      ++next_checkpoint;
    }
    if (episode_done) episode_done();
  }
  result.events = detector.events();
  result.choices = detector.choices();
  result.gradient_steps = agent.gradient_steps();
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return result;
}

ContinuousReport run_continuous_experiment(const ContinuousExperimentConfig& config,
                                           const ContinuousProgress& progress) {
  config.validate();
  const auto started = std::chrono::steady_clock::now();
  ContinuousReport report;
  report.config = config;
  report.bins = BinGrid::over(config.geometry, config.bin_size);
  report.free_bins = free_bin_mask(config.geometry, report.bins);
  report.doorway_bins = doorway_bin_groups(config.geometry, report.bins);
  for (const double r : config.radii) report.area_share.push_back(doorway_area_share(config.geometry, r));

  report.runs.resize(static_cast<std::size_t>(config.runs));
  study::ProgressReporter reporter(static_cast<long long>(config.runs) * config.episodes, progress);
  const std::function<void()> tick = [&] { reporter.add(1); };
  study::for_each_run(static_cast<std::size_t>(config.runs), config.threads,
                      [&](std::size_t r) { report.runs[r] = run_continuous_once(config, static_cast<int>(r), tick); });

  // Aggregates, in run order (independent of the schedule).
  const GroundTruth truth = doorway_truth(report.doorway_bins);
  for (std::size_t i = 0; i < config.checkpoints.size(); ++i) {
    CheckpointSummary cs;
    cs.episode = config.checkpoints[i];
    cs.binned_total.assign(static_cast<std::size_t>(report.bins.size()), 0.0);
    std::vector<double> events, p0, r0, p1, r1, detected;
    for (const ContinuousRunResult& run : report.runs) {
      const CheckpointResult& cp = run.checkpoints[i];
      for (std::size_t b = 0; b < cs.binned_total.size(); ++b) cs.binned_total[b] += cp.binned[b];
      events.push_back(static_cast<double>(cp.events));
      p0.push_back(cp.exact.precision);
      r0.push_back(cp.exact.recall);
      p1.push_back(cp.near.precision);
      r1.push_back(cp.near.recall);
      detected.push_back(static_cast<double>(cp.exact.detected));
    }
    for (std::size_t k = 0; k < config.radii.size(); ++k) {
      std::vector<double> mass, visit;
      for (const ContinuousRunResult& run : report.runs) {
        mass.push_back(run.checkpoints[i].concentration[k].mass_share);
        visit.push_back(run.checkpoints[i].concentration[k].visit_share);
      }
      cs.mass_share.push_back(mean_interval(mass, unit_range));
      cs.visit_share.push_back(mean_interval(visit, unit_range));
    }
    cs.events = mean_interval(events, non_negative);
    cs.precision_exact = mean_interval(p0, unit_range);
    cs.recall_exact = mean_interval(r0, unit_range);
    cs.precision_near = mean_interval(p1, unit_range);
    cs.recall_near = mean_interval(r1, unit_range);
    cs.detected = mean_interval(detected, non_negative);
    cs.subgoals_total = detect_regions(cs.binned_total, report.bins, report.free_bins, config.postprocess).first;
    report.checkpoints.push_back(std::move(cs));
  }
  for (int e = 0; e < config.episodes; ++e) {
    std::vector<double> ret, ok, steps;
    for (const ContinuousRunResult& run : report.runs) {
      const EpisodeSummary& s = run.episodes[static_cast<std::size_t>(e)];
      ret.push_back(s.total_reward);
      ok.push_back(s.terminated ? 1.0 : 0.0);
      steps.push_back(static_cast<double>(s.steps));
    }
    report.returns.push_back(mean_interval(ret));
    report.success.push_back(proportion_interval(ok));
    report.episode_steps.push_back(mean_interval(steps, Range{1.0, std::numeric_limits<double>::infinity()}));
  }
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return report;
}

}  // namespace subgoal::continuous
