// The free-energy variants: derived exactly from an owned faithful detector's model changes.
#include <doctest/doctest.h>

#include "helpers.hpp"
#include "subgoal/baselines/free_energy_variants.hpp"
#include "subgoal/error.hpp"
#include "subgoal/free_energy.hpp"

using namespace subgoal;
using namespace subgoal::baselines;

namespace {

// Oracle: a faithful FreeEnergySource stepped through the same recorded experience; the test
// notes, per step, the change of MC(s') and whether the step moved.
struct Expected {
  std::vector<double> mc, entries, moves, entry_mc;
};

Expected expected_counts(const std::shared_ptr<const GridMap>& map, const test::Experience& experience) {
  FreeEnergySource fe(test::context_for(map));
  Expected e;
  const auto n = static_cast<std::size_t>(map->num_states());
  e.entries.assign(n, 0.0);
  e.moves.assign(n, 0.0);
  e.entry_mc.assign(n, 0.0);
  std::vector<double> table(n * 4, 0.0);
  for (const auto& episode : experience) {
    QTableView view{table.data(), map->num_states(), 4, episode.epsilon};
    fe.begin_episode(episode.start, view);
    for (const auto& step : episode.steps) {
      const Transition& t = step.transition;
      table[static_cast<std::size_t>(t.state * 4 + t.action)] = step.q_after;
      view.epsilon = step.epsilon;
      const double before = fe.model_changes()[static_cast<std::size_t>(t.next_state)];
      fe.observe(t, view);
      const double delta = fe.model_changes()[static_cast<std::size_t>(t.next_state)] - before;
      e.entries[static_cast<std::size_t>(t.next_state)] += 1.0;
      if (t.state != t.next_state) {
        e.moves[static_cast<std::size_t>(t.next_state)] += 1.0;
        e.entry_mc[static_cast<std::size_t>(t.next_state)] += delta;
      }
    }
    fe.end_episode();
  }
  e.mc = fe.model_changes();
  return e;
}

}  // namespace

TEST_CASE("free-energy variants: scores follow from the faithful model changes") {
  const auto map = test::parse_map(test::two_rooms_text);
  const auto experience = test::record_experience(map, 8, 21);
  const Expected e = expected_counts(map, experience);
  const int min_visits = 5;
  for (FreeEnergyVariant variant : {FreeEnergyVariant::rate, FreeEnergyVariant::entry, FreeEnergyVariant::entry_rate}) {
    FreeEnergyVariantConfig config;
    config.variant = variant;
    config.min_visits = min_visits;
    FreeEnergyVariantSource source(test::context_for(map), config);
    test::replay(source, experience);
    CHECK(source.model().model_changes() == e.mc);  // the owned detector saw the same stream
    CHECK(source.entries() == e.entries);
    CHECK(source.entry_changes() == e.entry_mc);
    for (std::size_t s = 0; s < e.mc.size(); ++s) {
      double expected = 0.0;
      switch (variant) {
        case FreeEnergyVariant::rate:
          expected = e.entries[s] >= min_visits ? e.mc[s] / e.entries[s] : 0.0;
          break;
        case FreeEnergyVariant::entry:
          expected = e.entry_mc[s];
          break;
        case FreeEnergyVariant::entry_rate:
          expected = e.moves[s] >= min_visits ? e.entry_mc[s] / e.moves[s] : 0.0;
          break;
      }
      INFO("state " << s);
      CHECK(source.scores()[s] == expected);
      CHECK(source.scores()[s] <= (variant == FreeEnergyVariant::entry ? e.mc[s] : 1.0));
    }
  }
  // Wall bumps do produce model changes here (else the entry variant would equal the faithful one).
  double bump_changes = 0.0;
  for (std::size_t s = 0; s < e.mc.size(); ++s) bump_changes += e.mc[s] - e.entry_mc[s];
  CHECK(bump_changes > 0.0);
}

TEST_CASE("free-energy variants: parameters are split between the variant and the detector") {
  const auto c = FreeEnergyVariantConfig::from_params(FreeEnergyVariant::rate, {{"min-visits", "9"}, {"alpha", "3"}});
  CHECK(c.min_visits == 9);
  CHECK(c.free_energy.alpha == 3.0);
  CHECK(FreeEnergyVariantConfig::from_params(FreeEnergyVariant::entry_rate, {{"nms-radius", "2"}})
            .free_energy.postprocess.nms_radius == 2);
  CHECK_THROWS_AS(FreeEnergyVariantConfig::from_params(FreeEnergyVariant::rate, {{"min-visits", "0"}}), ConfigError);
  CHECK_THROWS_AS(FreeEnergyVariantConfig::from_params(FreeEnergyVariant::rate, {{"minvisits", "3"}}), ConfigError);
  // The entry count has no minimum-visit rule, so the key is unknown there.
  CHECK_THROWS_AS(FreeEnergyVariantConfig::from_params(FreeEnergyVariant::entry, {{"min-visits", "3"}}), ConfigError);
}
