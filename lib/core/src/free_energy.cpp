#include "subgoal/free_energy.hpp"

#include <algorithm>
#include <bit>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <limits>
#include <type_traits>

#include <fmt/format.h>

#include "subgoal/error.hpp"
#include "subgoal/free_energy_fast.hpp"
#include "subgoal/state_graph.hpp"
#include "subgoal/thompson.hpp"

namespace subgoal {

namespace {

/// Memoises F(x) for recurring arguments: a 64-slot direct-mapped table keyed on the bits of x.
/// Once values settle most states have a single contender for pi_TS (see thompson.cpp), so pi_TS,
/// its logarithm and the exponents of pi* take a handful of values over and over. A hit returns
/// the value F(x) computed before, so no result depends on what the table holds. (Constant-
/// initialised, so a thread_local instance needs no guard; F(NaN) must be NaN, as for ln and exp.)
template <double (*F)(double)>
class Memo {
 public:
  double operator()(double x) noexcept {
    const auto bits = std::bit_cast<std::uint64_t>(x);
    const std::size_t slot = (bits * 0x9e3779b97f4a7c15ULL) >> 58;  // Fibonacci hashing, 6 bits
    if (keys_[slot] != bits) {
      keys_[slot] = bits;
      values_[slot] = F(x);
    }
    return values_[slot];
  }

