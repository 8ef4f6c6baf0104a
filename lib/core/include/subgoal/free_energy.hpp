#pragma once
/// \file free_energy.hpp
/// The free-energy subgoal detector of the paper (Mesbah et al.), exactly as
/// docs/specification.md "The free-energy detector" states it.

#include <array>
#include <vector>

#include "subgoal/source.hpp"

namespace subgoal {

/// Which implementation evaluates the two spaces at each step (docs/performance.md, "The fast kernel").
enum class FreeEnergyKernel : unsigned char {
  exact,  ///< the default: portable scalar code, bit-for-bit reproducible (the golden replay)
  fast,   ///< AVX2 + FMA, four actions in four lanes, vector ln/exp; equal to `exact` within a stated bound
};
/// The names of the `kernel` parameter.
inline constexpr std::array<ParamChoice<FreeEnergyKernel>, 2> free_energy_kernel_choices{
    {{"exact", FreeEnergyKernel::exact}, {"fast", FreeEnergyKernel::fast}}};

/// Detector parameters (defaults: the paper's alpha and beta; nu and L as docs/specification.md chooses).
struct FreeEnergyConfig {
  double alpha = 4.0;             ///< eq. 6-7 inverse temperature of the KL to pi_B, > 0
  double beta = 7.0;              ///< eq. 6-8 weight of the KL to the main space, > 0
  double nu = 0.05;               ///< eq. 11 confidence level, in (0, 3)
  double aggregation_radius = 2;  ///< L: phi(s) = free cells at Euclidean distance < L (a state graph: hops < L), > 0
  double tie_tolerance = 1e-9;    ///< eq. 29: Main wins when F_Main <= F_Agg + tolerance, >= 0
  /// The step's implementation; `fast` falls back to `exact` where the CPU lacks AVX2/FMA or the
  /// environment does not have four actions (FreeEnergySource::kernel() says which one runs).
  FreeEnergyKernel kernel = FreeEnergyKernel::exact;
  PostprocessConfig postprocess{};
  /// The parameter table (param_table.hpp); the post-processing keys follow under their own names.
  template <class V>
  void visit(V& v) {
    v.real("alpha", alpha, ParamRange::closed(1e-9, 1e9),
           "inverse temperature of the KL divergence to pi_B (the paper's value)", "eqs. 6-7");
    v.real("beta", beta, ParamRange::closed(1e-9, 1e9),
           "weight of the KL divergence to the main space (the paper's value)", "eqs. 6-8");
    v.real("nu", nu, ParamRange::open(0, 3),
           "confidence level of the value intervals (the paper gives none; our choice)", "eq. 11");
    v.real("L", aggregation_radius, ParamRange::closed(1e-9, 1e6),
           "aggregation radius: phi(s) = free cells at Euclidean distance < L, walls ignored (3x3 block for L = 2)",
           "eq. 28");
    v.real("tie-tolerance", tie_tolerance, ParamRange::closed(0, 1), "Main wins when F_Main <= F_Agg + tolerance",
           "eq. 29");
    v.choice("kernel", kernel, free_energy_kernel_choices,
             "exact: bit-for-bit reproducible; fast: AVX2 + FMA lanes (four actions; exact where unavailable), "
             "|F - F_exact| <= 1e-9 (1 + |F_exact|)");
    postprocess.visit(v);
  }
  /// Checks the table's ranges; throws ConfigError naming the key and the range.
  void validate() const;
  /// Reads alpha, beta, nu, L, tie-tolerance and the post-processing keys; rejects unknown keys.
  static FreeEnergyConfig from_params(const ParamMap& params);
};

/// The two state spaces of the paper.
enum class Space : int { main = 0, aggregation = 1 };

/// Maximum number of actions the detector supports.
inline constexpr int max_actions = 8;

/// The belief statistics of one state-action pair: n updates, sum S1 and sum of squares S2 of the
/// values Q(s,a) took right after each update (the paper's Q~_t), and Q itself.
struct ActionStats {
  double n = 0.0;
  double s1 = 0.0;
  double s2 = 0.0;
  double q = 0.0;
};

/// Everything computed for one state in one space (kept for tests and the golden replay).
struct SpaceEvaluation {
  int num_actions = 0;
  std::array<double, max_actions> q{};
  std::array<double, max_actions> n{};
  std::array<double, max_actions> mu{};
  std::array<double, max_actions> pi_ts{};
  std::array<double, max_actions> log_pi_ts{};  ///< U(a, s, m) = ln pi_TS (eq. 3)
  std::array<double, max_actions> pi_b{};
  std::array<double, max_actions> pi_star{};
  double free_energy = 0.0;
};

/// Evaluation of both spaces and the choice m* (eq. 29).
struct StateEvaluation {
  SpaceEvaluation main;
  SpaceEvaluation aggregation;
  Space best = Space::main;
};

/// Epsilon-greedy probabilities over q (ties among maxima share the greedy mass): pi_B.
void epsilon_greedy_probabilities(std::span<const double> q, double epsilon, std::span<double> out) noexcept;

/// The policy part of a space's evaluation (eqs. 3, 6, 7, 8): given `out.num_actions`, `out.q`,
/// `out.pi_ts` and `out.log_pi_ts`, computes pi_B, pi* and F. `main` is the main space's evaluation
/// at the same state (nullptr when `out` is the main space). Any source of pi_TS can use it (the
/// tabular intervals, or Monte-Carlo dropout in continuous spaces).
void evaluate_free_energy(const SpaceEvaluation* main, double epsilon, const FreeEnergyConfig& config,
                          SpaceEvaluation& out) noexcept;

/// Evaluates one space from its statistics: interval widths (eqs. 12-13), exact pi_TS (eq. 10),
/// then `evaluate_free_energy`. For the main space pass `main = nullptr`.
void evaluate_space(std::span<const ActionStats> stats, const SpaceEvaluation* main, double epsilon,
                    const FreeEnergyConfig& config, SpaceEvaluation& out) noexcept;

/// Aggregation-space statistics of a neighbourhood (eq. 28): sums of n, S1, S2 and the n-weighted
/// mean of Q (plain mean where the summed n is 0).
void aggregate_stats(std::span<const ActionStats* const> neighbours, int num_actions,
                     std::span<ActionStats> out) noexcept;

/// The free-energy source. Scores are the model-change counts MC(s) (eq. 14); subgoals come from
/// Otsu + NMS over them (Algorithm 1).
class FreeEnergySource final : public SubgoalSource {
 public:
  FreeEnergySource(const SourceContext& context, FreeEnergyConfig config = {});

