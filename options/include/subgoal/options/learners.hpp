#pragma once
/// \file learners.hpp
/// Learners over primitive actions plus options: intra-option SARSA, intra-option Q-learning,
/// SMDP SARSA and SMDP Q-learning. Each satisfies `EpisodeLearner`, so `run_episode` drives it:
/// the learner tracks the option it is executing and returns primitive actions from `act`.
///
/// How the loop's contract is met. `run_episode` calls `act(s')` before `learn(t, a')`, and never
/// calls `act` at a terminal state. So `act(s')` draws the executing option's termination at s'
/// and, when it terminates, the behaviour policy's next option; it remembers the decision without
/// committing it. `learn(t, a')` then makes the updates, using t.reward (only known there) and the
/// remembered decision, and commits. SMDP learners accumulate the option's discounted reward
/// `R = sum_i gamma^i r_i` and its duration k internally across primitive steps.
///
/// The three endings:
/// - the option terminates at s' (beta_o(s') fired in `act(s')`): intra-option targets handle it
///   through beta; SMDP learners update Q(s0, o) toward `R + gamma^k V(s')` and start the next
///   option at s';
/// - the episode terminated (t.terminated; `act` was not called): every target is the reward
///   alone (`R` for SMDP), no bootstrap;
/// - the episode was truncated (t.truncated; `act(s')` was called): targets bootstrap as if the
///   episode went on; an SMDP option still running bootstraps on `Q(s', o)` (the option continues
///   from s', where it can start since beta_o(s') < 1 means s' is in I), one that terminated at s'
///   bootstraps like any termination.

#include <span>
#include <string_view>
#include <vector>

#include "subgoal/options/option.hpp"
#include "subgoal/options/option_policy.hpp"
#include "subgoal/sarsa.hpp"

namespace subgoal::options {

/// The learning rule of an `OptionLearner`.
enum class LearnerKind {
  /// Intra-option SARSA: after each primitive step (s, a, r, s'), every option o that can start
  /// in s and is consistent with a (pi_o(a|s) > 0) is updated toward
  /// `r + gamma [(1 - beta_o(s')) Q(s',o) + beta_o(s') Q(s',o_next)]`, o_next the option the
  /// behaviour policy picks at s' (when the executing option continues at s', a counterfactual
  /// pick is drawn for this target). Sutton, Precup & Singh 1999, section 5, with a SARSA backup.
  intra_option_sarsa,
  /// Intra-option Q-learning: as above with `max_{o' available at s'} Q(s',o')` in place of
  /// Q(s',o_next) (Sutton, Precup & Singh 1999, eq. 10 - 11).
  intra_option_q_learning,
  /// SMDP SARSA: when an option o started in s0 ends after k steps with accumulated reward R,
  /// `Q(s0,o) += lr (R + gamma^k Q(s',o') - Q(s0,o))`, o' the option picked at s'.
  smdp_sarsa,
  /// SMDP Q-learning (Bradtke & Duff 1995; Sutton, Precup & Singh 1999, eq. 8): as SMDP SARSA with
  /// `max_{o' available at s'} Q(s',o')`.
  smdp_q_learning,
};

/// The learner names: "intra-option-sarsa", "intra-option-q", "smdp-sarsa", "smdp-q".
std::span<const std::string_view> learner_names() noexcept;
std::string_view learner_name(LearnerKind kind) noexcept;
/// Throws ConfigError("learner", ...) listing the names when `name` is unknown.
LearnerKind parse_learner(std::string_view name);

/// How a learner uses its subgoal options (docs/options.md, "Usage modes").
enum class OptionUse {
  /// Options and primitives are choices alike, greedy and exploratory: Sutton, Precup & Singh's
  /// A + H condition, and the default.
  actions,
  /// Options only in exploration: the greedy choice is over the primitives alone, the exploratory
  /// (epsilon) choice over every available option, so an exploratory step can carry the agent to a
  /// subgoal while the learned policy stays a policy over primitives. Q-learning targets take the
  /// max over the primitives. Pair it with an intra-option learner, which updates the primitives
  /// from every step an option takes.
  exploration,
  /// Options only (Sutton, Precup & Singh's H condition): the primitives are available only in
  /// states where no subgoal option can start.
  options_only,
};
/// "actions", "exploration" or "options-only".
std::string_view option_use_name(OptionUse use) noexcept;
/// Throws ConfigError("option-use", ...) listing the names when `name` is unknown.
OptionUse parse_option_use(std::string_view name);

/// Settings of an `OptionLearner`.
struct OptionLearnerConfig {
  LearnerKind kind = LearnerKind::intra_option_sarsa;
  /// Discount gamma, exploration schedule (epsilon-greedy over the available options, per
  /// episode) and learning-rate schedule `lr(t)`, t = the learner's update count (one per
  /// `learn` call for intra-option learners, all updated options sharing the step's rate; one per
  /// option-level update for SMDP learners). With primitives only, every learner is exactly
  /// `subgoal::Sarsa` (SARSA kinds) or one-step Q-learning (Q kinds) with the same draws.
  SarsaConfig sarsa{};
  /// Keep learning the subgoal options' policies online from every transition
  /// (`OptionPolicyLearner`); false leaves them as given (planned or imported options).
  /// The first online update at a state replaces the option's policy there by the greedy policy
  /// of its pseudo-reward values, so pass the values the policies came from (the result of
  /// `learn_option_policies`) to the constructor; without them learning starts from 0.
  bool learn_option_policies = true;
  OptionPolicyConfig option_policy{};
  OptionUse use = OptionUse::actions;
  /// Interrupting options (Sutton, Precup & Singh 1999, section 6): at every state an executing
  /// subgoal option reaches without terminating, it is stopped when its value Q(s, o) is below the
  /// best greedy choice there, and the behaviour picks again. Only the behaviour changes; the
  /// targets still use the options' own beta. Needs step-level decisions (`act`/`learn`).
  bool interrupt = false;
  /// Throws ConfigError naming the parameter and its range.
  void validate() const;
};

/// A hierarchical learner over an option set; satisfies `EpisodeLearner`.
///
/// Behaviour: epsilon-greedy over the options available in the current state (`u = uniform()`;
/// if `u < epsilon` a uniformly random available option, `below4()` when exactly four are
/// available, `below(n)` otherwise; else the greedy set, exact ties, `G[below(|G|)]` when it has
/// several members), the same draws as `subgoal::epsilon_greedy` but with no cap on ties.
/// Q(s, o) starts at `initial_q` for every pair.
class OptionLearner {
 public:
  /// Throws ConfigError for a bad config.
  explicit OptionLearner(OptionSet options, OptionLearnerConfig config = {});
  /// As above, with the option-policy values to continue learning from (e.g. the result of
  /// `learn_option_policies` on a detection run's experience). Throws ConfigError when they do
  /// not fit `options` (OptionPolicyLearner::fits).
  OptionLearner(OptionSet options, OptionLearnerConfig config, OptionPolicyLearner option_values);