 private:
  static constexpr std::uint64_t empty_key = ~std::uint64_t{0};  // a NaN; its value NaN is F(NaN)
  static constexpr auto filled(auto value) {
    std::array<decltype(value), 64> a{};
    a.fill(value);
    return a;
  }
  std::array<std::uint64_t, 64> keys_ = filled(empty_key);
  std::array<double, 64> values_ = filled(std::numeric_limits<double>::quiet_NaN());
};

double natural_log(double x) noexcept { return std::log(x); }
double natural_exp(double x) noexcept { return std::exp(x); }
thread_local Memo<natural_log> memo_log;  // per thread: sweeps evaluate runs in parallel
thread_local Memo<natural_exp> memo_exp;

/// pi_B's few values for one (epsilon, n) and their logarithms: pi_B(a) is eps/n, or
/// eps/n + (1 - eps)/g for the g greedy actions. Epsilon changes at most once per episode, so the
/// constants are kept per thread for the last (epsilon, n).
struct BehaviourConstants {
  double epsilon = std::numeric_limits<double>::quiet_NaN();
  int n = 0;
  double base = 0.0;                             // eps / n
  std::array<double, max_actions + 1> greedy{};  // [g]: eps / n + (1 - eps) / g
  std::array<double, max_actions + 1> log{};     // [0]: ln(eps / n); [g]: ln greedy[g]
};

const BehaviourConstants& behaviour_constants(double epsilon, int n) noexcept {
  thread_local BehaviourConstants c;
  if (!(c.epsilon == epsilon) || c.n != n) {
    c.epsilon = epsilon;
    c.n = n;
    c.base = epsilon / n;
    c.log[0] = std::log(c.base);
    for (int g = 1; g <= n; ++g) {
      c.greedy[g] = c.base + (1.0 - epsilon) / g;  // ties among the maxima share the greedy mass
      c.log[g] = std::log(c.greedy[g]);
    }
  }
  return c;
}

/// ln(3 / nu) of eq. 12, the same for every evaluation of a run: kept per thread for the last nu.
double interval_log_term(double nu) noexcept {
  thread_local double last_nu = std::numeric_limits<double>::quiet_NaN(), log_term = 0.0;
  if (!(last_nu == nu)) {
    last_nu = nu;
    log_term = std::log(3.0 / nu);
  }
  return log_term;
}

/// The kernels below take the number of actions as N (N = 0: the count given at run time), so
/// that for the grid worlds' four actions the loops unroll.
template <int N>
int action_count(int runtime) noexcept {
  return N > 0 ? N : runtime;
}

/// Calls f(std::integral_constant<int, 4>{}) for four actions, f(std::integral_constant<int, 0>{})
/// (the run-time count) otherwise.
template <class F>
void with_action_count(int num_actions, F&& f) {
  if (num_actions == 4) return f(std::integral_constant<int, 4>{});  // the grid worlds
  f(std::integral_constant<int, 0>{});
}

/// The largest Q and how many actions attain it (they share pi_B's greedy mass).
struct Greedy {
  double best;
  int count;
};
Greedy greedy_of(const double* q, int n) noexcept {
  Greedy g{q[0], 0};
  for (int a = 1; a < n; ++a) g.best = std::max(g.best, q[a]);
  for (int a = 0; a < n; ++a) g.count += q[a] == g.best;
  return g;
}

/// evaluate_free_energy for N actions.
template <int N>
void free_energy_n(const SpaceEvaluation* main, double epsilon, const FreeEnergyConfig& config,
                   SpaceEvaluation& out) noexcept {
  const int n = action_count<N>(out.num_actions);
  const BehaviourConstants& behaviour = behaviour_constants(epsilon, n);
  const Greedy greedy = greedy_of(out.q.data(), n);
  const SpaceEvaluation& ref = main ? *main : out;  // pi_TS(.|s, Main)
  const double inv_alpha = 1.0 / config.alpha, inv_beta = 1.0 / config.beta;
  // eq. 7 in log space, shifted by the largest log-weight so that large alpha cannot underflow:
  // ln w_a = ln pi_B(a) + alpha U^(a), pi* = exp(ln w - max) / sum.
  std::array<double, max_actions> log_w, alpha_hat;  // entries [0, n) are written before use
  double top = -std::numeric_limits<double>::infinity();
  for (int a = 0; a < n; ++a) {
    const int kind = out.q[a] == greedy.best ? greedy.count : 0;  // pi_B's value: greedy or not
    out.pi_b[a] = kind > 0 ? behaviour.greedy[kind] : behaviour.base;
    if (out.pi_b[a] == 0.0) {  // epsilon = 0 and not greedy: pi* = 0
      log_w[a] = -std::numeric_limits<double>::infinity();
      continue;
    }
    const double u = out.log_pi_ts[a];                         // eq. 3
    const double hat = u - inv_beta * (u - ref.log_pi_ts[a]);  // eq. 8
    alpha_hat[a] = config.alpha * hat;
    log_w[a] = behaviour.log[kind] + alpha_hat[a];
    top = std::max(top, log_w[a]);
  }
  double z = 0.0;
  for (int a = 0; a < n; ++a) {
    out.pi_star[a] = memo_exp(log_w[a] - top);
    z += out.pi_star[a];
  }
  const double log_z = memo_log(z) + top;  // ln of the unshifted normaliser
  double f = 0.0;
  for (int a = 0; a < n; ++a) {
    out.pi_star[a] /= z;
    const double p = out.pi_star[a];
    if (p == 0.0) continue;  // 0 log 0 = 0
    // eq. 6 at pi*, with ln pi* = ln w - ln z in closed form.
    const double log_p = log_w[a] - log_z;            // ln pi*
    const double log_ratio_b = alpha_hat[a] - log_z;  // ln(pi* / pi_B)
    f += p * (inv_alpha * log_ratio_b + inv_beta * (log_p - ref.log_pi_ts[a]) - out.log_pi_ts[a]);
  }
  out.free_energy = f;
}

/// eqs. 12-13 for action a: copies Q and n and computes the interval half-width mu.
void write_width(const ActionStats& stats, double log_term, int a, SpaceEvaluation& out) noexcept {
  out.q[a] = stats.q;
  out.n[a] = stats.n;
  out.mu[a] = interval_half_width_from_log(stats.n, stats.s1, stats.s2, log_term);
}

/// What follows the widths in a space's evaluation (eq. 10, eq. 3, then free_energy_n), for N
/// actions; reads `out.num_actions`, `out.q` and `out.mu`.
template <int N>
void space_policy_n(const SpaceEvaluation* main, double epsilon, const FreeEnergyConfig& config,
                    SpaceEvaluation& out) noexcept {
  const int n = action_count<N>(out.num_actions);
  std::array<double, max_actions> lo, hi;  // entries [0, n) are written before use
  for (int a = 0; a < n; ++a) {
    lo[a] = out.q[a] - out.mu[a];
    hi[a] = out.q[a] + out.mu[a];
  }
  thompson_exact({lo.data(), static_cast<std::size_t>(n)}, {hi.data(), static_cast<std::size_t>(n)},
                 {out.pi_ts.data(), static_cast<std::size_t>(n)});        // eq. 10
  for (int a = 0; a < n; ++a) out.log_pi_ts[a] = memo_log(out.pi_ts[a]);  // eq. 3
  free_energy_n<N>(main, epsilon, config, out);
}

void space_policy(const SpaceEvaluation* main, double epsilon, const FreeEnergyConfig& config,
                  SpaceEvaluation& out) noexcept {
  with_action_count(out.num_actions, [&](auto n) { space_policy_n<n()>(main, epsilon, config, out); });
}

}  // namespace

void FreeEnergyConfig::validate() const { check_params(*this); }

FreeEnergyConfig FreeEnergyConfig::from_params(const ParamMap& params) {
  return read_params(FreeEnergyConfig{}, params, "free-energy");
}

void epsilon_greedy_probabilities(std::span<const double> q, double epsilon, std::span<double> out) noexcept {
  const int n = static_cast<int>(q.size());
  const Greedy greedy = greedy_of(q.data(), n);
  const BehaviourConstants& behaviour = behaviour_constants(epsilon, n);
  for (int a = 0; a < n; ++a) out[a] = q[a] == greedy.best ? behaviour.greedy[greedy.count] : behaviour.base;
}

void evaluate_free_energy(const SpaceEvaluation* main, double epsilon, const FreeEnergyConfig& config,
                          SpaceEvaluation& out) noexcept {
  with_action_count(out.num_actions, [&](auto n) { free_energy_n<n()>(main, epsilon, config, out); });
}

void evaluate_space(std::span<const ActionStats> stats, const SpaceEvaluation* main, double epsilon,
                    const FreeEnergyConfig& config, SpaceEvaluation& out) noexcept {
  const int n = static_cast<int>(stats.size());
  assert(n >= 1 && n <= max_actions);
  out.num_actions = n;
  const double log_term = interval_log_term(config.nu);
  for (int a = 0; a < n; ++a) write_width(stats[a], log_term, a, out);  // eqs. 12-13
  space_policy(main, epsilon, config, out);
}

namespace {

/// eq. 28 for a fixed number of actions N (N = 0: `num_actions` at run time), so that the loops
/// unroll and the sums stay in registers.
template <int N>
void aggregate_rows(std::span<const ActionStats* const> neighbours, int num_actions, ActionStats* out) noexcept {
  const int count = action_count<N>(num_actions);
  std::array<double, max_actions> n{}, s1{}, s2{}, nq{}, q_sum{};
  for (const ActionStats* row : neighbours) {
    for (int a = 0; a < count; ++a) {
      n[a] += row[a].n;
      s1[a] += row[a].s1;
      s2[a] += row[a].s2;
      nq[a] += row[a].n * row[a].q;
      q_sum[a] += row[a].q;
    }
  }
  for (int a = 0; a < count; ++a)
    out[a] = {n[a], s1[a], s2[a], n[a] > 0.0 ? nq[a] / n[a] : q_sum[a] / static_cast<double>(neighbours.size())};
}

}  // namespace

void aggregate_stats(std::span<const ActionStats* const> neighbours, int num_actions,
                     std::span<ActionStats> out) noexcept {
  // eq. 28: sums of n, S1, S2 over phi(s) and the n-weighted mean of Q (the plain mean of the
  // neighbours' Q where no updates were made), in one pass over the neighbours.
  with_action_count(num_actions, [&](auto n) { aggregate_rows<n()>(neighbours, num_actions, out.data()); });
}

namespace {
/// The most entries the aggregation neighbourhoods of a map may hold (2^28 state ids, 1 GiB):
/// beyond it a large L would take minutes to hours and gigabytes before the first episode.
constexpr double max_aggregation_entries = 268435456.0;

/// Refuses, before anything is built, an L whose neighbourhoods could exceed the limit: each of
/// the map's states has at most min(states, lattice points of the open disc of radius L) of them.
void check_aggregation_size(int num_states, int reach, double radius) {
  const double l2 = radius * radius;
  double disc = 0;  // lattice points (dr, dc) with dr^2 + dc^2 < L^2, counted row by row
  for (int dr = -reach; dr <= reach && disc < num_states; ++dr) {
    const double rest = l2 - static_cast<double>(dr) * dr;
    if (rest <= 0) continue;
    const double half = std::ceil(std::sqrt(rest)) - 1;  // |dc| <= half with dc^2 < rest
    disc += 2 * half + 1 + (half * half + 2 * half + 1 < rest ? 2 : 0);
  }
  const double per_state = std::min(disc, static_cast<double>(num_states));
  const double total = per_state * num_states;
  if (total > max_aggregation_entries)
    throw ConfigError("L",
                      fmt::format("{} gives each of the map's {} states up to {:.0f} aggregation neighbours ({:.3g} "
                                  "in all), more than the {:.3g} the aggregation space may hold; choose a smaller L",
                                  radius, num_states, per_state, total, max_aggregation_entries));
}
}  // namespace

FreeEnergySource::FreeEnergySource(const SourceContext& context, FreeEnergyConfig config)
    : SubgoalSource(context, config.postprocess), config_(config), num_actions_(context.num_actions) {
  config_.validate();
  if (num_actions_ < 1 || num_actions_ > max_actions)
    throw ConfigError("num-actions", fmt::format("{} is outside [1, {}]", num_actions_, max_actions));
  // The fast kernel puts four actions in four AVX2 lanes; elsewhere `fast` runs the exact kernel.
  fast_ = config_.kernel == FreeEnergyKernel::fast && num_actions_ == 4 && fast_kernel_available();
  if (!has_map()) {
    // No coordinates: phi(s) = the states at hop distance < L in the state graph (docs/python.md).
    Neighbourhoods phi = hop_neighbourhoods(*context.graph, hops_below(config_.aggregation_radius));
    neighbour_offsets_ = std::move(phi.offsets);
    neighbour_ids_ = std::move(phi.ids);
    do_reset();
    return;
  }
  const GridMap& m = map();
  // phi(s): the free cells at Euclidean distance < L, walls ignored (the paper's aggregation space).
  const double l2 = config_.aggregation_radius * config_.aggregation_radius;
  const int reach = static_cast<int>(std::ceil(config_.aggregation_radius));
  check_aggregation_size(m.num_states(), reach, config_.aggregation_radius);
  neighbour_offsets_.push_back(0);
  for (StateId s = 0; s < m.num_states(); ++s) {
    const Cell c = m.cell(s);
    for (int dr = -reach; dr <= reach; ++dr)
      for (int dc = -reach; dc <= reach; ++dc) {
        if (static_cast<double>(dr * dr + dc * dc) >= l2) continue;
        if (auto id = m.state_at({c.row + dr, c.col + dc})) neighbour_ids_.push_back(*id);
      }
    std::sort(neighbour_ids_.begin() + neighbour_offsets_.back(), neighbour_ids_.end());
    neighbour_offsets_.push_back(static_cast<int>(neighbour_ids_.size()));
  }
  do_reset();
}

std::span<const StateId> FreeEnergySource::neighbourhood(StateId s) const noexcept {
  return {neighbour_ids_.data() + neighbour_offsets_[s],
          static_cast<std::size_t>(neighbour_offsets_[s + 1] - neighbour_offsets_[s])};
}

void FreeEnergySource::do_reset() {
  model_changes_.assign(static_cast<std::size_t>(num_states()), 0.0);
  last_choice_.assign(static_cast<std::size_t>(num_states()), static_cast<unsigned char>(Space::main));
  evaluations_.assign(static_cast<std::size_t>(num_states()), 0);
  slot_.assign(static_cast<std::size_t>(num_states()), -1);
  // Released, not just cleared: a reset source holds no per-touched-state memory.
  stats_ = std::vector<ActionStats>();
  main_cache_ = std::vector<SpaceEvaluation>();
  main_cache_epsilon_ = std::vector<double>();
  states_by_count_ = std::vector<std::vector<StateId>>();
  count_position_ = std::vector<int>();
  current_ = Space::main;
  synced_ = false;
}

std::size_t FreeEnergySource::memory_bytes() const noexcept {
  const auto bytes = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
  std::size_t by_count = bytes(states_by_count_);
  for (const auto& states : states_by_count_) by_count += bytes(states);
  return sizeof(*this) + bytes(neighbour_ids_) + bytes(neighbour_offsets_) + bytes(model_changes_) +
         bytes(last_choice_) + bytes(evaluations_) + bytes(slot_) + bytes(stats_) + bytes(main_cache_) +
         bytes(main_cache_epsilon_) + bytes(count_position_) + by_count;
}

int FreeEnergySource::touch(StateId s) const {
  int& slot = slot_[static_cast<std::size_t>(s)];
  if (slot < 0) {  // first touch: zero statistics, as every state has after a reset
    slot = static_cast<int>(main_cache_.size());
    stats_.resize(stats_.size() + static_cast<std::size_t>(num_actions_));
    main_cache_.emplace_back();
    main_cache_epsilon_.push_back(std::numeric_limits<double>::quiet_NaN());
    count_position_.push_back(-1);
    refresh_main_widths(slot);
  }
  return slot;
}

void FreeEnergySource::refresh_main_widths(int slot) const noexcept {
  // The widths of every action from the current statistics (eqs. 12-13): the same values the
  // per-update refresh in do_observe keeps, so a cache created late equals one kept all along.
  const double log_term = interval_log_term(config_.nu);
  SpaceEvaluation& cached = main_cache_[static_cast<std::size_t>(slot)];
  cached.num_actions = num_actions_;
  const ActionStats* row = &stats_[static_cast<std::size_t>(slot * num_actions_)];
  for (int a = 0; a < num_actions_; ++a) write_width(row[a], log_term, a, cached);
  main_cache_epsilon_[static_cast<std::size_t>(slot)] = std::numeric_limits<double>::quiet_NaN();
}

const SpaceEvaluation& FreeEnergySource::main_evaluation(StateId s, double epsilon) const noexcept {
  const int slot = touch(s);
  SpaceEvaluation& cached = main_cache_[static_cast<std::size_t>(slot)];
  double& cached_epsilon = main_cache_epsilon_[static_cast<std::size_t>(slot)];
  if (!(cached_epsilon == epsilon)) {  // NaN marks a stale policy part; the widths are current
    if (fast_)
      detail::space_policy_fast(nullptr, epsilon, config_, cached);
    else
      space_policy(nullptr, epsilon, config_, cached);
    cached_epsilon = epsilon;
  }
  return cached;
}

void FreeEnergySource::aggregation_evaluation(StateId s, const SpaceEvaluation& main, double epsilon,
                                              SpaceEvaluation& out) const noexcept {
  if (fast_) {
    NeighbourRows storage;
    return detail::aggregation_space_fast(neighbour_rows(s, storage), main, epsilon, config_, out);
  }
  const auto phi = neighbourhood(s);
  std::array<const ActionStats*, 64> rows;
  std::vector<const ActionStats*> many;  // only for neighbourhoods larger than 64 (L > 4)
  const ActionStats** begin = rows.data();
  if (phi.size() > rows.size()) {
    many.resize(phi.size());
    begin = many.data();
  }
  for (std::size_t k = 0; k < phi.size(); ++k) begin[k] = stats_row(phi[k]);
  std::array<ActionStats, max_actions> agg;
  aggregate_stats({begin, phi.size()}, num_actions_, {agg.data(), static_cast<std::size_t>(num_actions_)});
  evaluate_space({agg.data(), static_cast<std::size_t>(num_actions_)}, &main, epsilon, config_, out);
}

std::span<const ActionStats* const> FreeEnergySource::neighbour_rows(StateId s, NeighbourRows& rows) const {
  const auto phi = neighbourhood(s);
  const ActionStats** begin = rows.inline_rows.data();
  if (phi.size() > rows.inline_rows.size()) {
    rows.more.resize(phi.size());
    begin = rows.more.data();
  }
  for (std::size_t k = 0; k < phi.size(); ++k) begin[k] = stats_row(phi[k]);
  return {begin, phi.size()};
}

const SpaceEvaluation& FreeEnergySource::evaluate_spaces(StateId s, double epsilon,
                                                         SpaceEvaluation& aggregation) const noexcept {
  if (fast_) {
    // A stale main space is evaluated together with the aggregation space (the fast kernel
    // overlaps the two); the row pointers are taken after touch(), which may move the rows.
    const int slot = touch(s);
    double& cached_epsilon = main_cache_epsilon_[static_cast<std::size_t>(slot)];
    SpaceEvaluation& cached = main_cache_[static_cast<std::size_t>(slot)];
    if (!(cached_epsilon == epsilon)) {
      NeighbourRows storage;
      detail::both_spaces_fast(neighbour_rows(s, storage), epsilon, config_, cached, aggregation);
      cached_epsilon = epsilon;
      return cached;
    }
  }
  const SpaceEvaluation& main = main_evaluation(s, epsilon);
  aggregation_evaluation(s, main, epsilon, aggregation);
  return main;
}

StateEvaluation FreeEnergySource::evaluate(StateId s, double epsilon) const noexcept {
  StateEvaluation e;
  e.main = evaluate_spaces(s, epsilon, e.aggregation);
  e.best = e.main.free_energy <= e.aggregation.free_energy + config_.tie_tolerance ? Space::main : Space::aggregation;
  return e;
}

Space FreeEnergySource::choose(StateId s, double epsilon) const noexcept {
  SpaceEvaluation& agg = scratch_;  // reused: no per-step zeroing of the arrays
  const SpaceEvaluation& main = evaluate_spaces(s, epsilon, agg);
  // eq. 29 with the tolerance of docs/specification.md: Main wins near-ties.
  return main.free_energy <= agg.free_energy + config_.tie_tolerance ? Space::main : Space::aggregation;
}

void FreeEnergySource::do_begin_episode(StateId start, const QTableView& learner) {
  // Mirror the learner's initial values once (the paper's Q starts at 0; others may not); from then
  // on every change of Q arrives through observe().
  if (!synced_ && learner.values && learner.num_states == num_states() && learner.num_actions == num_actions_) {
    // Only states whose initial Q is not +0 (or that hold a row already) need a row: the others
    // read as zeros, which is what copying their +0 values would give. A table known to be all +0
    // needs no pass at all (on a large map the pass would cost more than a short run's steps); the
    // rows held already have Q = +0 then, so copying would change nothing.
    for (StateId s = 0; s < (learner.known_zero ? 0 : num_states()); ++s) {
      const double* values = learner.values + static_cast<std::ptrdiff_t>(s) * num_actions_;
      bool zero = slot_[static_cast<std::size_t>(s)] < 0;
      for (int a = 0; a < num_actions_ && zero; ++a) zero = std::bit_cast<std::uint64_t>(values[a]) == 0;
      if (zero) continue;
      const int slot = touch(s);
      for (int a = 0; a < num_actions_; ++a) stats_[static_cast<std::size_t>(slot * num_actions_ + a)].q = values[a];
      refresh_main_widths(slot);
    }
    synced_ = true;
  }
  // At an episode's first state m* is evaluated and nothing is counted.
  current_ = choose(start, learner.epsilon);
  last_choice_[start] = static_cast<unsigned char>(current_);
  ++evaluations_[start];
}

void FreeEnergySource::do_observe(const Transition& t, const QTableView& learner) {
  // Statistics of the value Q(s,a) took right after its update (the paper's Q~_t, eq. 13).
  const int slot = touch(t.state);
  ActionStats& st = stats_[static_cast<std::size_t>(slot * num_actions_ + t.action)];
  const double q = learner.q(t.state, t.action);
  st.n += 1.0;
  st.s1 += q;
  st.s2 += q * q;
  st.q = q;
  // Only (s, a) changed: its width is refreshed now, the policy part of Main at s when next needed.
  write_width(st, interval_log_term(config_.nu), t.action, main_cache_[static_cast<std::size_t>(slot)]);
  main_cache_epsilon_[static_cast<std::size_t>(slot)] = std::numeric_limits<double>::quiet_NaN();
  // eq. 14: count a model change at s' when m*(s') differs from m* stored for s.
  const Space next = choose(t.next_state, learner.epsilon);
  if (next != current_) record_model_change(t.next_state);
  current_ = next;
  last_choice_[t.next_state] = static_cast<unsigned char>(next);
  ++evaluations_[t.next_state];
}

void FreeEnergySource::record_model_change(StateId s) {
  // s was just evaluated, so it holds a slot. Moves s from the list of its old count to the next.
  const int slot = slot_[static_cast<std::size_t>(s)];
  double& mc = model_changes_[static_cast<std::size_t>(s)];
  const auto count = static_cast<std::size_t>(mc);
  if (count > 0) {
    std::vector<StateId>& from = states_by_count_[count];
    const int position = count_position_[static_cast<std::size_t>(slot)];
    const StateId last = from.back();
    from[static_cast<std::size_t>(position)] = last;
    count_position_[static_cast<std::size_t>(slot_[static_cast<std::size_t>(last)])] = position;
    from.pop_back();
  }
  mc += 1.0;
  if (states_by_count_.size() <= count + 1) states_by_count_.resize(count + 2);
  std::vector<StateId>& to = states_by_count_[count + 1];
  count_position_[static_cast<std::size_t>(slot)] = static_cast<int>(to.size());
  to.push_back(s);
}

Detection FreeEnergySource::do_detect() const {
  if (!has_map()) return default_detection(model_changes_);  // NMS over hops: the dense path
  // The dense detect_subgoals, reading only the states with MC > 0 (all others score 0): Otsu over
  // the histogram of counts plus the zeros, NMS over the states above the threshold. The same
  // levels in the same order as the dense histogram, so the same bits.
  const PostprocessConfig& post = postprocess();
  Detection d;
  std::size_t first_count = 1;  // candidates: the states with MC >= first_count
  if (post.use_otsu) {
    std::vector<ValueCount> levels;
    long long nonzero = 0;
    for (const auto& states : states_by_count_) nonzero += static_cast<long long>(states.size());
    if (num_states() > nonzero) levels.push_back({0.0, num_states() - nonzero});
    for (std::size_t c = 1; c < states_by_count_.size(); ++c)
      if (!states_by_count_[c].empty())
        levels.push_back({static_cast<double>(c), static_cast<long long>(states_by_count_[c].size())});
    d.threshold = otsu_threshold_from_histogram(levels);
    if (!d.threshold) return d;                                            // a single distinct value: no subgoals
    first_count = static_cast<std::size_t>(std::floor(*d.threshold)) + 1;  // MC > t
  }
  std::vector<StateId> candidates;
  for (std::size_t c = first_count; c < states_by_count_.size(); ++c)
    candidates.insert(candidates.end(), states_by_count_[c].begin(), states_by_count_[c].end());
  d.subgoals =
      sparse_non_maximum_suppression(model_changes_, d.threshold, candidates, map(), post.nms_radius, post.nms);
  return d;
}

std::vector<NamedMap> FreeEnergySource::do_diagnostics() const {
  NamedMap choice{"m_star_aggregation", std::vector<double>(static_cast<std::size_t>(num_states()))};
  NamedMap evaluated{"evaluations", std::vector<double>(static_cast<std::size_t>(num_states()))};
  for (StateId s = 0; s < num_states(); ++s) {
    choice.values[s] = last_choice_[s] == static_cast<unsigned char>(Space::aggregation) ? 1.0 : 0.0;
    evaluated.values[s] = evaluations_[s];
  }
  return {std::move(choice), std::move(evaluated)};
}

ActionId FreeEnergySource::sample_action(StateId s, const QTableView& learner, Rng& rng) const {
  if (s < 0 || s >= num_states()) throw std::out_of_range(fmt::format("state {} outside [0, {})", s, num_states()));
  const StateEvaluation e = evaluate(s, learner.epsilon);
  const SpaceEvaluation& space = e.best == Space::main ? e.main : e.aggregation;
  const double u = rng.uniform();
  double cumulative = 0.0;
  for (int a = 0; a < num_actions_; ++a) {
    cumulative += space.pi_star[a];
    if (u < cumulative) return a;
  }
  return num_actions_ - 1;
}

}  // namespace subgoal
