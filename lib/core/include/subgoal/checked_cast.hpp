#pragma once
/// \file checked_cast.hpp
/// Doubles turned into integers without undefined behaviour. A bare `static_cast<int>(x)` of a
/// double outside the integer's range (or NaN) is undefined; every index computed from a
/// configured or parsed real number goes through one of these instead.

#include <cmath>
#include <limits>
#include <optional>

namespace subgoal {

/// `x` as an Int if it is a whole number within Int's range, otherwise nothing (NaN, infinities,
/// fractions and out-of-range values included).
template <class Int>
std::optional<Int> exact_integer(double x) noexcept {
  // 2^digits is exact in a double; the half-open upper bound keeps the conversion in range.
  constexpr double lo = static_cast<double>(std::numeric_limits<Int>::min());
  constexpr double hi = 2.0 * static_cast<double>(Int{1} << (std::numeric_limits<Int>::digits - 1));
  if (!(x >= lo && x < hi) || std::trunc(x) != x) return std::nullopt;
  return static_cast<Int>(x);
}

/// floor(x) clamped to [lo, hi] (lo <= hi), with NaN taken as lo: the grid index of a
/// coordinate, safe for any double.
inline int clamped_floor(double x, int lo, int hi) noexcept {
  const double f = std::floor(x);
  if (!(f >= static_cast<double>(lo))) return lo;
  if (f > static_cast<double>(hi)) return hi;
  return static_cast<int>(f);
}

}  // namespace subgoal