  /// Starts an episode in `start`: sets epsilon from the schedule; no option is executing.
  void begin_episode(StateId start);
  /// The primitive action to take in s. At the episode's first state, picks an option. Later
  /// (s = the previous step's s'), draws the executing option's termination at s, picks the next
  /// option if it terminated (and, for intra-option SARSA, always draws the behaviour pick o_next),
  /// then draws the action from the executing option's policy. Precondition: `learn` was called
  /// after the previous `act` (the order `run_episode` uses; checked by assertion).
  ActionId act(StateId s, Rng& rng);
  /// The updates for the step t (see `LearnerKind`), then the online option-policy update.
  /// `next_action` is the action `act(t.next_state)` returned (no_action when t.terminated).
  void learn(const Transition& t, ActionId next_action);
  /// Ends the episode: drops the executing option, advances the episode index.
  void end_episode();

  // The decision-level interface, for a loop that executes options itself (the Python
  // OptionsWrapper): the learner picks options, the caller runs them and hands back each option's
  // primitive steps. Per episode: begin_episode(s0); o = choose_option(s0); then repeatedly run o,
  // o' = choose_option(s') unless the episode terminated (the pick at s' comes before the
  // updates, as act(s') before learn in the primitive loop), learn_option(steps, ...); finally
  // end_episode(). With the caller drawing the option's actions and terminations from the same
  // generator in execute_option's order, SMDP SARSA, SMDP Q-learning and intra-option Q-learning
  // make exactly the draws and updates of run_episode with act/learn (no truncation inside an
  // option). Intra-option SARSA also needs a counterfactual pick at every step where the option
  // goes on; here it is drawn in learn_option, after the option ran, so its draws come in another
  // order (same distribution, other bits). docs/python.md, "The library's learners on the wrapper".

