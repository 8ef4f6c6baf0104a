#pragma once
/// \file params.hpp
/// String key=value parameters for run-time-selected components (sources, builders), with typed,
/// range-checked reads. Every key must be read: `finish()` rejects the ones nobody asked for.

#include <map>
#include <set>
#include <span>
#include <string>
#include <string_view>

namespace subgoal {

/// A bag of `key=value` settings, e.g. from `--param alpha=4`.
using ParamMap = std::map<std::string, std::string, std::less<>>;

/// Parses "key=value" (throws ConfigError("param", ...) when malformed) into `into`.
void parse_param(std::string_view text, ParamMap& into);

/// Typed reader over a ParamMap. `prefix` (e.g. "free-energy") is used in error messages.
class ParamReader {
 public:
  ParamReader(const ParamMap& params, std::string prefix);
  /// A real in [lo, hi] (ConfigError naming `key` and the range otherwise).
  double real(std::string_view key, double fallback, double lo, double hi);
  /// An integer in [lo, hi].
  int integer(std::string_view key, int fallback, int lo, int hi);
  /// true/false/1/0/yes/no.
  bool boolean(std::string_view key, bool fallback);
  /// One of `choices`.
  std::string choice(std::string_view key, std::string_view fallback, std::span<const std::string_view> choices);
  /// Throws ConfigError for any key that was never read (a misspelt parameter must not be ignored).
  void finish() const;

 private:
  const std::string* find(std::string_view key);
  const ParamMap& params_;
  std::string prefix_;
  std::set<std::string, std::less<>> read_;
};

}  // namespace subgoal
