#include "subgoal/postprocess.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <unordered_set>

#include <fmt/format.h>

#include "subgoal/error.hpp"
#include "subgoal/grid_map.hpp"
#include "subgoal/state_graph.hpp"

namespace subgoal {
namespace {

std::vector<ValueCount> distinct_levels(std::span<const double> values) {
  std::vector<ValueCount> levels;
  if (values.empty()) return levels;
  std::vector<double> sorted(values.size());
  std::copy(values.begin(), values.end(), sorted.begin());
  std::sort(sorted.begin(), sorted.end());
  for (double v : sorted) {
    if (levels.empty() || levels.back().value != v) levels.push_back({v, 0});
    ++levels.back().count;
  }
  return levels;
}

/// Otsu over distinct levels (sorted increasing, counts >= 1), the one implementation behind
/// otsu_threshold and otsu_threshold_from_histogram.
std::optional<double> otsu_over_levels(std::span<const ValueCount> levels) {
  if (levels.size() < 2) return std::nullopt;
  long long n = 0;
  double max_abs = 0.0;
  bool integral = true;
  for (const ValueCount& l : levels) {
    n += l.count;
    const double v = l.value;
    if (!(std::fabs(v) < 0x1p52) || v != std::floor(v)) integral = false;
    max_abs = std::max(max_abs, std::fabs(v));
  }

  // Between-class variance up to the constant 1/n^2: (S0 N1 - S1 N0)^2 / (N0 N1).
  const long double bound = static_cast<long double>(max_abs) * n * n;  // >= |S0 N1 - S1 N0|
  if (integral && bound * bound * n * n < 0x1p125L) {
    // Exact: compare a^2 / b candidates by cross-multiplication in 128-bit integers.
    __extension__ typedef __int128 i128;
    i128 total = 0;
    for (const ValueCount& l : levels) total += static_cast<i128>(static_cast<long long>(l.value)) * l.count;
    i128 s0 = 0, best_a2 = -1, best_b = 1;
    long long n0 = 0;
    double best_t = levels.front().value;
    for (std::size_t i = 0; i + 1 < levels.size(); ++i) {
      n0 += levels[i].count;
      s0 += static_cast<i128>(static_cast<long long>(levels[i].value)) * levels[i].count;
      const long long n1 = n - n0;
      const i128 s1 = total - s0;
      const i128 a = s0 * n1 - s1 * n0;
      const i128 a2 = a * a;
      const i128 b = static_cast<i128>(n0) * n1;
      if (best_a2 < 0 || a2 * best_b > best_a2 * b) {  // strict: the smallest t wins ties
        best_a2 = a2;
        best_b = b;
        best_t = levels[i].value;
      }
    }
    return best_t;
  }
  long double total = 0;
  for (const ValueCount& l : levels) total += static_cast<long double>(l.value) * l.count;
  long double s0 = 0, best = -1;
  long long n0 = 0;
  double best_t = levels.front().value;
  for (std::size_t i = 0; i + 1 < levels.size(); ++i) {
    n0 += levels[i].count;
    s0 += static_cast<long double>(levels[i].value) * levels[i].count;
    const long long n1 = n - n0;
    const long double a = s0 * n1 - (total - s0) * n0;
    const long double score = a * a / (static_cast<long double>(n0) * n1);
    if (score > best) {
      best = score;
      best_t = levels[i].value;
    }
  }
  return best_t;
}

}  // namespace

std::optional<double> otsu_threshold(std::span<const double> values) {
  for (double v : values)
    if (!std::isfinite(v)) throw std::invalid_argument("otsu_threshold: non-finite score");
  const std::vector<ValueCount> levels = distinct_levels(values);
  return otsu_over_levels(levels);
}

std::optional<double> otsu_threshold_from_histogram(std::span<const ValueCount> levels) {
  for (std::size_t i = 0; i < levels.size(); ++i) {
    if (!std::isfinite(levels[i].value)) throw std::invalid_argument("otsu_threshold_from_histogram: non-finite value");
    if (levels[i].count < 1) throw std::invalid_argument("otsu_threshold_from_histogram: a count below 1");
    if (i > 0 && !(levels[i - 1].value < levels[i].value))
      throw std::invalid_argument("otsu_threshold_from_histogram: values not strictly increasing");
  }
  return otsu_over_levels(levels);
}

NmsMode parse_nms_mode(std::string_view name) {
  if (name == "local-max") return NmsMode::local_maximum;
  if (name == "greedy") return NmsMode::greedy;
  throw ConfigError("nms", fmt::format("unknown mode '{}' (allowed: local-max, greedy)", name));
}

namespace {

/// The NMS selection of both neighbourhood kinds; `for_neighbours(s, visit)` calls `visit(n)` for
/// each neighbour n != s of s until it returns false.
template <class ForNeighbours>
SubgoalList select_maxima(std::span<const double> scores, NmsMode mode, ForNeighbours&& for_neighbours) {
  SubgoalList kept;
  if (mode == NmsMode::local_maximum) {
    for (StateId s = 0; s < static_cast<StateId>(scores.size()); ++s) {
      const double v = scores[s];
      if (!(v > 0.0)) continue;
      bool maximum = true;
      for_neighbours(s, [&](StateId n) {
        // A larger neighbour, or an equal one with a lower id, suppresses s.
        if (scores[n] > v || (scores[n] == v && n < s)) maximum = false;
        return maximum;
      });
      if (maximum) kept.push_back(s);
    }
    return kept;
  }
  std::vector<StateId> order(scores.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](StateId a, StateId b) { return scores[a] > scores[b]; });
  std::vector<bool> taken(scores.size(), false);
  for (StateId s : order) {
    if (!(scores[s] > 0.0)) break;
    bool free = true;
    for_neighbours(s, [&](StateId n) {
      if (taken[n]) free = false;
      return free;
    });
    if (free) {
      taken[s] = true;
      kept.push_back(s);
    }
  }
  std::sort(kept.begin(), kept.end());
  return kept;
}

}  // namespace

