// libFuzzer harness: the map text parser (docs/map-format.md). Any input either parses or throws
// subgoal::Error; a parsed map round-trips through to_text() unchanged.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "subgoal/error.hpp"
#include "subgoal/grid_map.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const subgoal::GridMap map = subgoal::GridMap::parse(text, "<fuzz>");
    const std::string once = map.to_text();
    const subgoal::GridMap again = subgoal::GridMap::parse(once, "<fuzz again>");
    if (again.to_text() != once || again.name() != map.name() || again.num_states() != map.num_states()) std::abort();
  } catch (const subgoal::Error&) {
    // A rejected map: the expected outcome for most inputs.
  }
  return 0;
}
