#pragma once
/// \file register.hpp
/// The registry table of the baseline sources, and the one registry of every built-in source.

#include "subgoal/core_sources.hpp"
#include "subgoal/source.hpp"

namespace subgoal::baselines {

/// Adds every baseline source to `registry` (one `table_source` row each: name, one-line summary,
/// the config's defaults; the factory reads the parameters through the config's table and rejects
/// unknown keys with ConfigError). Throws Error when a name is already registered. Names:
/// visit-frequency, betweenness, q-cut, l-cut, relative-novelty, covering-options, eigenoptions,
/// oracle, random, free-energy-rate, free-energy-entry, free-energy-entry-rate,
/// free-energy-margin, free-energy-aliasing.
void register_sources(SourceRegistry& registry);

/// The registry of every built-in source: the core's (register_core_sources) then the baselines'
/// (register_sources). Built once per process, on first use (thread-safe); the CLI, the Python
/// module and the benchmarks share it.
const SourceRegistry& all_sources();

}  // namespace subgoal::baselines