SubgoalList non_maximum_suppression(std::span<const double> scores, std::span<const Cell> cells, int rows, int cols,
                                    int radius, NmsMode mode) {
  if (scores.size() != cells.size()) throw std::invalid_argument("non_maximum_suppression: sizes differ");
  if (radius < 0) throw std::invalid_argument("non_maximum_suppression: negative radius");
  std::vector<StateId> index(static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols), -1);
  for (std::size_t s = 0; s < cells.size(); ++s) {
    const Cell c = cells[s];
    if (c.row < 0 || c.row >= rows || c.col < 0 || c.col >= cols)
      throw std::invalid_argument("non_maximum_suppression: cell outside the grid");
    index[static_cast<std::size_t>(c.row * cols + c.col)] = static_cast<StateId>(s);
  }
  return select_maxima(scores, mode, [&](StateId s, auto&& visit) {
    const Cell c = cells[s];
    const int r0 = std::max(0, c.row - radius), r1 = std::min(rows - 1, c.row + radius);
    const int c0 = std::max(0, c.col - radius), c1 = std::min(cols - 1, c.col + radius);
    for (int r = r0; r <= r1; ++r)
      for (int k = c0; k <= c1; ++k) {
        const StateId n = index[static_cast<std::size_t>(r * cols + k)];
        if (n >= 0 && n != s && !visit(n)) return;
      }
  });
}

SubgoalList non_maximum_suppression(std::span<const double> scores, const CompactGraph& graph, int radius,
                                    NmsMode mode) {
  if (!is_state_graph(graph)) throw std::invalid_argument("non_maximum_suppression: not a state graph");
  if (scores.size() != graph.states.size()) throw std::invalid_argument("non_maximum_suppression: sizes differ");
  if (radius < 0) throw std::invalid_argument("non_maximum_suppression: negative radius");
  HopBall ball(graph);
  return select_maxima(scores, mode, [&](StateId s, auto&& visit) {
    for (int n : ball.around(s, radius))
      if (n != s && !visit(n)) return;
  });
}

SubgoalList sparse_non_maximum_suppression(std::span<const double> scores, std::optional<double> threshold,
                                           std::span<const StateId> candidates, const GridMap& map, int radius,
                                           NmsMode mode) {
  if (scores.size() != static_cast<std::size_t>(map.num_states()))
    throw std::invalid_argument("sparse_non_maximum_suppression: sizes differ");
  if (radius < 0) throw std::invalid_argument("sparse_non_maximum_suppression: negative radius");
  const auto score = [&](StateId s) {
    const double v = scores[static_cast<std::size_t>(s)];
    return !threshold || v > *threshold ? v : 0.0;  // score = MC * [MC > t]
  };
  std::vector<StateId> positive;
  for (StateId s : candidates) {
    if (s < 0 || s >= map.num_states()) throw std::invalid_argument("sparse_non_maximum_suppression: bad candidate");
    if (score(s) > 0.0) positive.push_back(s);
  }
  std::sort(positive.begin(), positive.end());
  positive.erase(std::unique(positive.begin(), positive.end()), positive.end());
  const int rows = map.rows(), cols = map.cols();
  // The dense function's window: Chebyshev radius in grid coordinates, walls ignored.
  const auto for_neighbours = [&](StateId s, auto&& visit) {
    const Cell c = map.cell(s);
    const int r0 = std::max(0, c.row - radius), r1 = std::min(rows - 1, c.row + radius);
    const int c0 = std::max(0, c.col - radius), c1 = std::min(cols - 1, c.col + radius);
    for (int r = r0; r <= r1; ++r)
      for (int k = c0; k <= c1; ++k) {
        const std::optional<StateId> n = map.state_at({r, k});
        if (n && *n != s && !visit(*n)) return;
      }
  };
  SubgoalList kept;
  if (mode == NmsMode::local_maximum) {
    for (StateId s : positive) {
      const double v = score(s);
      bool maximum = true;
      for_neighbours(s, [&](StateId n) {
        const double w = score(n);
        if (w > v || (w == v && n < s)) maximum = false;  // as select_maxima
        return maximum;
      });
      if (maximum) kept.push_back(s);
    }
    return kept;
  }
  // Greedy: by decreasing score, ties by lower id (the dense stable sort over ids).
  std::sort(positive.begin(), positive.end(), [&](StateId a, StateId b) {
    const double sa = score(a), sb = score(b);
    return sa > sb || (sa == sb && a < b);
  });
  std::unordered_set<StateId> taken;
  taken.reserve(positive.size());
  for (StateId s : positive) {
    bool free = true;
    for_neighbours(s, [&](StateId n) {
      if (taken.count(n)) free = false;
      return free;
    });
    if (free) {
      taken.insert(s);
      kept.push_back(s);
    }
  }
  std::sort(kept.begin(), kept.end());
  return kept;
}

