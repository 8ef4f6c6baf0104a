#include "subgoal/options/learners.hpp"

#include <algorithm>
#include <array>
#include <cassert>
#include <stdexcept>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "subgoal/error.hpp"

namespace subgoal::options {
namespace {

constexpr std::array<std::string_view, 4> names = {"intra-option-sarsa", "intra-option-q", "smdp-sarsa", "smdp-q"};

bool is_intra(LearnerKind kind) noexcept {
  return kind == LearnerKind::intra_option_sarsa || kind == LearnerKind::intra_option_q_learning;
}
bool is_sarsa(LearnerKind kind) noexcept {
  return kind == LearnerKind::intra_option_sarsa || kind == LearnerKind::smdp_sarsa;
}

}  // namespace

std::span<const std::string_view> learner_names() noexcept { return names; }

std::string_view learner_name(LearnerKind kind) noexcept { return names[static_cast<std::size_t>(kind)]; }

LearnerKind parse_learner(std::string_view name) {
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return static_cast<LearnerKind>(i);
  throw ConfigError("learner", fmt::format("unknown learner '{}' (allowed: {})", name, fmt::join(names, ", ")));
}

namespace {
constexpr std::array<std::string_view, 3> use_names = {"actions", "exploration", "options-only"};
}

std::string_view option_use_name(OptionUse use) noexcept { return use_names[static_cast<std::size_t>(use)]; }

OptionUse parse_option_use(std::string_view name) {
  for (std::size_t i = 0; i < use_names.size(); ++i)
    if (use_names[i] == name) return static_cast<OptionUse>(i);
  throw ConfigError("option-use", fmt::format("unknown use '{}' (allowed: {})", name, fmt::join(use_names, ", ")));
}

void OptionLearnerConfig::validate() const {
  sarsa.validate();
  option_policy.validate();
}

OptionLearner::OptionLearner(OptionSet options, OptionLearnerConfig config)
    : OptionLearner(options, config, OptionPolicyLearner(options, config.option_policy)) {}

OptionLearner::OptionLearner(OptionSet options, OptionLearnerConfig config, OptionPolicyLearner option_values)
    : options_(std::move(options)),
      config_(config),
      num_options_(options_.size()),
      policy_learner_(std::move(option_values)) {
  config_.validate();
  if (!policy_learner_.fits(options_))
    throw ConfigError("option-values", "the option-policy values were learned for another option set");
  const int n = options_.num_states();
  available_offsets_.assign(static_cast<std::size_t>(n + 1), 0);
  primitive_counts_.assign(static_cast<std::size_t>(n), 0);
  std::vector<OptionId> here;
  const int na = options_.num_actions();
  for (StateId s = 0; s < n; ++s) {
    options_.available(s, here);
    // H: where a subgoal option can start, the primitives are not offered.
    const bool drop_primitives = config_.use == OptionUse::options_only && here.back() >= na;
    if (drop_primitives) here.erase(here.begin(), here.begin() + na);
    primitive_counts_[static_cast<std::size_t>(s)] = drop_primitives ? 0 : na;
    available_ids_.insert(available_ids_.end(), here.begin(), here.end());
    available_offsets_[static_cast<std::size_t>(s + 1)] = static_cast<int>(available_ids_.size());
  }
  greedy_.reserve(static_cast<std::size_t>(num_options_));
  targets_.reserve(static_cast<std::size_t>(num_options_));
  reset();
}

void OptionLearner::reset() {
  q_.assign(static_cast<std::size_t>(options_.num_states() * num_options_), config_.sarsa.initial_q);
  starts_.assign(static_cast<std::size_t>(num_options_), 0);
  episode_ = 0;
  updates_ = 0;
  epsilon_ = config_.sarsa.schedule.epsilon(0);
  current_ = no_option;
  first_act_ = true;
  pending_ = false;
}

std::span<const OptionId> OptionLearner::available(StateId s) const noexcept {
  const int begin = available_offsets_[static_cast<std::size_t>(s)];
  const int end = available_offsets_[static_cast<std::size_t>(s + 1)];
  return {available_ids_.data() + begin, static_cast<std::size_t>(end - begin)};
}

void OptionLearner::begin_episode(StateId /*start*/) {
  epsilon_ = config_.sarsa.schedule.epsilon(episode_);
  current_ = no_option;
  first_act_ = true;
  pending_ = false;
  accumulated_ = 0.0;
  weight_ = 1.0;
  duration_ = 0;
}

OptionId OptionLearner::choose(StateId s, Rng& rng) {
  // Epsilon-greedy over the available options with the reference draws of epsilon_greedy
  // (subgoal::epsilon_greedy caps its greedy set at 16 entries; option sets can be larger).
  const std::span<const OptionId> ids = available(s);
  const int count = static_cast<int>(ids.size());
  OptionId chosen;
  if (rng.uniform() < epsilon_) {
    chosen = ids[static_cast<std::size_t>(count == 4 ? rng.below4() : rng.below(count))];
  } else {
    // The greedy set: exact ties, in option order.
    greedy_.clear();
    const std::span<const OptionId> candidates = greedy_candidates(s);
    const double best = max_available(s);
    for (OptionId o : candidates)
      if (q(s, o) == best) greedy_.push_back(o);
    chosen = greedy_.size() == 1 ? greedy_[0]
                                 : greedy_[static_cast<std::size_t>(rng.below(static_cast<int>(greedy_.size())))];
  }
  return chosen;
}

std::span<const OptionId> OptionLearner::greedy_candidates(StateId s) const noexcept {
  const std::span<const OptionId> ids = available(s);
  if (config_.use != OptionUse::exploration) return ids;
  return ids.first(static_cast<std::size_t>(primitive_counts_[static_cast<std::size_t>(s)]));
}

double OptionLearner::max_available(StateId s) const noexcept {
  const std::span<const OptionId> ids = greedy_candidates(s);
  double best = q(s, ids[0]);
  for (OptionId o : ids) best = std::max(best, q(s, o));
  return best;
}

void OptionLearner::update(StateId s, OptionId o, double target) noexcept {
  double& value = q_[static_cast<std::size_t>(s * num_options_ + o)];
  value += config_.sarsa.schedule.learning_rate(updates_) * (target - value);
}

ActionId OptionLearner::act(StateId s, Rng& rng) {
  assert(s >= 0 && s < options_.num_states());
  if (first_act_) {
    // The episode's first state: pick an option and start it here.
    first_act_ = false;
    current_ = choose(s, rng);
    ++starts_[static_cast<std::size_t>(current_)];
    start_state_ = s;
    accumulated_ = 0.0;
    weight_ = 1.0;
    duration_ = 0;
    behaviour_pick_ = current_;
    return options_[current_].act(s, rng);
  }
  assert(!pending_ && "act() called twice without learn()");
  // s is the s' of the step just taken by the executing option. Draw order: termination of the
  // executing option, the behaviour's pick (when needed), the executing option's action.
  bool ends = options_[current_].terminates(s, rng);
  // Interruption (1999, section 6): stop a subgoal option whose value is below choosing afresh.
  if (!ends && config_.interrupt && current_ >= options_.num_actions() && q(s, current_) < max_available(s))
    ends = true;
  const bool need_pick = ends || config_.kind == LearnerKind::intra_option_sarsa;
  behaviour_pick_ = need_pick ? choose(s, rng) : no_option;
  next_is_new_ = ends;
  next_option_ = ends ? behaviour_pick_ : current_;
  pending_ = true;
  return options_[next_option_].act(s, rng);
}

void OptionLearner::learn(const Transition& t, ActionId /*next_action*/) {
  assert(current_ != no_option);
  assert(t.terminated || pending_);
  const double gamma = config_.sarsa.discount;
  const LearnerKind kind = config_.kind;
  const StateId s = t.state;
  const StateId next = t.next_state;

  if (is_intra(kind)) {
    // Every option that could have been executing in s and would have taken t.action learns
    // from this step (Sutton, Precup & Singh 1999, section 5). Targets use the values before
    // any of this step's updates (s' may equal s after a wall bump).
    targets_.clear();
    double continuation = 0.0;  // the value of choosing afresh at s': Q(s', o_next) or max
    if (!t.terminated) continuation = is_sarsa(kind) ? q(next, behaviour_pick_) : max_available(next);
    for (OptionId o : available(s)) {
      const Option& option = options_[o];
      if (!option.consistent(s, t.action)) continue;
      double target = t.reward;
      if (!t.terminated) {
        // beta_o(s') weighs "o goes on from s'" against "o ends and the behaviour picks again".
        const double beta = option.termination(next);
        const double going_on = beta < 1.0 ? (1.0 - beta) * q(next, o) : 0.0;
        target += gamma * (going_on + beta * continuation);
      }
      targets_.emplace_back(o, target);
    }
    for (const auto& [o, target] : targets_) update(s, o, target);
    ++updates_;
  } else {
    // SMDP: accumulate R = sum_i gamma^i r_i and gamma^k across the option's primitive steps.
    accumulated_ += weight_ * t.reward;
    weight_ *= gamma;
    ++duration_;
    if (t.terminated) {
      update(start_state_, current_, accumulated_);  // no bootstrap
      ++updates_;
    } else if (next_is_new_) {
      // The option ended at s': bootstrap on the option picked there (SARSA) or the best (Q).
      const double value = is_sarsa(kind) ? q(next, next_option_) : max_available(next);
      update(start_state_, current_, accumulated_ + weight_ * value);
      ++updates_;
    } else if (t.truncated) {
      // Time limit while the option runs: it would go on from s' (which lies in its initiation
      // set, since beta(s') < 1 there), so bootstrap on Q(s', o).
      update(start_state_, current_, accumulated_ + weight_ * q(next, current_));
      ++updates_;
    }
  }

  if (config_.learn_option_policies && options_.num_extended() > 0) policy_learner_.learn(t, options_);

  // Commit the decision act(s') made.
  if (!t.terminated) {
    if (next_is_new_) {
      current_ = next_option_;
      ++starts_[static_cast<std::size_t>(current_)];
      start_state_ = next;
      accumulated_ = 0.0;
      weight_ = 1.0;
      duration_ = 0;
    }
  }
  pending_ = false;
}

OptionId OptionLearner::choose_option(StateId s, Rng& rng) {
  if (config_.learn_option_policies && options_.num_extended() > 0)
    throw Error(
        "choose_option: this learner learns option policies online, but the caller executes its own copy of the "
        "options; create it with learn_option_policies = false");
  if (config_.interrupt)
    throw Error(
        "choose_option: this learner interrupts options, a decision made at every step; drive it with "
        "act/learn (run_episode) instead");
  if (s < 0 || s >= options_.num_states())
    throw std::out_of_range(fmt::format("state {} outside [0, {})", s, options_.num_states()));
  if (!first_act_) return choose(s, rng);  // the pick at s'; learn_option commits it
  first_act_ = false;
  current_ = choose(s, rng);
  ++starts_[static_cast<std::size_t>(current_)];
  start_state_ = decision_state_ = s;
  accumulated_ = 0.0;
  weight_ = 1.0;
  duration_ = 0;
  return current_;
}

void OptionLearner::learn_option(std::span<const Transition> steps, OptionEnd end, OptionId next_option, Rng& rng) {
  if (current_ == no_option || first_act_) throw Error("learn_option: no option was chosen");
  if (steps.empty()) throw std::invalid_argument("learn_option: an option runs at least one step");
  const int n = options_.num_states();
  for (std::size_t i = 0; i < steps.size(); ++i) {
    const Transition& t = steps[i];
    const bool last = i + 1 == steps.size();
    if (t.state < 0 || t.state >= n || t.next_state < 0 || t.next_state >= n)
      throw std::invalid_argument(fmt::format("learn_option: step {}: a state is outside [0, {})", i, n));
    if (t.action < 0 || t.action >= options_.num_actions())
      throw std::invalid_argument(
          fmt::format("learn_option: step {}: action {} outside [0, {})", i, t.action, options_.num_actions()));
    const StateId expected = i == 0 ? decision_state_ : steps[i - 1].next_state;
    if (t.state != expected)
      throw std::invalid_argument(
          fmt::format("learn_option: step {} starts in {}, the option was in {}", i, t.state, expected));
    if (!last && (t.terminated || t.truncated))
      throw std::invalid_argument(fmt::format("learn_option: step {} ends the episode but is not the last", i));
  }
  const Transition& final_step = steps.back();
  if (final_step.terminated != (end == OptionEnd::terminated))
    throw std::invalid_argument("learn_option: the last step's terminated flag and the option's end disagree");
  if (end != OptionEnd::terminated) {
    const auto ids = available(final_step.next_state);
    if (std::find(ids.begin(), ids.end(), next_option) == ids.end())
      throw std::invalid_argument(
          fmt::format("learn_option: next option {} cannot start in state {}", next_option, final_step.next_state));
  }
  for (std::size_t i = 0; i < steps.size(); ++i) {
    const Transition& t = steps[i];
    if (t.terminated) {  // learn() needs no decision at a terminal s'
      pending_ = false;
      learn(t, no_action);
      break;
    }
    const bool last = i + 1 == steps.size();
    // The decision act(s') would have made: the option goes on (not last, or truncated while
    // running) or ends with the caller's pick.
    next_is_new_ = last && end == OptionEnd::ended;
    if (next_is_new_)
      behaviour_pick_ = next_option;
    else if (config_.kind == LearnerKind::intra_option_sarsa)
      behaviour_pick_ = last ? next_option : choose(t.next_state, rng);  // counterfactual pick
    else
      behaviour_pick_ = no_option;
    next_option_ = next_is_new_ ? next_option : current_;
    pending_ = true;
    learn(t, no_action);
  }
  decision_state_ = final_step.next_state;
}

void OptionLearner::end_episode() {
  ++episode_;
  current_ = no_option;
  first_act_ = true;
  pending_ = false;
}

}  // namespace subgoal::options
