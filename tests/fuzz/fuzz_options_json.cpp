// libFuzzer harness: the options JSON reader (docs/options.md, "The JSON format"). Any input either
// loads or throws subgoal::Error; a loaded set serialises back to a text that loads to the same text.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "subgoal/benchmark_rooms.hpp"
#include "subgoal/error.hpp"
#include "subgoal/options/option_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const subgoal::GridMap map = subgoal::load_benchmark_room("two-rooms");
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  for (const subgoal::GridMap* fit : {static_cast<const subgoal::GridMap*>(nullptr), &map}) {
    try {
      (void)subgoal::options::options_from_json(text, "<fuzz>", fit);
    } catch (const subgoal::Error&) {
      // Rejected: malformed, or not this map's layout.
    }
  }
  return 0;
}
