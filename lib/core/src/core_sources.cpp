#include "subgoal/core_sources.hpp"

#include "subgoal/free_energy.hpp"

namespace subgoal {

void register_core_sources(SourceRegistry& registry) {
  registry.add(table_source<FreeEnergySource, FreeEnergyConfig>(
      {.name = "free-energy",
       .summary = "model changes between main and aggregation space (Mesbah et al., Algorithm 1)"}));
}

}  // namespace subgoal
