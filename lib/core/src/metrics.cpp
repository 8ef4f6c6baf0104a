#include "subgoal/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <stdexcept>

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

namespace {
bool near_group(Cell c, const std::vector<Cell>& group, int tolerance) {
  for (Cell g : group)
    if (chebyshev(c, g) <= tolerance) return true;
  return false;
}
}  // namespace

DetectionScore score_detection(std::span<const Cell> detected, const GroundTruth& truth, int tolerance) {
  DetectionScore s;
  s.detected = static_cast<int>(detected.size());
  for (Cell c : detected) {
    if (c == truth.goal) continue;  // the goal is never a correct bottleneck
    for (const auto& group : truth.doorways)
      if (near_group(c, group, tolerance)) {
        ++s.correct;
        break;
      }
  }
  int path_doorways = 0, path_hits = 0;
  for (std::size_t g = 0; g < truth.doorways.size(); ++g) {
    bool hit = false;
    for (Cell c : detected) hit = hit || (!(c == truth.goal) && near_group(c, truth.doorways[g], tolerance));
    s.doorways_hit += hit;
    if (truth.on_shortest_path[g]) {
      ++path_doorways;
      path_hits += hit;
    }
  }
  s.precision = s.detected > 0 ? static_cast<double>(s.correct) / s.detected : 0.0;
  s.recall =
      truth.doorways.empty() ? 0.0 : static_cast<double>(s.doorways_hit) / static_cast<double>(truth.doorways.size());
  s.f1 = s.precision + s.recall > 0.0 ? 2.0 * s.precision * s.recall / (s.precision + s.recall) : 0.0;
  s.path_recall = path_doorways > 0 ? static_cast<double>(path_hits) / path_doorways : 0.0;
  return s;
}

bool hits_any_doorway(std::span<const Cell> detected, const GroundTruth& truth, int tolerance) {
  for (Cell c : detected) {
    if (c == truth.goal) continue;
    for (const auto& group : truth.doorways)
      if (near_group(c, group, tolerance)) return true;
  }
  return false;
}

std::optional<int> detection_latency(std::span<const std::vector<Cell>> history, const GroundTruth& truth,
                                     int tolerance) {
  std::optional<int> latency;
  for (int e = static_cast<int>(history.size()) - 1; e >= 0; --e) {
    if (!hits_any_doorway(history[e], truth, tolerance)) break;
    latency = e;
  }
  return latency;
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
