#include "subgoal/error.hpp"

#include <cmath>
#include <limits>

#include <fmt/format.h>

namespace subgoal {

void require_in_range(const char* parameter, double value, double lo, double hi) {
  if (!(value >= lo && value <= hi))  // also rejects NaN
    throw ConfigError(parameter, fmt::format("{} is outside the allowed range [{}, {}]", value, lo, hi));
}

void require_run_seeds(std::uint64_t seed, long long runs) {
  constexpr std::uint64_t max = std::numeric_limits<std::uint64_t>::max();
  if (runs > 1 && seed > max - static_cast<std::uint64_t>(runs - 1))
    throw ConfigError("seed", fmt::format("{} with {} runs would pass 2^64 - 1 (run r uses seed + r); the largest "
                                          "seed for {} runs is {}",
                                          seed, runs, runs, max - static_cast<std::uint64_t>(runs - 1)));
}

void require_positive(const char* parameter, double value) {
  if (!(value > 0.0) || !std::isfinite(value))
    throw ConfigError(parameter, fmt::format("{} must be a positive finite number", value));
}

}  // namespace subgoal
