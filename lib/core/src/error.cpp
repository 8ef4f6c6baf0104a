#include "subgoal/error.hpp"

#include <cmath>

#include <fmt/format.h>

namespace subgoal {

void require_in_range(const char* parameter, double value, double lo, double hi) {
  if (!(value >= lo && value <= hi))  // also rejects NaN
    throw ConfigError(parameter, fmt::format("{} is outside the allowed range [{}, {}]", value, lo, hi));
}

void require_positive(const char* parameter, double value) {
  if (!(value > 0.0) || !std::isfinite(value))
    throw ConfigError(parameter, fmt::format("{} must be a positive finite number", value));
}

}  // namespace subgoal
