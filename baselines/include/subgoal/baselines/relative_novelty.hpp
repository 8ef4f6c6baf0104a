#pragma once
/// \file relative_novelty.hpp
/// Relative novelty (Şimşek & Barto 2004, "Using relative novelty to identify useful temporal
/// abstractions in reinforcement learning", ICML): access states - doorways - are where the
/// agent passes from familiar to novel parts of the state space.
///
/// Along each episode's trajectory x_0, x_1, ..., x_T (the first state and every next state; a
/// wall bump repeats a state):
/// - novelty at time i: nu_i = n_i(x_i)^(-1/2), n_i(x) = visits of x up to and including time i,
///   counted from the episode's start (`memory=episode`, default) or from the run's start
///   (`memory=run`);
/// - relative novelty of the visit at time i, for l <= i <= T - l + 1 (l = `lag`):
///   RN_i = (sum_{j=i}^{i+l-1} nu_j) / (sum_{j=i-l}^{i-1} nu_j), the novelty of the forward window
///   (the state itself and the l - 1 after it) over that of the l states before it.
/// Each visit with a complete window adds one RN score to its state. A target (access state) is
/// a state whose RN scores are often high: score(s) = (number of RN scores of s above
/// `threshold`) / (number of RN scores of s), for states with at least `min-scores` of them, else
/// 0 (our reading of the paper's decision rule on the RN-score distribution; the fixed
/// acceptance fraction is replaced by the shared Otsu + NMS).
/// Cost O(1) per step; O(T) per episode.

#include <vector>

#include "subgoal/source.hpp"

namespace subgoal::baselines {

/// Parameters of the relative-novelty source.
struct RelativeNoveltyConfig {
  int lag = 7;              ///< `lag`: window length l (the paper's value), [1, 10000]
  double threshold = 2.0;   ///< `threshold`: an RN score above this is "high", [0, 1e6]
  int min_scores = 5;       ///< `min-scores`: RN scores a state needs before it is scored, [1, 1e6]
  bool run_memory = false;  ///< `memory=run`: novelty counts over the run instead of per episode
  PostprocessConfig postprocess{};
  void validate() const;
  /// Reads `lag`, `threshold`, `min-scores`, `memory` and the post-processing keys.
  static RelativeNoveltyConfig from_params(const ParamMap& params);
};

/// The RN scores of one trajectory given per-time novelty values (see the file comment): entry i
/// of the result belongs to time lag + i. Empty when the trajectory is shorter than 2 lag.
std::vector<double> relative_novelty_scores(std::span<const double> novelty, int lag);

class RelativeNoveltySource final : public SubgoalSource {
 public:
  explicit RelativeNoveltySource(const SourceContext& context, RelativeNoveltyConfig config = {});
  const RelativeNoveltyConfig& config() const noexcept { return config_; }
  /// Per state: RN scores recorded / those above the threshold.
  const std::vector<double>& score_counts() const noexcept { return total_; }
  const std::vector<double>& high_counts() const noexcept { return high_; }

 private:
  void do_begin_episode(StateId start, const QTableView& learner) override;
  void do_observe(const Transition& t, const QTableView& learner) override;
  void do_end_episode() override;
  std::span<const double> do_scores() const override { return scores_; }
  std::vector<NamedMap> do_diagnostics() const override;
  void do_reset() override;
  void visit(StateId s);

  RelativeNoveltyConfig config_;
  std::vector<StateId> trajectory_;
  std::vector<double> novelty_;   // nu_i along the trajectory
  std::vector<double> visits_;    // n(x) (this episode or the run)
  std::vector<StateId> touched_;  // states whose episode counts must be cleared
  std::vector<double> total_;
  std::vector<double> high_;
  std::vector<double> scores_;
};

}  // namespace subgoal::baselines
