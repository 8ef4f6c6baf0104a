// The study behind the free-energy variants (docs/sources/free-energy-rate.md): on 2-rooms at
// p = 0.33, where do the faithful detector's model changes and detections go, and how do the
// variants compare with it, with visit frequency and with chance, on the same experience.
// Prints its table (doctest MESSAGE); asserts only the explanatory facts it measures.
#include <doctest/doctest.h>

#include <cmath>
#include <numeric>

#include "helpers.hpp"
#include "subgoal/baselines/free_energy_variants.hpp"
#include "subgoal/baselines/register.hpp"
#include "subgoal/benchmark_rooms.hpp"
#include "subgoal/experiment.hpp"
#include "subgoal/metrics.hpp"

using namespace subgoal;

namespace {

// Spearman rank correlation (average ranks for ties).
double spearman(std::vector<double> x, std::vector<double> y) {
  auto ranks = [](const std::vector<double>& v) {
    std::vector<std::size_t> idx(v.size());
    std::iota(idx.begin(), idx.end(), 0);
    std::sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) { return v[a] < v[b]; });
    std::vector<double> r(v.size());
    for (std::size_t i = 0; i < idx.size();) {
      std::size_t j = i;
      while (j + 1 < idx.size() && v[idx[j + 1]] == v[idx[i]]) ++j;
      for (std::size_t k = i; k <= j; ++k) r[idx[k]] = 0.5 * static_cast<double>(i + j);
      i = j + 1;
    }
    return r;
  };
  const auto rx = ranks(x);
  const auto ry = ranks(y);
  const double n = static_cast<double>(x.size());
  const double mx = std::accumulate(rx.begin(), rx.end(), 0.0) / n;
  const double my = std::accumulate(ry.begin(), ry.end(), 0.0) / n;
  double sxy = 0, sxx = 0, syy = 0;
  for (std::size_t i = 0; i < rx.size(); ++i) {
    sxy += (rx[i] - mx) * (ry[i] - my);
    sxx += (rx[i] - mx) * (rx[i] - mx);
    syy += (ry[i] - my) * (ry[i] - my);
  }
  return sxx > 0 && syy > 0 ? sxy / std::sqrt(sxx * syy) : 0.0;
}

// P(at least one of k distinct uniform cells out of n lands in a set of m target cells).
double chance_hit(int n, int m, int k) {
  if (k <= 0) return 0.0;
  double miss = 1.0;
  for (int i = 0; i < k; ++i) miss *= static_cast<double>(n - m - i) / static_cast<double>(n - i);
  return 1.0 - std::max(0.0, miss);
}

struct Tally {
  double hit1 = 0, hit0 = 0, precision = 0, detected = 0, chance = 0, chance0 = 0, start_room = 0, runs = 0;
};

}  // namespace

