#include "subgoal/params.hpp"

#include <cmath>
#include <optional>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "subgoal/error.hpp"
#include "subgoal/parse_number.hpp"

namespace subgoal {

void parse_param(std::string_view text, ParamMap& into) {
  const auto eq = text.find('=');
  if (eq == std::string_view::npos || eq == 0)
    throw ConfigError("param", fmt::format("'{}' is not of the form key=value", text));
  into[std::string(text.substr(0, eq))] = std::string(text.substr(eq + 1));
}

ParamReader::ParamReader(const ParamMap& params, std::string prefix) : params_(params), prefix_(std::move(prefix)) {}

const std::string* ParamReader::find(std::string_view key) {
  read_.emplace(key);
  const auto it = params_.find(key);
  return it == params_.end() ? nullptr : &it->second;
}

double ParamReader::real(std::string_view key, double fallback, double lo, double hi) {
  const std::string* text = find(key);
  if (!text) return fallback;
  const std::optional<double> value = parse_whole_number<double>(*text);
  const std::string name = fmt::format("{}.{}", prefix_, key);
  if (!value || !std::isfinite(*value))
    throw ConfigError(name, fmt::format("'{}' is not a number; allowed range [{}, {}]", *text, lo, hi));
  require_in_range(name.c_str(), *value, lo, hi);
  return *value;
}

int ParamReader::integer(std::string_view key, int fallback, int lo, int hi) {
  const std::string* text = find(key);
  if (!text) return fallback;
  const std::optional<int> value = parse_whole_number<int>(*text);
  const std::string name = fmt::format("{}.{}", prefix_, key);
  if (!value) throw ConfigError(name, fmt::format("'{}' is not an integer; allowed range [{}, {}]", *text, lo, hi));
  if (*value < lo || *value > hi)
    throw ConfigError(name, fmt::format("{} is outside the allowed range [{}, {}]", *value, lo, hi));
  return *value;
}

bool ParamReader::boolean(std::string_view key, bool fallback) {
  const std::string* text = find(key);
  if (!text) return fallback;
  if (*text == "true" || *text == "1" || *text == "yes") return true;
  if (*text == "false" || *text == "0" || *text == "no") return false;
  throw ConfigError(fmt::format("{}.{}", prefix_, key),
                    fmt::format("'{}' is not a boolean; allowed: true, false", *text));
}

std::string ParamReader::choice(std::string_view key, std::string_view fallback,
                                std::span<const std::string_view> choices) {
  const std::string* text = find(key);
  if (!text) return std::string(fallback);
  for (auto c : choices)
    if (c == *text) return *text;
  throw ConfigError(fmt::format("{}.{}", prefix_, key),
                    fmt::format("'{}' is not allowed; choose one of: {}", *text, fmt::join(choices, ", ")));
}

void ParamReader::finish() const {
  for (const auto& [key, value] : params_) {
    if (!read_.contains(key)) {
      throw ConfigError(fmt::format("{}.{}", prefix_, key),
                        fmt::format("unknown parameter (known: {})", fmt::join(read_, ", ")));
    }
  }
}

}  // namespace subgoal
