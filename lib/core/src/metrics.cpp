#include "subgoal/metrics.hpp"

#include <cmath>
#include <deque>
#include <limits>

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

Interval mean_interval(std::span<const double> values) {
  Interval r;
  double sum = 0.0;
  for (double v : values)
    if (!std::isnan(v)) {
      sum += v;
      ++r.n;
    }
  if (r.n == 0) {
    r.mean = r.lo = r.hi = std::numeric_limits<double>::quiet_NaN();
    return r;
  }
  r.mean = sum / r.n;
  double ss = 0.0;
  for (double v : values)
    if (!std::isnan(v)) ss += (v - r.mean) * (v - r.mean);
  const double sd = r.n > 1 ? std::sqrt(ss / (r.n - 1)) : 0.0;
  const double half = 1.96 * sd / std::sqrt(static_cast<double>(r.n));
  r.lo = r.mean - half;
  r.hi = r.mean + half;
  return r;
}

}  // namespace subgoal
