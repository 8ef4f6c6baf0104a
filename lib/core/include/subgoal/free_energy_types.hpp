#pragma once
/// \file free_energy_types.hpp
/// What the exact free-energy step (free_energy.cpp) and the fast kernel (free_energy_fast.hpp)
/// share: the detector's parameters, the per-space statistics and evaluations, and the per-space
/// equations of docs/specification.md "The free-energy detector". The source itself is in
/// free_energy.hpp; this header does not see it, so the fast kernel is a leaf.

#include <array>
#include <span>

#include "subgoal/param_table.hpp"
#include "subgoal/postprocess.hpp"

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

}  // namespace subgoal