  const FreeEnergyConfig& config() const noexcept { return config_; }
  /// The kernel that evaluates the spaces: `config().kernel`, except `exact` when `fast` was asked
  /// for but the CPU has no AVX2/FMA or the environment has not four actions.
  FreeEnergyKernel kernel() const noexcept { return fast_ ? FreeEnergyKernel::fast : FreeEnergyKernel::exact; }
  /// The statistics of (s, a) in the main space. The `num_actions` entries of one state are
  /// contiguous (`&stats(s, 0)` is a row); a state never touched reads all zeros.
  const ActionStats& stats(StateId s, ActionId a) const noexcept { return stats_row(s)[a]; }
  /// Model-change counts per state.
  const std::vector<double>& model_changes() const noexcept { return model_changes_; }
  /// m*(s) as last evaluated (Space::main for states never evaluated).
  Space last_choice(StateId s) const noexcept { return static_cast<Space>(last_choice_[s]); }
  /// phi(s): the aggregation neighbourhood of s (sorted state ids, s included).
  std::span<const StateId> neighbourhood(StateId s) const noexcept;
  /// States that hold statistics and a cached main-space evaluation: those evaluated or updated
  /// since the last reset (and those whose initial Q is not +0). The others read as all zeros.
  int touched_states() const noexcept { return static_cast<int>(main_cache_.size()); }
  /// Bytes held by the source's per-state tables (the capacities of its containers, not the
  /// process's memory): a few bytes per state for the dense arrays plus the neighbourhood, and
  /// about 600 bytes per touched state (docs/performance-baselines.md). O(1).
  std::size_t memory_bytes() const noexcept;

