#pragma once
/// \file free_energy.hpp
/// The free-energy subgoal detector of the paper (Mesbah et al.), exactly as
/// docs/specification.md "The free-energy detector" states it.

#include <array>
#include <vector>

#include "subgoal/free_energy_types.hpp"
#include "subgoal/source.hpp"

namespace subgoal {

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
