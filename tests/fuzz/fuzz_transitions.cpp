// libFuzzer harness: the logged-transition CSV parser (docs/transitions-format.md), as
// `subgoal detect --transitions FILE` uses it. Any input either parses or throws subgoal::Error; a
// parsed log round-trips through transitions_to_csv() to the same columns; the structural checks
// (validate_transitions_file) against the two-rooms map either pass or throw subgoal::Error; and a
// log that passes them replays through the core sources (free-energy among them) without throwing.
// It links subgoal::core only (the parser's library), so its fuzz build compiles little.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <string_view>
#include <vector>

#include "subgoal/benchmark_rooms.hpp"
#include "subgoal/core_sources.hpp"
#include "subgoal/error.hpp"
#include "subgoal/logged_experience.hpp"

namespace {

bool same_columns(const subgoal::LoggedExperience& a, const subgoal::LoggedExperience& b) {
  return a.episode == b.episode && a.state == b.state && a.action == b.action && a.reward == b.reward &&
         a.next_state == b.next_state && a.terminated == b.terminated && a.truncated == b.truncated &&
         a.next_action == b.next_action;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const auto map = std::make_shared<const subgoal::GridMap>(subgoal::load_benchmark_room("two-rooms"));
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  subgoal::LoggedExperience log;
  try {
    log = subgoal::parse_transitions_csv(text, "<fuzz>");
  } catch (const subgoal::Error&) {
    return 0;  // a rejected file: the expected outcome for most inputs
  }
  // The writer's output parses back to the same columns (rewards are printed round-trip exact).
  const subgoal::LoggedExperience again =
      subgoal::parse_transitions_csv(subgoal::transitions_to_csv(log.columns()), "<fuzz again>");
  if (!same_columns(log, again)) std::abort();
  const int num_actions = 4;
  try {
    subgoal::validate_transitions_file(log, map->num_states(), num_actions);
  } catch (const subgoal::Error&) {
    return 0;  // out of range for this map, or not a valid episode structure
  }
  if (log.size() > 64) return 0;  // keep each input fast: the parser is what is fuzzed
  // A valid log: every source accepts it (validation ran before any work, as in the CLI).
  const subgoal::SourceContext context{map, num_actions};
  std::vector<std::unique_ptr<subgoal::SubgoalSource>> sources;
  std::vector<subgoal::SubgoalSource*> pointers;
  static const subgoal::SourceRegistry registry = [] {
    subgoal::SourceRegistry r;
    subgoal::register_core_sources(r);
    return r;
  }();
  for (const auto& entry : registry.entries()) {
    sources.push_back(entry.factory(context, {}));
    pointers.push_back(sources.back().get());
  }
  subgoal::ExperienceReplay replay(map->num_states(), num_actions, pointers);
  replay.replay(log.columns());
  return 0;
}
