#include "subgoal/transition_graph.hpp"

#include <algorithm>
#include <cassert>
#include <numeric>
#include <stdexcept>
#include <utility>

#include <fmt/format.h>

#include "subgoal/grid_map.hpp"
#include "subgoal/grid_world.hpp"

namespace subgoal {

TransitionCounts::TransitionCounts(int num_states)
    : arcs_(static_cast<std::size_t>(num_states)),
      self_(static_cast<std::size_t>(num_states), 0.0),
      out_total_(static_cast<std::size_t>(num_states), 0.0),
      visited_(static_cast<std::size_t>(num_states), 0) {}

void TransitionCounts::mark_visited(StateId s) {
  assert(s >= 0 && s < num_states());
  auto& flag = visited_[static_cast<std::size_t>(s)];
  if (flag == 0) {
    flag = 1;
    ++num_visited_;
  }
}

void TransitionCounts::add(StateId from, StateId to) {
  assert(from >= 0 && from < num_states() && to >= 0 && to < num_states());
  mark_visited(from);
  mark_visited(to);
  out_total_[static_cast<std::size_t>(from)] += 1.0;
  if (from == to) {
    self_[static_cast<std::size_t>(from)] += 1.0;
    return;
  }
  auto& row = arcs_[static_cast<std::size_t>(from)];
  for (Arc& arc : row) {
    if (arc.to == to) {
      arc.count += 1.0;
      return;
    }
  }
  row.push_back({to, 1.0});
  ++num_arcs_;
}

void TransitionCounts::clear() {
  for (auto& row : arcs_) row.clear();
  std::fill(self_.begin(), self_.end(), 0.0);
  std::fill(out_total_.begin(), out_total_.end(), 0.0);
  std::fill(visited_.begin(), visited_.end(), static_cast<unsigned char>(0));
  num_visited_ = 0;
  num_arcs_ = 0;
}

double TransitionCounts::count(StateId from, StateId to) const noexcept {
  if (from == to) return self_count(from);
  for (const Arc& arc : arcs(from)) {
    if (arc.to == to) return arc.count;
  }
  return 0.0;
}

namespace {

// Sorts every CSR row by target and merges duplicate targets (adding weights).
void finish_rows(CompactGraph& g, std::vector<std::vector<std::pair<int, double>>>& rows) {
  const int n = g.num_vertices();
  g.offsets.assign(static_cast<std::size_t>(n) + 1, 0);
  g.targets.clear();
  g.weights.clear();
  for (int v = 0; v < n; ++v) {
    auto& row = rows[static_cast<std::size_t>(v)];
    std::sort(row.begin(), row.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    for (std::size_t i = 0; i < row.size(); ++i) {
      if (!g.targets.empty() && static_cast<int>(g.targets.size()) > g.offsets[static_cast<std::size_t>(v)] &&
          g.targets.back() == row[i].first) {
        g.weights.back() += row[i].second;
      } else {
        g.targets.push_back(row[i].first);
        g.weights.push_back(row[i].second);
      }
    }
    g.offsets[static_cast<std::size_t>(v) + 1] = static_cast<int>(g.targets.size());
  }
}

}  // namespace

CompactGraph compact_graph(const TransitionCounts& counts, GraphKind kind) {
  CompactGraph g;
  g.kind = kind;
  const int num_states = counts.num_states();
  g.vertex_of.assign(static_cast<std::size_t>(num_states), -1);
  g.states.reserve(static_cast<std::size_t>(counts.num_visited()));
  for (StateId s = 0; s < num_states; ++s) {
    if (counts.visited(s)) {
      g.vertex_of[static_cast<std::size_t>(s)] = g.num_vertices();
      g.states.push_back(s);
    }
  }
  std::vector<std::vector<std::pair<int, double>>> rows(g.states.size());
  for (int u = 0; u < g.num_vertices(); ++u) {
    for (const auto& arc : counts.arcs(g.states[static_cast<std::size_t>(u)])) {
      const int v = g.vertex_of[static_cast<std::size_t>(arc.to)];
      rows[static_cast<std::size_t>(u)].emplace_back(v, arc.count);
      if (kind == GraphKind::undirected) rows[static_cast<std::size_t>(v)].emplace_back(u, arc.count);
    }
  }
  finish_rows(g, rows);
  return g;
}

CompactGraph make_compact_graph(int num_states, std::vector<StateId> states, std::span<const WeightedEdge> edges,
                                GraphKind kind) {
  CompactGraph g;
  g.kind = kind;
  g.states = std::move(states);
  g.vertex_of.assign(static_cast<std::size_t>(num_states), -1);
  for (int v = 0; v < g.num_vertices(); ++v) {
    assert(v == 0 || g.states[static_cast<std::size_t>(v) - 1] < g.states[static_cast<std::size_t>(v)]);
    g.vertex_of[static_cast<std::size_t>(g.states[static_cast<std::size_t>(v)])] = v;
  }
  std::vector<std::vector<std::pair<int, double>>> rows(g.states.size());
  for (const auto& e : edges) {
    const int u = g.vertex_of[static_cast<std::size_t>(e.from)];
    const int v = g.vertex_of[static_cast<std::size_t>(e.to)];
    assert(u >= 0 && v >= 0 && u != v);
    rows[static_cast<std::size_t>(u)].emplace_back(v, e.weight);
    if (kind == GraphKind::undirected) rows[static_cast<std::size_t>(v)].emplace_back(u, e.weight);
  }
  finish_rows(g, rows);
  return g;
}

std::vector<int> bfs_hops(const CompactGraph& graph, std::span<const int> sources,
                          std::span<const unsigned char> blocked) {
  assert(blocked.empty() || static_cast<int>(blocked.size()) == graph.num_vertices());
  std::vector<int> hops(static_cast<std::size_t>(graph.num_vertices()), -1);
  std::vector<int> queue;
  queue.reserve(hops.size());
  for (int s : sources) {
    if (hops[static_cast<std::size_t>(s)] < 0) {
      hops[static_cast<std::size_t>(s)] = 0;
      queue.push_back(s);
    }
  }
  for (std::size_t head = 0; head < queue.size(); ++head) {
    const int u = queue[head];
    for (int v : graph.neighbours(u)) {
      if (hops[static_cast<std::size_t>(v)] < 0 && (blocked.empty() || !blocked[static_cast<std::size_t>(v)])) {
        hops[static_cast<std::size_t>(v)] = hops[static_cast<std::size_t>(u)] + 1;
        queue.push_back(v);
      }
    }
  }
  return hops;
}

CompactGraph reversed(const CompactGraph& graph) {
  if (graph.kind == GraphKind::undirected) return graph;
  CompactGraph g;
  g.kind = graph.kind;
  g.states = graph.states;
  g.vertex_of = graph.vertex_of;
  std::vector<std::vector<std::pair<int, double>>> rows(g.states.size());
  for (int u = 0; u < graph.num_vertices(); ++u) {
    const auto nb = graph.neighbours(u);
    const auto w = graph.neighbour_weights(u);
    for (std::size_t k = 0; k < nb.size(); ++k) rows[static_cast<std::size_t>(nb[k])].emplace_back(u, w[k]);
  }
  finish_rows(g, rows);
  return g;
}

std::vector<int> hops_to(const CompactGraph& backward, StateId target, std::span<const StateId> blocked) {
  const int n = static_cast<int>(backward.vertex_of.size());
  const auto check = [n](StateId s, const char* what) {
    if (s < 0 || s >= n) throw std::out_of_range(fmt::format("{} {} is outside [0, {})", what, s, n));
  };
  check(target, "target");
  std::vector<unsigned char> is_blocked(static_cast<std::size_t>(backward.num_vertices()), 0);
  for (StateId b : blocked) {
    check(b, "blocked state");
    const int v = backward.vertex_of[static_cast<std::size_t>(b)];
    if (v >= 0) is_blocked[static_cast<std::size_t>(v)] = 1;
  }
  std::vector<int> distance(static_cast<std::size_t>(n), -1);
  distance[static_cast<std::size_t>(target)] = 0;
  const int source = backward.vertex_of[static_cast<std::size_t>(target)];
  if (source < 0) return distance;
  const int sources[1] = {source};
  const std::vector<int> hops = bfs_hops(backward, sources, is_blocked);
  for (int v = 0; v < backward.num_vertices(); ++v)
    distance[static_cast<std::size_t>(backward.states[static_cast<std::size_t>(v)])] =
        hops[static_cast<std::size_t>(v)];
  return distance;
}

TransitionCounts model_transition_counts(const GridWorld& env) {
  TransitionCounts counts(env.num_states());
  for (StateId s = 0; s < env.num_states(); ++s) {
    if (env.is_terminal(s)) continue;
    for (ActionId a = 0; a < env.num_actions(); ++a)
      for (const Outcome& o : env.outcomes(s, a))
        if (o.probability > 0.0) counts.add(s, o.next_state);
  }
  return counts;
}

TransitionCounts adjacent_moves(const GridMap& map) {
  TransitionCounts counts(map.num_states());
  constexpr int dr[4] = {-1, 1, 0, 0};
  constexpr int dc[4] = {0, 0, -1, 1};
  for (StateId s = 0; s < map.num_states(); ++s) {
    counts.mark_visited(s);
    const Cell c = map.cell(s);
    for (int a = 0; a < 4; ++a)
      if (auto t = map.state_at({c.row + dr[a], c.col + dc[a]})) counts.add(s, *t);
  }
  return counts;
}

std::vector<int> largest_component(const CompactGraph& graph) {
  const int n = graph.num_vertices();
  // Union-find over the arcs, so a directed graph's components are its weak components.
  std::vector<int> parent(static_cast<std::size_t>(n));
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int v) {
    while (parent[static_cast<std::size_t>(v)] != v) {
      parent[static_cast<std::size_t>(v)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(v)])];
      v = parent[static_cast<std::size_t>(v)];
    }
    return v;
  };
  for (int u = 0; u < n; ++u) {
    for (int v : graph.neighbours(u)) {
      const int a = find(u);
      const int b = find(v);
      if (a != b) parent[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);
    }
  }
  std::vector<int> size(static_cast<std::size_t>(n), 0);
  for (int v = 0; v < n; ++v) ++size[static_cast<std::size_t>(find(v))];
  int best = -1;
  for (int v = 0; v < n; ++v) {  // roots are the lowest vertex of their component
    if (find(v) == v && (best < 0 || size[static_cast<std::size_t>(v)] > size[static_cast<std::size_t>(best)]))
      best = v;
  }
  std::vector<int> out;
  if (best < 0) return out;
  for (int v = 0; v < n; ++v) {
    if (find(v) == best) out.push_back(v);
  }
  return out;
}

CompactGraph induced_subgraph(const CompactGraph& graph, std::span<const int> vertices) {
  CompactGraph g;
  g.kind = graph.kind;
  g.vertex_of.assign(graph.vertex_of.size(), -1);
  std::vector<int> local(static_cast<std::size_t>(graph.num_vertices()), -1);
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    const int v = vertices[i];
    local[static_cast<std::size_t>(v)] = static_cast<int>(i);
    const StateId s = graph.states[static_cast<std::size_t>(v)];
    g.states.push_back(s);
    g.vertex_of[static_cast<std::size_t>(s)] = static_cast<int>(i);
  }
  g.offsets.assign(vertices.size() + 1, 0);
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    const int v = vertices[i];
    const auto nb = graph.neighbours(v);
    const auto w = graph.neighbour_weights(v);
    for (std::size_t k = 0; k < nb.size(); ++k) {
      const int lv = local[static_cast<std::size_t>(nb[k])];
      if (lv >= 0) {
        g.targets.push_back(lv);
        g.weights.push_back(w[k]);
      }
    }
    g.offsets[i + 1] = static_cast<int>(g.targets.size());
  }
  return g;
}

}  // namespace subgoal
