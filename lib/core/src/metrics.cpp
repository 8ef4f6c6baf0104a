#include "subgoal/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <stdexcept>
#include <tuple>

#include <fmt/format.h>

#include <boost/math/distributions/students_t.hpp>

#include "subgoal/grid_world.hpp"

namespace subgoal {

GroundTruth GroundTruth::from(const GridWorld& env) {
  const GridMap& m = env.map();
  GroundTruth truth;
  truth.goal = m.cell(m.goal());
  // Breadth-first search over the deterministic moves, forwards from the start...
  const int n = m.num_states();
  auto bfs = [&](StateId from, bool forward) {
    std::vector<int> dist(static_cast<std::size_t>(n), std::numeric_limits<int>::max());
    std::vector<std::vector<StateId>> reverse;
    if (!forward) {
      reverse.resize(static_cast<std::size_t>(n));
      for (StateId s = 0; s < n; ++s) {
        if (s == m.goal()) continue;
        for (ActionId a = 0; a < env.num_actions(); ++a) reverse[env.deterministic_step(s, a).next_state].push_back(s);
      }
    }
    std::deque<StateId> queue{from};
    dist[from] = 0;
    while (!queue.empty()) {
      const StateId s = queue.front();
      queue.pop_front();
      if (forward && s == m.goal()) continue;
      auto relax = [&](StateId t) {
        if (dist[t] == std::numeric_limits<int>::max()) {
          dist[t] = dist[s] + 1;
          queue.push_back(t);
        }
      };
      if (forward) {
        for (ActionId a = 0; a < env.num_actions(); ++a) relax(env.deterministic_step(s, a).next_state);
      } else {
        for (StateId t : reverse[s]) relax(t);
      }
    }
    return dist;
  };
  // ... and backwards from the goal: a cell is on a shortest path when d_start + d_goal = d*.
  const auto from_start = bfs(m.start(), true);
  const auto to_goal = bfs(m.goal(), false);
  const long long best = from_start[m.goal()];
  for (const auto& group : m.bottleneck_groups()) {
    std::vector<Cell> cells;
    bool on_path = false;
    for (StateId s : group) {
      cells.push_back(m.cell(s));
      const long long through = static_cast<long long>(from_start[s]) + to_goal[s];
      on_path = on_path || through == best;
    }
    truth.doorways.push_back(std::move(cells));
    truth.on_shortest_path.push_back(on_path);
  }
  return truth;
}

TruthIndex::TruthIndex(const GroundTruth& truth) : on_shortest_path_(truth.on_shortest_path), goal_(truth.goal) {
  if (truth.on_shortest_path.size() != truth.doorways.size())
    throw std::invalid_argument(fmt::format("TruthIndex: {} doorways but {} on-shortest-path flags",
                                            truth.doorways.size(), truth.on_shortest_path.size()));
  for (std::size_t g = 0; g < truth.doorways.size(); ++g) {
    for (Cell c : truth.doorways[g]) cells_.push_back({c, static_cast<int>(g)});
    path_doorways_ += truth.on_shortest_path[g];
  }
  std::sort(cells_.begin(), cells_.end(), [](const Entry& a, const Entry& b) {
    return std::tie(a.cell.row, a.cell.col, a.doorway) < std::tie(b.cell.row, b.cell.col, b.doorway);
  });
}

void TruthIndex::doorways_near(Cell c, int tolerance, std::vector<int>& out) const {
  if (tolerance < 0) return;
  // The window [row - t, row + t] x [col - t, col + t], row by row (64-bit: t may be huge).
  const long long row_lo = static_cast<long long>(c.row) - tolerance,
                  row_hi = static_cast<long long>(c.row) + tolerance;
  const long long col_lo = static_cast<long long>(c.col) - tolerance,
                  col_hi = static_cast<long long>(c.col) + tolerance;
  auto it = std::partition_point(cells_.begin(), cells_.end(), [&](const Entry& e) { return e.cell.row < row_lo; });
  while (it != cells_.end() && it->cell.row <= row_hi) {
    const int row = it->cell.row;
    const auto row_end = std::partition_point(it, cells_.end(), [&](const Entry& e) { return e.cell.row == row; });
    for (auto e = std::partition_point(it, row_end, [&](const Entry& x) { return x.cell.col < col_lo; });
         e != row_end && e->cell.col <= col_hi; ++e)
      out.push_back(e->doorway);
    it = row_end;
  }
}

DetectionScore score_detection(std::span<const Cell> detected, const TruthIndex& truth, int tolerance) {
  DetectionScore s;
  s.detected = static_cast<int>(detected.size());
  std::vector<int> near, hit;
  for (Cell c : detected) {
    if (c == truth.goal()) continue;  // the goal is never a correct bottleneck
    near.clear();
    truth.doorways_near(c, tolerance, near);
    s.correct += !near.empty();
    hit.insert(hit.end(), near.begin(), near.end());
  }
  std::sort(hit.begin(), hit.end());
  hit.erase(std::unique(hit.begin(), hit.end()), hit.end());
  s.doorways_hit = static_cast<int>(hit.size());
  const auto path_hits = std::count_if(hit.begin(), hit.end(), [&](int g) { return truth.on_shortest_path(g); });
  s.precision = s.detected > 0 ? static_cast<double>(s.correct) / s.detected : 0.0;
  s.recall = truth.num_doorways() == 0 ? 0.0 : static_cast<double>(s.doorways_hit) / truth.num_doorways();
  s.f1 = s.precision + s.recall > 0.0 ? 2.0 * s.precision * s.recall / (s.precision + s.recall) : 0.0;
  s.path_recall = truth.num_path_doorways() > 0 ? static_cast<double>(path_hits) / truth.num_path_doorways() : 0.0;
  return s;
}

DetectionScore score_detection(std::span<const Cell> detected, const GroundTruth& truth, int tolerance) {
  return score_detection(detected, TruthIndex(truth), tolerance);
}

bool hits_any_doorway(std::span<const Cell> detected, const TruthIndex& truth, int tolerance) {
  std::vector<int> near;
  for (Cell c : detected) {
    if (c == truth.goal()) continue;
    truth.doorways_near(c, tolerance, near);
    if (!near.empty()) return true;
  }
  return false;
}

bool hits_any_doorway(std::span<const Cell> detected, const GroundTruth& truth, int tolerance) {
  return hits_any_doorway(detected, TruthIndex(truth), tolerance);
}

std::optional<int> detection_latency(std::span<const std::vector<Cell>> history, const TruthIndex& truth,
                                     int tolerance) {
  std::optional<int> latency;
  for (int e = static_cast<int>(history.size()) - 1; e >= 0; --e) {
    if (!hits_any_doorway(history[e], truth, tolerance)) break;
    latency = e;
  }
  return latency;
}

std::optional<int> detection_latency(std::span<const std::vector<Cell>> history, const GroundTruth& truth,
                                     int tolerance) {
  return detection_latency(history, TruthIndex(truth), tolerance);
}

double subgoal_change_rate(std::span<const SubgoalList> history) {
  if (history.size() < 2) return 0.0;
  int changes = 0;
  for (std::size_t e = 1; e < history.size(); ++e) changes += history[e] != history[e - 1];
  return static_cast<double>(changes) / static_cast<double>(history.size() - 1);
}

double student_t_975(int dof) {
  if (dof < 1) throw std::invalid_argument("student_t_975: the degrees of freedom must be at least 1");
  const boost::math::students_t distribution(static_cast<double>(dof));
  return boost::math::quantile(boost::math::complement(distribution, 0.025));
}

namespace {
/// Sum / n over the non-NaN values, in input order (the point estimate every interval shares).
Interval mean_only(std::span<const double> values) {
  Interval r;
  double sum = 0.0;
  for (double v : values)
    if (!std::isnan(v)) {
      sum += v;
      ++r.n;
    }
  r.lo = r.hi = std::numeric_limits<double>::quiet_NaN();
  r.mean = r.n == 0 ? std::numeric_limits<double>::quiet_NaN() : sum / r.n;
  return r;
}
}  // namespace

Interval mean_interval(std::span<const double> values, Range range) {
  Interval r = mean_only(values);
  if (r.n < 2) return r;
  double ss = 0.0;
  for (double v : values)
    if (!std::isnan(v)) ss += (v - r.mean) * (v - r.mean);
  const double sd = std::sqrt(ss / (r.n - 1));
  const double half = student_t_975(r.n - 1) * sd / std::sqrt(static_cast<double>(r.n));
  r.lo = std::max(range.lo, r.mean - half);
  r.hi = std::min(range.hi, r.mean + half);
  return r;
}

Interval proportion_interval(std::span<const double> outcomes) {
  for (double v : outcomes)
    if (!std::isnan(v) && v != 0.0 && v != 1.0)
      throw std::invalid_argument("proportion_interval: every outcome must be 0, 1 or NaN");
  Interval r = mean_only(outcomes);
  if (r.n == 0) return r;
  // Wilson score interval: centre (p + z^2/2n) / (1 + z^2/n), half-width z/(1 + z^2/n) sqrt(p(1-p)/n + z^2/4n^2).
  const double z = 1.959963984540054, n = r.n, p = r.mean, z2 = z * z;
  const double centre = (p + z2 / (2 * n)) / (1 + z2 / n);
  const double half = z / (1 + z2 / n) * std::sqrt(p * (1 - p) / n + z2 / (4 * n * n));
  // At 0 and n successes the bound is exactly 0 (1); rounding would leave it a hair inside.
  r.lo = p == 0.0 ? 0.0 : std::clamp(centre - half, 0.0, 1.0);
  r.hi = p == 1.0 ? 1.0 : std::clamp(centre + half, 0.0, 1.0);
  return r;
}

}  // namespace subgoal
