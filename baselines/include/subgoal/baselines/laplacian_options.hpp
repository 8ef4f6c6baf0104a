#pragma once
/// \file laplacian_options.hpp
/// The Laplacian / covering-options family: subgoals at the extremes of the smallest
/// eigenvectors of the observed state graph's Laplacian.
///
/// - Covering options (Jinnai, Park, Abel & Konidaris 2019, "Discovering options for exploration
///   by minimizing cover time", ICML, Algorithm 1): compute the Fiedler vector f (eigenvector of
///   the second smallest eigenvalue lambda_2, the algebraic connectivity) of L = D - A; the option
///   joins v_min = argmin f and v_max = argmax f; add the edge {v_min, v_max} to the graph (the
///   option makes them adjacent) and repeat, `options` times. Subgoals = every v_min, v_max found.
/// - Eigenoptions (Machado, Bellemare & Bowling 2017, "A Laplacian framework for option discovery
///   in reinforcement learning", ICML): the eigenvectors e_2..e_{k+1} of the normalised Laplacian
///   L_sym = I - D^{-1/2} A D^{-1/2} (proto-value functions) define eigenpurposes
///   r_e(s, s') = e(s') - e(s); an eigenoption for e and one for -e terminate where their
///   eigenpurpose cannot grow, whose global instance is argmax e and argmin e. Subgoals = those
///   extremes for the k = `eigenvectors` smallest non-trivial eigenvectors.
/// Graph: the undirected, unweighted graph of observed transitions (A_uv = 1 when u -> v or
/// v -> u was seen), restricted to its largest connected component; recomputed each episode.
/// Scores: covering, |f(s)| / max |f| of the first Fiedler vector; eigenoptions, max_i |e_i(s)| /
/// max |e_i|; 0 outside the component. `detect=native` (default) reports the extremes; with
/// `detect=postprocess` Otsu + NMS run on the scores instead. Ties: extremes within a relative
/// eigenvector_tie_tolerance are equal (lowest state id wins), repeated eigenvalues get the
/// canonical basis of `canonical_laplacian_eigenpairs`, so the subgoals do not depend on the
/// solver. These subgoals are peripheral states by construction (the papers aim at exploration,
/// not bottlenecks); the family is included so its behaviour is measured.
/// Cost per episode: `options` (resp. one) eigen-solves, dense O(n^3) for n <= dense_limit, else
/// Spectra's shift-invert Lanczos (spectral.hpp); O(out-degree) per step.

#include <cstdint>
#include <utility>
#include <vector>

#include "subgoal/baselines/detect_rule.hpp"
#include "subgoal/baselines/spectral.hpp"
#include "subgoal/source.hpp"
#include "subgoal/transition_graph.hpp"

namespace subgoal::baselines {

/// Which member of the family.
enum class LaplacianFamily { covering_options, eigenoptions };

/// Parameters of the Laplacian-family sources.
struct LaplacianOptionsConfig {
  LaplacianFamily family = LaplacianFamily::covering_options;
  /// `options` (covering) or `eigenvectors` (eigenoptions): how many, [1, 64].
  int count = 2;
  /// `laplacian`: unnormalized (covering default) or normalized (eigenoptions default).
  LaplacianKind laplacian = LaplacianKind::unnormalized;
  DetectRule detect = DetectRule::native;
  /// The eigen-solver (not a parameter key: the subgoals do not depend on it, see
  /// `canonical_laplacian_eigenpairs`; tests set it to compare the solvers).
  EigenMethod method = EigenMethod::automatic;
  /// `recompute-every`: k = solve only at the end of episodes k, 2k, ... (1 = every episode whose
  /// graph changed, today's behaviour); in between the last solve's scores and extremes stand
  /// (none before the first). Range [1, 1e6]. Bounds the cost on large maps (seconds a solve at
  /// 10^5 observed states, docs/performance-baselines.md).
  int recompute_every = 1;
  PostprocessConfig postprocess{};
  /// The parameter table (param_table.hpp); the count's key depends on the family.
  template <class V>
  void visit(V& v) {
    static constexpr std::array<ParamChoice<LaplacianKind>, 2> kinds{
        {{"unnormalized", LaplacianKind::unnormalized}, {"normalized", LaplacianKind::normalized}}};
    if (family == LaplacianFamily::covering_options) {
      v.integer("options", count, ParamRange::closed(1, 64), "options generated (up to 2 subgoals each)");
    } else {
      v.integer("eigenvectors", count, ParamRange::closed(1, 64), "number of non-trivial eigenvectors");
    }
    v.choice("laplacian", laplacian, kinds, "which Laplacian");
    v.choice("detect", detect, detect_rule_choices,
             "native: the extremes of the eigenvectors; postprocess: Otsu + NMS on the scores");
    v.integer("recompute-every", recompute_every, ParamRange::closed(1, 1e6),
              "solve at the end of every k-th episode only (1 = every episode)");
    postprocess.visit(v);
  }
  /// The defaults of `family`: covering options 2 options of L = D - A, eigenoptions 4 eigenvectors
  /// of the normalised Laplacian.
  static LaplacianOptionsConfig defaults(LaplacianFamily family);
  void validate() const;
  /// Reads the family's keys and the post-processing keys; rejects unknown keys.
  static LaplacianOptionsConfig from_params(LaplacianFamily family, const ParamMap& params);
};

/// Covering options on a connected undirected graph with at least 3 vertices.
struct CoveringOptions {
  std::vector<std::pair<int, int>> pairs;  ///< (v_min, v_max) of each successive Fiedler vector
  Eigen::VectorXd first_fiedler;           ///< the Fiedler vector of the graph itself
};
/// Runs Algorithm 1 of Jinnai et al. 2019 for `count` options: each pair is joined by an edge
/// before the next solve. Complexity: `count` eigen-solves.
CoveringOptions covering_options(const CompactGraph& graph, int count, LaplacianKind kind,
                                 EigenMethod method = EigenMethod::automatic);

class LaplacianOptionsSource final : public SubgoalSource {
 public:
  LaplacianOptionsSource(const SourceContext& context, LaplacianOptionsConfig config);
  const LaplacianOptionsConfig& config() const noexcept { return config_; }
  /// The extremes found at the last end_episode, ascending.
  const SubgoalList& extremes() const noexcept { return extremes_; }

 private:
  void do_begin_episode(StateId start, const QTableView& learner) override;
  void do_observe(const Transition& t, const QTableView& learner) override;
  void do_end_episode() override;
  std::span<const double> do_scores() const override { return scores_; }
  Detection do_detect() const override;
  void do_reset() override;

  LaplacianOptionsConfig config_;
  TransitionCounts counts_;
  std::vector<double> scores_;
  SubgoalList extremes_;
  // The eigenvectors depend only on the unweighted observed graph, which stops changing once the
  // rooms are explored: (visited states, arcs) at the last computation, to skip identical work.
  std::pair<int, int> computed_for_{-1, -1};
  std::uint64_t episodes_ = 0;  // episodes ended since construction or reset
};

}  // namespace subgoal::baselines
