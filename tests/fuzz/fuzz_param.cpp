// libFuzzer harness: `--param` values. Each input line is one setting (SOURCE.KEY=VALUE or
// KEY=VALUE); the settings are split by source as the CLI does and every selected source is created
// with them on a small map, which reads and range-checks every value. Anything malformed must be a
// subgoal::Error (exit code 2 in the CLI), never a crash.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "cli/common.hpp"
#include "cli/validate.hpp"
#include "subgoal/benchmark_rooms.hpp"
#include "subgoal/error.hpp"
#include "subgoal/experiment.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const auto map = std::make_shared<const subgoal::GridMap>(subgoal::load_benchmark_room("two-rooms"));
  static const std::vector<std::string> registered = [] {
    std::vector<std::string> names;
    for (const auto& e : subgoal::cli::all_sources().entries()) names.push_back(e.name);
    return names;
  }();
  std::string_view text(reinterpret_cast<const char*>(data), size);
  if (text.empty()) return 0;
  // The first byte selects one or two sources; the rest are the settings, one per line.
  const auto pick = static_cast<unsigned char>(text.front());
  text.remove_prefix(1);
  std::vector<std::string> selected = {registered[pick % registered.size()]};
  if (pick & 0x80u) {
    const std::string& second = registered[(pick / 7) % registered.size()];
    if (second != selected.front()) selected.push_back(second);
  }
  std::vector<std::string> settings;
  while (!text.empty() && settings.size() < 16) {
    const auto end = text.find('\n');
    settings.emplace_back(text.substr(0, end));
    text.remove_prefix(end == std::string_view::npos ? text.size() : end + 1);
  }
  try {
    const subgoal::SourceParams params = subgoal::cli::parse_source_params(settings, selected, registered);
    const std::shared_ptr<const subgoal::GridMap> maps[1] = {map};
    subgoal::check_source_selection(subgoal::cli::all_sources(), maps, selected, params, 1);
  } catch (const subgoal::Error&) {
  }
  return 0;
}