void PostprocessConfig::validate() const { check_params(*this); }

Detection detect_subgoals(std::span<const double> scores, std::span<const Cell> cells, int rows, int cols,
                          const PostprocessConfig& config) {
  Detection d;
  if (!config.use_otsu) {
    d.subgoals = non_maximum_suppression(scores, cells, rows, cols, config.nms_radius, config.nms);
    return d;
  }
  d.threshold = otsu_threshold(scores);
  if (!d.threshold) return d;  // a single distinct value: no subgoals
  std::vector<double> kept(scores.begin(), scores.end());
  for (double& v : kept) v = v > *d.threshold ? v : 0.0;  // score = MC * [MC > t]
  d.subgoals = non_maximum_suppression(kept, cells, rows, cols, config.nms_radius, config.nms);
  return d;
}

Detection detect_subgoals_sparse(std::span<const double> scores, std::span<const StateId> nonzero, const GridMap& map,
                                 const PostprocessConfig& config) {
  if (scores.size() != static_cast<std::size_t>(map.num_states()))
    throw std::invalid_argument("detect_subgoals_sparse: sizes differ");
  Detection d;
  if (!config.use_otsu) {
    d.subgoals = sparse_non_maximum_suppression(scores, std::nullopt, nonzero, map, config.nms_radius, config.nms);
    return d;
  }
  std::vector<StateId> listed(nonzero.begin(), nonzero.end());
  for (StateId s : listed)
    if (s < 0 || s >= map.num_states()) throw std::invalid_argument("detect_subgoals_sparse: bad state");
  std::sort(listed.begin(), listed.end());
  listed.erase(std::unique(listed.begin(), listed.end()), listed.end());
  std::vector<double> values;
  values.reserve(listed.size());
  for (StateId s : listed)
    if (scores[static_cast<std::size_t>(s)] != 0.0) values.push_back(scores[static_cast<std::size_t>(s)]);
  // The unlisted states and the listed zeros form one level at 0.
  const long long zeros = static_cast<long long>(scores.size()) - static_cast<long long>(values.size());
  std::vector<ValueCount> levels = distinct_levels(values);
  if (zeros > 0) {
    const auto at =
        std::lower_bound(levels.begin(), levels.end(), 0.0, [](const ValueCount& l, double v) { return l.value < v; });
    levels.insert(at, ValueCount{0.0, zeros});
  }
  d.threshold = otsu_threshold_from_histogram(levels);
  if (!d.threshold) return d;  // a single distinct value: no subgoals
  d.subgoals = sparse_non_maximum_suppression(scores, d.threshold, listed, map, config.nms_radius, config.nms);
  return d;
}

Detection detect_subgoals(std::span<const double> scores, const CompactGraph& graph, const PostprocessConfig& config) {
  Detection d;
  if (!config.use_otsu) {
    d.subgoals = non_maximum_suppression(scores, graph, config.nms_radius, config.nms);
    return d;
  }
  d.threshold = otsu_threshold(scores);
  if (!d.threshold) return d;
  std::vector<double> kept(scores.begin(), scores.end());
  for (double& v : kept) v = v > *d.threshold ? v : 0.0;  // score = MC * [MC > t], as on the grid
  d.subgoals = non_maximum_suppression(kept, graph, config.nms_radius, config.nms);
  return d;
}

}  // namespace subgoal