TEST_SUITE("slow") {
  TEST_CASE("study: free-energy model changes follow visits - the variants on 2-rooms") {
    SourceRegistry registry;
    register_core_sources(registry);
    baselines::register_sources(registry);
    const auto map = std::make_shared<const GridMap>(load_benchmark_room("two-rooms"));
    const GridWorld env(map);
    const GroundTruth truth = GroundTruth::from(env);
    const Cell door = map->cell(map->bottleneck_groups().at(0).at(0));
    int near_door = 0;  // free non-goal cells within Chebyshev 1 of the door
    for (StateId s = 0; s < map->num_states(); ++s) {
      if (s != map->goal() && chebyshev(map->cell(s), door) <= 1) ++near_door;
    }
    // Defaults first, then the min-visits sweep of the rate variants (the default 20 was chosen
    // from this sweep, on this map: an in-sample choice, see the reference page).
    struct Entry {
      std::string name;
      ParamMap params;
    };
    std::vector<Entry> entries{{"free-energy", {}},       {"free-energy-rate", {}},
                               {"free-energy-entry", {}}, {"free-energy-entry-rate", {}},
                               {"visit-frequency", {}},   {"random", {}}};
    for (const char* mv : {"5", "10", "40"}) {
      entries.push_back({"free-energy-rate", {{"min-visits", mv}}});
      entries.push_back({"free-energy-entry-rate", {{"min-visits", mv}}});
    }
    const int runs = 200;
    for (std::string_view schedule : {"default", "paper-literal"}) {
      std::vector<Tally> tally(entries.size());
      double rho_mc_visits = 0.0;
      double rho_rate_visits = 0.0;
      double bump_share = 0.0;
      for (int run = 0; run < runs; ++run) {
        const auto seed = static_cast<std::uint64_t>(run + 1);
        std::vector<std::unique_ptr<SubgoalSource>> owned;
        std::vector<SubgoalSource*> sources;
        for (const auto& entry : entries) {
          owned.push_back(registry.create(entry.name, test::context_for(map, seed), entry.params));
          sources.push_back(owned.back().get());
        }
        SarsaConfig sarsa;
        sarsa.schedule = Schedule::preset(schedule);
        Sarsa learner(env.num_states(), env.num_actions(), sarsa);
        DetectionRunConfig config;
        config.episodes = 50;
        Rng rng(seed);
        run_detection(env, learner, sources, config, rng);
        for (std::size_t i = 0; i < entries.size(); ++i) {
          std::vector<Cell> cells;
          for (StateId s : sources[i]->subgoals()) cells.push_back(map->cell(s));
          const DetectionScore score = score_detection(cells, truth, 1);
          Tally& t = tally[i];
          t.runs += 1;
          t.hit1 += hits_any_doorway(cells, truth, 1) ? 1 : 0;
          t.hit0 += hits_any_doorway(cells, truth, 0) ? 1 : 0;
          t.precision += score.precision;
          t.detected += static_cast<double>(cells.size());
          t.chance += chance_hit(map->num_states(), near_door, static_cast<int>(cells.size()));
          t.chance0 += chance_hit(map->num_states(), 1, static_cast<int>(cells.size()));
          int in_start_room = 0;
          for (Cell c : cells) in_start_room += c.col < door.col ? 1 : 0;
          t.start_room += cells.empty() ? 0.0 : static_cast<double>(in_start_room) / static_cast<double>(cells.size());
        }
        // Where the faithful counts come from: rank correlation of MC(s) with entries into s, and
        // the share of MC counted on wall bumps (s' = s), over the visited cells.
        const auto& rate = dynamic_cast<const baselines::FreeEnergyVariantSource&>(*sources[1]);
        std::vector<double> mc, visits, rates;
        double total = 0.0;
        double bumps = 0.0;
        for (StateId s = 0; s < map->num_states(); ++s) {
          const double v = rate.entries()[static_cast<std::size_t>(s)];
          if (v == 0.0) continue;
          const double m = rate.model().model_changes()[static_cast<std::size_t>(s)];
          mc.push_back(m);
          visits.push_back(v);
          rates.push_back(m / v);
          total += m;
          bumps += m - rate.entry_changes()[static_cast<std::size_t>(s)];
        }
        rho_mc_visits += spearman(mc, visits) / runs;
        rho_rate_visits += spearman(rates, visits) / runs;
        bump_share += (total > 0 ? bumps / total : 0.0) / runs;
      }
      MESSAGE("2-rooms, p=0.33, schedule " << schedule << ", " << runs << " runs, episode 50:");
      MESSAGE("  Spearman(MC, visits) = " << rho_mc_visits << ", Spearman(MC/visits, visits) = " << rho_rate_visits
                                          << ", share of MC counted on wall bumps = " << bump_share);
      for (std::size_t i = 0; i < entries.size(); ++i) {
        const Tally& t = tally[i];
        std::string label = entries[i].name;
        for (const auto& [k, v] : entries[i].params) label += " " + k + "=" + v;
        MESSAGE("  " << label << ": doorway hit r=1 " << t.hit1 / t.runs << " (chance for as many random cells "
                     << t.chance / t.runs << "), door cell r=0 " << t.hit0 / t.runs << " (chance " << t.chance0 / t.runs
                     << "), precision r=1 " << t.precision / t.runs << ", detections " << t.detected / t.runs
                     << ", share in start room " << t.start_room / t.runs);
      }
      // The explanation the variants rest on: the faithful counts rank cells like the visits do.
      CHECK(rho_mc_visits > 0.5);
      CHECK(rho_rate_visits < rho_mc_visits);
    }
  }
}
