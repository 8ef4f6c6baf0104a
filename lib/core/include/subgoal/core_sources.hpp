#pragma once
/// \file core_sources.hpp
/// The registry rows of the sources that live in the core library. The interface and the registry
/// are in source.hpp, which knows no source; the rows are here, above the sources they create.

#include "subgoal/source.hpp"

namespace subgoal {

/// Registers the sources that live in the core library ("free-energy"). Throws Error when a name
/// is already registered.
void register_core_sources(SourceRegistry& registry);

}  // namespace subgoal
