#pragma once
/// \file thompson.hpp
/// Thompson-sampling probabilities for uniform beliefs (the paper's eq. 10 with the interval
/// beliefs of eqs. 11-13): pi_TS(a_i) = P(X_i > X_j for all j != i), X_k ~ U[lo_k, hi_k].

#include <cmath>
#include <span>

#include "subgoal/random.hpp"

namespace subgoal {

/// Probability floor applied before renormalising (docs/specification.md, eq. 10).
inline constexpr double thompson_floor = 1e-12;

/// Exact pi_TS for independent uniform beliefs. The integrand prod_{j!=i} F_j(x) is a polynomial
/// of degree < n between consecutive interval end points, so each piece is integrated exactly (by
/// Gauss-Legendre quadrature with enough nodes to be exact for that degree). Zero-width
/// intervals are point masses; ties split evenly. The result is clamped below at `thompson_floor`
/// and renormalised. Preconditions: sizes equal, 1 <= n <= 8, lo[k] <= hi[k], all finite.
/// Complexity O(n^3) (n = number of actions).
void thompson_exact(std::span<const double> lo, std::span<const double> hi, std::span<double> out);

namespace detail {
/// The same computation without dropping the intervals that cannot be the maximum (every interval
/// enters the piecewise integration). Kept to test that the reduction changes no bit.
void thompson_exact_unreduced(std::span<const double> lo, std::span<const double> hi, std::span<double> out);
}  // namespace detail

/// Monte-Carlo estimate of the same probabilities from `samples` joint draws (the test oracle;
/// no clamp). Ties between draws split evenly.
void thompson_monte_carlo(std::span<const double> lo, std::span<const double> hi, std::span<double> out, int samples,
                          Rng& rng);

/// Interval half-width mu of eqs. 12-13 for n updates with sum S1 and sum of squares S2:
/// sd = sqrt((n S2 - S1^2) / (n (n-1))) for n >= 2 (negative radicand -> 0), sd = 0 for n < 2;
/// mu = sd sqrt(2 ln(3/nu) / n) + 3 ln(3/nu) / n with n replaced by 1 when n = 0.
double interval_half_width(double n, double s1, double s2, double nu) noexcept;
/// The same with `log_term = ln(3 / nu)` precomputed (the hot path, inline).
inline double interval_half_width_from_log(double n, double s1, double s2, double log_term) noexcept {
  double sd = 0.0;
  if (n >= 2.0) {
    const double radicand = (n * s2 - s1 * s1) / (n * (n - 1.0));  // eq. 13
    sd = radicand > 0.0 ? std::sqrt(radicand) : 0.0;
  }
  const double inv_count = n == 0.0 ? 1.0 : 1.0 / n;                               // n replaced by 1 where n = 0
  return sd * std::sqrt(2.0 * log_term * inv_count) + 3.0 * log_term * inv_count;  // eq. 12
}

}  // namespace subgoal