  /// Evaluates both spaces at s with the current tables and epsilon. O(|phi(s)| |A| + |A|^3).
  /// Not thread-safe (it fills an internal cache): a source belongs to one run.
  StateEvaluation evaluate(StateId s, double epsilon) const noexcept;
  /// Samples an action from pi*(.|s, m*(s)) (the acting mode of the paper's Figure 1):
  /// one `uniform()` draw, inverse CDF in action order.
  ActionId sample_action(StateId s, const QTableView& learner, Rng& rng) const;

 private:
  void do_begin_episode(StateId start, const QTableView& learner) override;
  void do_observe(const Transition& t, const QTableView& learner) override;
  std::span<const double> do_scores() const override { return model_changes_; }
  Detection do_detect() const override;
  void record_model_change(StateId s);
  std::vector<NamedMap> do_diagnostics() const override;
  Sarsa::Behaviour do_behaviour_policy() const override {
    return [this](StateId s, const QTableView& learner, Rng& rng) { return sample_action(s, learner, rng); };
  }
  void do_reset() override;
  Space choose(StateId s, double epsilon) const noexcept;
  const ActionStats* stats_row(StateId s) const noexcept {
    const int slot = slot_[static_cast<std::size_t>(s)];
    return slot < 0 ? untouched_row_.data() : &stats_[static_cast<std::size_t>(slot * num_actions_)];
  }
  int touch(StateId s) const;
  void refresh_main_widths(int slot) const noexcept;
  const SpaceEvaluation& main_evaluation(StateId s, double epsilon) const noexcept;
  void aggregation_evaluation(StateId s, const SpaceEvaluation& main, double epsilon,
                              SpaceEvaluation& out) const noexcept;
  /// Both spaces at s: returns the main space (cached) and fills `aggregation`.
  const SpaceEvaluation& evaluate_spaces(StateId s, double epsilon, SpaceEvaluation& aggregation) const noexcept;
  struct NeighbourRows {  // pointers to the statistics rows of phi(s)
    std::array<const ActionStats*, 64> inline_rows;
    std::vector<const ActionStats*> more;  // only for neighbourhoods larger than 64 (L > 4)
  };
  std::span<const ActionStats* const> neighbour_rows(StateId s, NeighbourRows& rows) const;

  FreeEnergyConfig config_;
  int num_actions_;
  bool fast_ = false;                       // the fast kernel evaluates both spaces (free_energy_fast.cpp)
  std::vector<StateId> neighbour_ids_;      // CSR of phi(s)
  std::vector<int> neighbour_offsets_;      // num_states + 1
  std::vector<double> model_changes_;       // MC(s)
  std::vector<unsigned char> last_choice_;  // m*(s) when last evaluated
  std::vector<int> evaluations_;            // how often m*(s) was evaluated
  // Per-state storage only for the states touched (evaluated or updated): a short run on a large
  // map visits few of them, and an untouched state's statistics are all zero (n = S1 = S2 = Q = 0),
  // so it needs no row. slot_[s] indexes the compact tables below (-1: untouched), in the order the
  // states were first touched. (Issue 10: dense tables cost about 600 bytes per state.)
  static constexpr std::array<ActionStats, max_actions> untouched_row_{};
  mutable std::vector<int> slot_;           // num_states
  mutable std::vector<ActionStats> stats_;  // per slot: num_actions entries
  // The main space at s depends only on the statistics of s and on epsilon. Its q, n and mu are
  // kept current (one action's width is recomputed per update); the rest is cached for the epsilon
  // it was computed with (NaN: stale, recomputed when s is next evaluated). Per slot.
  mutable std::vector<SpaceEvaluation> main_cache_;
  mutable std::vector<double> main_cache_epsilon_;
  // The histogram of MC for the end-of-episode post-processing, kept as the counts change so that
  // it costs O(what changed), not O(states): states_by_count_[c] lists the states with MC(s) = c
  // (c >= 1, in no order); count_position_[slot] is the state's index in its list.
  std::vector<std::vector<StateId>> states_by_count_;
  mutable std::vector<int> count_position_;  // per slot
  mutable SpaceEvaluation scratch_;          // the aggregation space of the last choose()
  Space current_ = Space::main;              // m* of the agent's current state
  bool synced_ = false;                      // Q mirrored from the learner since the last reset
};

}  // namespace subgoal
