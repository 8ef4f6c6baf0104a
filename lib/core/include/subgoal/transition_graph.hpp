#pragma once
/// \file transition_graph.hpp
/// The one graph of observed transitions of the library: the graph baselines (betweenness, Q-cut,
/// L-cut, the Laplacian family) and the option constructions (initiation sets by hop distance) both
/// work on it. Plain types, so that no header of ours includes Boost.Graph.
///
/// Vertices are only the free cells the agent has been seen in (a `filtered_graph` over the whole
/// grid would still count wall and unvisited cells as vertices and break the normalisation of
/// betweenness).

#include <span>
#include <vector>

#include "subgoal/types.hpp"

namespace subgoal {
class GridMap;
class GridWorld;
}  // namespace subgoal

namespace subgoal {

/// Counts of observed transitions `s -> s'` between states of one environment.
/// Self-transitions (wall bumps, a failed transfer) are counted apart from the arcs.
/// Memory O(num_states + distinct arcs); `add` is O(out-degree of s).
class TransitionCounts {
 public:
  /// One arc of the observed graph: the target state and how often `s -> to` was observed.
  struct Arc {
    StateId to = 0;
    double count = 0.0;
  };

  /// Precondition: num_states >= 0.
  explicit TransitionCounts(int num_states);

  /// Records that the agent was in `s` (e.g. an episode's first state). Precondition: valid id.
  void mark_visited(StateId s);
  /// Records one transition (both endpoints become visited). Preconditions: valid ids.
  void add(StateId from, StateId to);
  /// Forgets everything.
  void clear();

  int num_states() const noexcept { return static_cast<int>(arcs_.size()); }
  bool visited(StateId s) const noexcept { return visited_[static_cast<std::size_t>(s)] != 0; }
  /// Number of distinct visited states.
  int num_visited() const noexcept { return num_visited_; }
  /// Number of distinct arcs between different states observed so far. With num_visited() it
  /// identifies the unweighted observed graph: both only grow, and the graph changes iff one does.
  int num_arcs() const noexcept { return num_arcs_; }
  /// Arcs out of `s` to other states, in order of first observation.
  std::span<const Arc> arcs(StateId s) const noexcept { return arcs_[static_cast<std::size_t>(s)]; }
  /// How often `s -> s` was observed.
  double self_count(StateId s) const noexcept { return self_[static_cast<std::size_t>(s)]; }
  /// All transitions observed out of `s`, self-transitions included.
  double out_total(StateId s) const noexcept { return out_total_[static_cast<std::size_t>(s)]; }
  /// How often `from -> to` was observed (`from == to`: the self count). O(out-degree).
  double count(StateId from, StateId to) const noexcept;

 private:
  std::vector<std::vector<Arc>> arcs_;
  std::vector<double> self_;
  std::vector<double> out_total_;
  std::vector<unsigned char> visited_;
  int num_visited_ = 0;
  int num_arcs_ = 0;
};

/// Whether a compact graph keeps the direction of the observed transitions.
enum class GraphKind {
  directed,    ///< arc u -> v when `s_u -> s_v` was observed; weight = its count
  undirected,  ///< edge {u, v} when either direction was observed; weight = the sum of both counts
};

/// A compact graph over the visited states in compressed-sparse-row form. Vertex `v` is state
/// `states[v]`; vertices are numbered in increasing state id, and every vertex's neighbours are
/// sorted by vertex number, so the graph depends only on the set of counts, never on the order in
/// which transitions arrived. An undirected graph stores each edge in both rows.
struct CompactGraph {
  GraphKind kind = GraphKind::undirected;
  std::vector<StateId> states;  ///< vertex -> state id (ascending)
  std::vector<int> vertex_of;   ///< state id -> vertex, -1 for states never visited
  std::vector<int> offsets;     ///< size num_vertices() + 1
  std::vector<int> targets;     ///< neighbours, row by row
  std::vector<double> weights;  ///< transition counts, parallel to `targets`

  int num_vertices() const noexcept { return static_cast<int>(states.size()); }
  /// Number of stored arcs (an undirected edge counts twice).
  int num_arcs() const noexcept { return static_cast<int>(targets.size()); }
  std::span<const int> neighbours(int v) const noexcept {
    return {targets.data() + offsets[static_cast<std::size_t>(v)],
            static_cast<std::size_t>(offsets[static_cast<std::size_t>(v) + 1] - offsets[static_cast<std::size_t>(v)])};
  }
  std::span<const double> neighbour_weights(int v) const noexcept {
    return {weights.data() + offsets[static_cast<std::size_t>(v)],
            static_cast<std::size_t>(offsets[static_cast<std::size_t>(v) + 1] - offsets[static_cast<std::size_t>(v)])};
  }
};

/// Builds the compact graph of the visited states. Complexity O(V + E log d) (d = max degree).
CompactGraph compact_graph(const TransitionCounts& counts, GraphKind kind);

/// Builds a compact graph from explicit vertex and weighted-edge lists (tests, local graphs).
/// `num_states` sizes `vertex_of`; `states` must be ascending and distinct; each edge is
/// (state a, state b, weight) with a != b, and for GraphKind::undirected is stored both ways
/// (duplicate edges are merged by adding their weights).
struct WeightedEdge {
  StateId from = 0;
  StateId to = 0;
  double weight = 1.0;
};
CompactGraph make_compact_graph(int num_states, std::vector<StateId> states, std::span<const WeightedEdge> edges,
                                GraphKind kind);

/// Hop distances from the vertices in `sources` (multi-source BFS, arcs followed in their
/// direction) - the one breadth-first search of the library. Vertices flagged in `blocked` (empty,
/// or one flag per vertex) are never entered; a source is always allowed. Unreachable vertices get
/// -1. Complexity O(V + E).
std::vector<int> bfs_hops(const CompactGraph& graph, std::span<const int> sources,
                          std::span<const unsigned char> blocked = {});

/// The directed graph with every arc reversed (an undirected graph is returned unchanged).
/// Complexity O(V + E log d).
CompactGraph reversed(const CompactGraph& graph);

/// Per state id, the hop distance to `target` along the arcs of `backward` (a graph built by
/// `reversed(compact_graph(counts, GraphKind::directed))`), never passing through the states in
/// `blocked` (the target itself is always allowed). -1 where `target` cannot be reached; the target
/// gets 0 even when it was never visited. Throws std::out_of_range for bad ids. Complexity O(V + E).
std::vector<int> hops_to(const CompactGraph& backward, StateId target, std::span<const StateId> blocked = {});

/// Every transition the model of `env` allows: one count for each outcome with positive
/// probability of each action in each non-terminal state (self-transitions included).
/// Complexity O(S A).
TransitionCounts model_transition_counts(const GridWorld& env);

/// The fully observed map: every state marked visited and every move between 4-adjacent free
/// cells counted once (both directions). The graph an agent would observe after exploring
/// everything; for scale benchmarks and tests of the graph baselines. Complexity O(S).
TransitionCounts adjacent_moves(const GridMap& map);

/// The vertices of the largest connected component (edges taken as undirected), ascending;
/// among equal sizes the component holding the lowest vertex wins. Complexity O(V + E).
std::vector<int> largest_component(const CompactGraph& graph);

/// The subgraph induced by `vertices` (ascending vertex numbers of `graph`), renumbered
/// 0..k-1 in the same order; `states` and `vertex_of` refer to the original state ids.
CompactGraph induced_subgraph(const CompactGraph& graph, std::span<const int> vertices);

}  // namespace subgoal
