#pragma once
/// \file q_cut.hpp
/// Q-cut (Menache, Mannor & Shimkin 2002, "Q-Cut - Dynamic discovery of sub-goals in
/// reinforcement learning", ECML): a minimum s-t cut of the observed transition graph whose arc
/// capacities are the empirical transition probabilities; the states just across the cut are the
/// subgoals ("the bottleneck states through which the flow from the start region must pass").
///
/// Graph (section 3 of the paper): vertices = observed states, arc u -> v with capacity
/// c(u, v) = n(u -> v) / n(u), n(u) = all transitions observed out of u (wall bumps included:
/// the capacity is the estimated P(v | u) under the agent's behaviour).
/// Source = the start region: every observed episode start and the observed states within
/// `region-radius` hops of one (undirected hops). Sink = the goal region: the goal once it has
/// been reached, before that the observed state farthest from the start region (most visits,
/// then lowest id, among equally far ones), plus the states within `region-radius` hops of it
/// that are not in the source region. Regions are tied to a super-source / super-sink with
/// capacity n + 1 (more than any cut).
/// The max flow is Boost.Graph's `boykov_kolmogorov_max_flow`; the source side S of the
/// minimum cut is the set reachable from the super-source in the residual graph (the cut nearest
/// the source when several are minimal). Complexity per episode: O(E V^2 |C|) worst case for
/// Boykov-Kolmogorov (C = min cut), near-linear on grid graphs in practice; per step
/// O(out-degree).
///
/// Scores: score(v) = sum of the capacities of the cut arcs u -> v entering v (v on the sink
/// side). `detect=native` (default): the subgoals are every v with a positive score (the cut's
/// entry states), sorted; `detect=postprocess`: Otsu + NMS over the scores like other sources.
/// Menache et al.'s ratio-cut quality, cut / (|S| |T|), is reported by `ratio_cut()` but not
/// thresholded (our choice: every run gets its best cut).

#include <vector>

#include "subgoal/baselines/detect_rule.hpp"
#include "subgoal/source.hpp"
#include "subgoal/transition_graph.hpp"

namespace subgoal::baselines {

/// Parameters of the Q-cut source.
struct QCutConfig {
  int region_radius = 1;                   ///< `region-radius`, hops around the start and the sink, [0, 1000]
  DetectRule detect = DetectRule::native;  ///< `detect`
  PostprocessConfig postprocess{};
  void validate() const;
  /// Reads `region-radius`, `detect` and the post-processing keys; rejects unknown keys.
  static QCutConfig from_params(const ParamMap& params);
};

/// The result of one minimum-cut computation, in state ids.
struct CutResult {
  std::vector<StateId> source_side;  ///< S (observed states), ascending
  std::vector<WeightedEdge> cut;     ///< arcs u -> v with u in S, v not in S; weight = capacity
  double value = 0.0;                ///< max-flow value = sum of cut capacities
};

/// Minimum cut between two disjoint, non-empty state sets on the directed capacity graph of
/// `counts` (capacities n(u->v)/n(u)). Sets must contain only visited states.
CutResult minimum_cut(const TransitionCounts& counts, std::span<const StateId> sources, std::span<const StateId> sinks);

class QCutSource final : public SubgoalSource {
 public:
  explicit QCutSource(const SourceContext& context, QCutConfig config = {});
  const QCutConfig& config() const noexcept { return config_; }
  /// The last cut (empty before the first episode or when no sink exists).
  const CutResult& last_cut() const noexcept { return cut_; }
  /// Menache et al.'s ratio cut of the last cut: value / (|S| |T|) (0 when undefined).
  double ratio_cut() const noexcept { return ratio_cut_; }

 private:
  void do_begin_episode(StateId start, const QTableView& learner) override;
  void do_observe(const Transition& t, const QTableView& learner) override;
  void do_end_episode() override;
  std::span<const double> do_scores() const override { return scores_; }
  Detection do_detect() const override;
  std::vector<NamedMap> do_diagnostics() const override;
  void do_reset() override;

  QCutConfig config_;
  TransitionCounts counts_;
  std::vector<unsigned char> is_start_;
  std::vector<double> scores_;
  CutResult cut_;
  double ratio_cut_ = 0.0;
};

}  // namespace subgoal::baselines
