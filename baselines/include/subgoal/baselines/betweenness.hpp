#pragma once
/// \file betweenness.hpp
/// Betweenness centrality of the observed transition graph (Şimşek & Barto 2008, "Skill
/// characterization based on betweenness": subgoals are local maxima of betweenness).
///
/// C_B(v) = sum_{s != v != t} sigma_st(v) / sigma_st, with sigma_st the number of shortest
/// (fewest-hop) paths from s to t and sigma_st(v) those through v (Brandes 2001, eq. 1).
/// Normalised to [0, 1]: divided by (n-1)(n-2) on the directed graph and by (n-1)(n-2)/2 on the
/// undirected one, n = number of observed states. Exact values come from Boost.Graph's
/// `brandes_betweenness_centrality` (O(nm) time, O(n + m) memory); the sampled-pivot estimate
/// (Brandes & Pich 2007, "Centrality estimation in large networks", the uniform-random-pivot
/// strategy) runs Brandes's single-source accumulation from K pivots drawn uniformly without
/// replacement and extrapolates by n/K: O(Km) time, unbiased.

#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "subgoal/source.hpp"
#include "subgoal/transition_graph.hpp"

namespace subgoal::baselines {

/// Parameters of the betweenness source.
struct BetweennessConfig {
  bool directed = false;  ///< `directed`: keep transition directions (the goal has no out-arcs)
  /// `pivots`: 0 = exact (every vertex a source); K > 0 = the Brandes-Pich estimate from K
  /// pivots, redrawn every episode (K >= n observed states falls back to exact). Range [0, 1e6].
  int pivots = 0;
  /// `recompute-every`: k = recompute the scores only at the end of episodes k, 2k, 3k, ... (1 =
  /// every episode, today's behaviour); in between, the scores and subgoals of the last
  /// recomputation stand (all 0 before the first). Range [1, 1e6].
  int recompute_every = 1;
  PostprocessConfig postprocess{};
  /// The parameter table (param_table.hpp).
  template <class V>
  void visit(V& v) {
    v.boolean("directed", directed, "keep the direction of transitions (the goal has no out-arcs)");
    v.integer("pivots", pivots, ParamRange::closed(0, 1e6),
              "0 = exact; K = Brandes-Pich estimate from K pivots, redrawn at every recomputation");
    v.integer("recompute-every", recompute_every, ParamRange::closed(1, 1e6),
              "recompute the scores at the end of every k-th episode only (1 = every episode)");
    postprocess.visit(v);
  }
  void validate() const;
  /// Reads `directed`, `pivots`, `recompute-every` and the post-processing keys; rejects unknown keys.
  static BetweennessConfig from_params(const ParamMap& params);
};

/// Exact normalised betweenness of every vertex of `graph` (Boost.Graph, unweighted: BFS).
/// Fewer than 3 vertices: all 0. Complexity O(V E).
std::vector<double> exact_betweenness(const CompactGraph& graph);

/// Normalised Brandes-Pich estimate from the given pivot vertices (distinct, in range):
/// (n / K) * sum over pivots p of the dependencies delta_p.(v), normalised as the exact values.
/// With every vertex as a pivot it equals `exact_betweenness` up to rounding. O(K E).
std::vector<double> pivot_betweenness(const CompactGraph& graph, std::span<const int> pivots);

/// K distinct vertices out of n drawn uniformly (partial Fisher-Yates with `rng.below`), sorted.
std::vector<int> draw_pivots(int n, int k, Rng& rng);

/// Scores = normalised betweenness of each state on the graph observed so far (0 for states
/// never visited), recomputed at the end of every `recompute_every`-th episode; subgoals by the
/// shared Otsu + NMS. Pivots drawn at the end of episode e come from
/// `Rng(derive_seed(context.seed, e))`, e = episodes ended before this one since construction or
/// reset, so a run is reproducible and independent of earlier draws.
/// Cost: O(out-degree) per step; per recomputation O(V + E log d) for the graph plus O(V E)
/// exact or O(K (V + E)) sampled; O(1) at the other episode ends. Memory of a sampled
/// recomputation: the CSR graph plus 32 bytes a vertex (no O(V^2) structure).
class BetweennessSource final : public SubgoalSource {
 public:
  explicit BetweennessSource(const SourceContext& context, BetweennessConfig config = {});
  const BetweennessConfig& config() const noexcept { return config_; }
  const TransitionCounts& transitions() const noexcept { return counts_; }

 private:
  void do_begin_episode(StateId start, const QTableView& learner) override;
  void do_observe(const Transition& t, const QTableView& learner) override;
  void do_end_episode() override;
  std::span<const double> do_scores() const override { return scores_; }
  void do_reset() override;

  BetweennessConfig config_;
  TransitionCounts counts_;
  std::vector<double> scores_;
  std::uint64_t episodes_ = 0;
  // Exact betweenness depends only on the unweighted observed graph: skip recomputing it while
  // (visited states, arcs) is unchanged.
  std::pair<int, int> computed_for_{-1, -1};
};

}  // namespace subgoal::baselines
