#include "subgoal/baselines/register.hpp"

#include <memory>

#include "subgoal/baselines/betweenness.hpp"
#include "subgoal/baselines/free_energy_contrast.hpp"
#include "subgoal/baselines/free_energy_variants.hpp"
#include "subgoal/baselines/l_cut.hpp"
#include "subgoal/baselines/laplacian_options.hpp"
#include "subgoal/baselines/q_cut.hpp"
#include "subgoal/baselines/reference_sources.hpp"
#include "subgoal/baselines/relative_novelty.hpp"
#include "subgoal/baselines/visit_frequency.hpp"

namespace subgoal::baselines {

namespace {

FreeEnergyVariantConfig variant_defaults(FreeEnergyVariant variant) {
  FreeEnergyVariantConfig config;
  config.variant = variant;
  return config;
}

FreeEnergyContrastConfig contrast_defaults(ContrastStatistic statistic) {
  FreeEnergyContrastConfig config;
  config.statistic = statistic;
  return config;
}

}  // namespace

void register_sources(SourceRegistry& registry) {
  registry.add(table_source<VisitFrequencySource, VisitFrequencyConfig>(
      {.name = "visit-frequency", .summary = "state visit counts (Stolle & Precup 2002), Otsu + NMS"}));
  registry.add(table_source<BetweennessSource, BetweennessConfig>(
      {.name = "betweenness",
       .summary = "Brandes betweenness of the observed graph (Simsek & Barto 2008), exact or sampled pivots"}));
  registry.add(table_source<QCutSource, QCutConfig>(
      {.name = "q-cut", .summary = "min s-t cut of the observed transition graph (Menache et al. 2002)"}));
  registry.add(table_source<LCutSource, LCutConfig>(
      {.name = "l-cut",
       .summary = "spectral normalised cuts of per-episode local graphs (Simsek, Wolfe & Barto 2005)"}));
  registry.add(table_source<RelativeNoveltySource, RelativeNoveltyConfig>(
      {.name = "relative-novelty", .summary = "states where novelty jumps along trajectories (Simsek & Barto 2004)"}));
  registry.add(table_source<LaplacianOptionsSource, LaplacianOptionsConfig>(
      {.name = "covering-options",
       .summary = "extremes of the Fiedler vector, covering options (Jinnai et al. 2019)",
       .defaults = LaplacianOptionsConfig::defaults(LaplacianFamily::covering_options)}));
  registry.add(table_source<LaplacianOptionsSource, LaplacianOptionsConfig>(
      {.name = "eigenoptions",
       .summary = "extremes of the smallest Laplacian eigenvectors, eigenoptions (Machado et al. 2017)",
       .defaults = LaplacianOptionsConfig::defaults(LaplacianFamily::eigenoptions)}));
  registry.add(
      table_source<OracleSource, OracleConfig>({.name = "oracle",
                                                .summary = "the map's ground-truth bottlenecks (metric ceiling)",
                                                .reads_ground_truth = true}));
  registry.add(table_source<RandomSource, RandomConfig>(
      {.name = "random", .summary = "uniformly random cells (metric chance level)"}));
  registry.add(table_source<FreeEnergyVariantSource, FreeEnergyVariantConfig>(
      {.name = "free-energy-rate",
       .summary = "free-energy model changes per visit, with a minimum-visit rule",
       .defaults = variant_defaults(FreeEnergyVariant::rate)}));
  registry.add(table_source<FreeEnergyVariantSource, FreeEnergyVariantConfig>(
      {.name = "free-energy-entry",
       .summary = "free-energy model changes counted only on moves between states",
       .defaults = variant_defaults(FreeEnergyVariant::entry)}));
  registry.add(table_source<FreeEnergyVariantSource, FreeEnergyVariantConfig>(
      {.name = "free-energy-entry-rate",
       .summary = "free-energy model changes per move into a state, with a minimum-visit rule",
       .defaults = variant_defaults(FreeEnergyVariant::entry_rate)}));
  registry.add(table_source<FreeEnergyContrastSource, FreeEnergyContrastConfig>(
      {.name = "free-energy-margin",
       .summary = "free-energy margin F_Agg - F_Main by which the main space wins, averaged per visit",
       .defaults = contrast_defaults(ContrastStatistic::margin)}));
  registry.add(table_source<FreeEnergyContrastSource, FreeEnergyContrastConfig>(
      {.name = "free-energy-aliasing",
       .summary = "divergence of aggregated states' own Thompson policies from the aggregated one, per visit",
       .defaults = contrast_defaults(ContrastStatistic::aliasing)}));
}

const SourceRegistry& all_sources() {
  static const SourceRegistry registry = [] {
    SourceRegistry r;
    register_core_sources(r);
    register_sources(r);
    return r;
  }();
  return registry;
}

}  // namespace subgoal::baselines
