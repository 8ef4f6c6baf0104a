#pragma once
/// \file params.hpp
/// String key=value parameters for run-time-selected components (sources, builders). A config reads
/// them through its parameter table (param_table.hpp: `read_params`), which rejects unknown keys.

#include <map>
#include <string>
#include <string_view>

namespace subgoal {

/// A bag of `key=value` settings, e.g. from `--param alpha=4`.
using ParamMap = std::map<std::string, std::string, std::less<>>;

/// Parses "key=value" (throws ConfigError("param", ...) when malformed) into `into`.
void parse_param(std::string_view text, ParamMap& into);

}  // namespace subgoal
