#pragma once
/// \file free_energy_fast.hpp
/// The opt-in fast kernel of the free-energy step (`kernel=fast`, docs/performance.md "The fast
/// kernel"): the same equations as free_energy.cpp, with the four actions of the grid worlds in the
/// four double lanes of AVX2 and vector ln/exp. It is compiled for AVX2 + FMA function by function
/// (target attributes, so nothing else of the library needs those instructions) and used only when
/// the CPU reports both at run time. Its results differ from the exact kernel's in the last bits;
/// tests/core/test_free_energy_fast.cpp bounds the difference.

#include <span>

#include "subgoal/free_energy_types.hpp"

namespace subgoal {

/// Whether this build has the fast kernel (an x86-64 GCC or Clang build), the CPU running it has
/// AVX2 and FMA, and the kernel is not switched off (fast_kernel_switched_off). When false,
/// `kernel=fast` runs the exact kernel; the CLI says so on stderr and in manifest.json.
bool fast_kernel_available() noexcept;

/// The build and CPU part of fast_kernel_available alone (asked of the CPU once per process).
bool cpu_has_fast_kernel() noexcept;

/// True when the environment variable SUBGOAL_FAST_KERNEL is `off` (read at every call): runs the
/// exact kernel where `kernel=fast` is asked, to compare or to check the fallback on a CPU that
/// has AVX2.
bool fast_kernel_switched_off() noexcept;

namespace detail {

/// The fast kernel's evaluate_space for four actions: eq. 28's sums already done by the caller
/// (`stats`), widths (eqs. 12-13), pi_TS (eq. 10) by the same piecewise integration in lanes,
/// then eqs. 3, 6-8. Preconditions: fast_kernel_available(), stats.size() == 4.
void evaluate_space_fast(std::span<const ActionStats> stats, const SpaceEvaluation* main, double epsilon,
                         const FreeEnergyConfig& config, SpaceEvaluation& out) noexcept;

/// The policy part alone (pi_TS onwards) from `out.q` and `out.mu` (4 actions): the main space's
/// cached widths. Preconditions: fast_kernel_available(), out.num_actions == 4.
void space_policy_fast(const SpaceEvaluation* main, double epsilon, const FreeEnergyConfig& config,
                       SpaceEvaluation& out) noexcept;

/// eq. 28 over the neighbours' rows of four actions, then `evaluate_space_fast`.
/// Preconditions: fast_kernel_available(), `rows` non-empty, each row four ActionStats.
void aggregation_space_fast(std::span<const ActionStats* const> rows, const SpaceEvaluation& main, double epsilon,
                            const FreeEnergyConfig& config, SpaceEvaluation& out) noexcept;

/// `space_policy_fast(nullptr, ..., main)` then `aggregation_space_fast(rows, main, ..., out)` in
/// one body (the two chains overlap): what a step needs when the main space's policy is stale.
void both_spaces_fast(std::span<const ActionStats* const> rows, double epsilon, const FreeEnergyConfig& config,
                      SpaceEvaluation& main, SpaceEvaluation& out) noexcept;

/// The kernel's vector ln and exp on four values (exposed for the accuracy tests). ln: exact
/// special values (ln 0 = -inf, ln x = NaN for x < 0, ln inf = inf); exp: 0 below -708 (results
/// under 2^-1021 are flushed), inf above 709.78. Precondition: fast_kernel_available().
void fast_log4(const double* in, double* out) noexcept;
void fast_exp4(const double* in, double* out) noexcept;

}  // namespace detail

}  // namespace subgoal