  /// How an executed option ended, for `learn_option`.
  enum class OptionEnd {
    ended,       ///< beta fired at the last s', or the caller stopped it (step limit); or a primitive
    terminated,  ///< the episode terminated at the last s'
    truncated,   ///< the episode was truncated at the last s' while the option was still running
  };
  /// The option to run from s: epsilon-greedy over the available options (the draws of act's
  /// pick). At an episode's first decision it starts the option; later it is the pick at the
  /// last option's s', committed by the following `learn_option`. Throws Error when the
  /// learner learns option policies online (the caller executes its own copy of the options:
  /// create it with learn_option_policies = false) or interrupts options (that decision is made at
  /// every step: drive the learner with act/learn).
  OptionId choose_option(StateId s, Rng& rng);
  /// The updates for the option that ran from the last decision: `steps` are its primitive steps
  /// in order (consecutive, starting where the option started, only the last one may be
  /// terminated or truncated), `next_option` the pick `choose_option` made at the last s'
  /// (no_option when the episode terminated). `rng` draws intra-option SARSA's counterfactual
  /// picks. Throws std::invalid_argument for steps that do not fit (naming the step).
  void learn_option(std::span<const Transition> steps, OptionEnd end, OptionId next_option, Rng& rng);

  /// Q(s, o).
  double q(StateId s, OptionId o) const noexcept { return q_[static_cast<std::size_t>(s * num_options_ + o)]; }
  /// Sets Q(s, o) (tests, warm starts).
  void set_q(StateId s, OptionId o, double value) noexcept {
    q_[static_cast<std::size_t>(s * num_options_ + o)] = value;
  }
  /// The option executing (the one that chose the last action), or `no_option`.
  OptionId current_option() const noexcept { return current_; }
  /// The option set, with the option policies as learned so far.
  const OptionSet& options() const noexcept { return options_; }
  /// Mutable access, for changing policies only: the learner caches which options are available
  /// where, so replacing an option (its initiation set) is not supported.
  OptionSet& options() noexcept { return options_; }
  const OptionLearnerConfig& config() const noexcept { return config_; }
  int episode() const noexcept { return episode_; }
  long long updates() const noexcept { return updates_; }
  double epsilon() const noexcept { return epsilon_; }
  /// How often each option was started (picked by the behaviour policy) since construction.
  const std::vector<long long>& option_starts() const noexcept { return starts_; }
  /// A read-only view of Q over the option space (num_actions = number of options), for
  /// observers that take a `QTableView`.
  QTableView view() const noexcept { return {q_.data(), options_.num_states(), num_options_, epsilon_}; }
  /// The options available in s, ascending.
  std::span<const OptionId> available(StateId s) const noexcept;
  /// Back to the freshly constructed state (Q, counters; option policies are not restored).
  void reset();

 private:
  OptionId choose(StateId s, Rng& rng);
  /// The options the greedy choice ranges over in s: the available ones, or only the available
  /// primitives (OptionUse::exploration).
  std::span<const OptionId> greedy_candidates(StateId s) const noexcept;
  /// max over greedy_candidates(s) of Q(s, o): the value of choosing afresh in s.
  double max_available(StateId s) const noexcept;
  void update(StateId s, OptionId o, double target) noexcept;

  OptionSet options_;
  OptionLearnerConfig config_;
  int num_options_;
  std::vector<double> q_;
  std::vector<OptionId> available_ids_;  // CSR: options available per state
  std::vector<int> available_offsets_;   // num_states + 1
  std::vector<int> primitive_counts_;    // per state: the available primitives (they come first)
  OptionPolicyLearner policy_learner_;
  std::vector<long long> starts_;
  std::vector<OptionId> greedy_;
  std::vector<std::pair<OptionId, double>> targets_;
  int episode_ = 0;
  long long updates_ = 0;
  double epsilon_ = 0.0;

  // The executing option and, for SMDP learners, its accumulators.
  OptionId current_ = no_option;
  StateId start_state_ = 0;
  double accumulated_ = 0.0;  // R = sum_i gamma^i r_i
  double weight_ = 1.0;       // gamma^k
  int duration_ = 0;          // k
  // The decision `act(s')` made, committed by `learn`.
  bool first_act_ = true;
  bool pending_ = false;
  OptionId next_option_ = no_option;
  bool next_is_new_ = false;
  OptionId behaviour_pick_ = no_option;
  StateId decision_state_ = -1;  // where the option being run by the caller started
};

}  // namespace subgoal::options
