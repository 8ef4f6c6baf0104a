// libFuzzer harness: the continuous geometry reader of `subgoal continuous --geometry` (JSON, then
// geometry_from_json, then RoomsGeometry::validate). Any input is accepted or rejected with
// subgoal::Error (or a JSON parse error, which the CLI reports as bad input).
#include <cstddef>
#include <cstdint>
#include <string_view>

#include <nlohmann/json.hpp>

#include "cli/cmd_continuous.hpp"
#include "subgoal/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const nlohmann::json doc = nlohmann::json::parse(text, nullptr, false);
  if (doc.is_discarded()) return 0;
  try {
    const subgoal::continuous::RoomsGeometry geometry = subgoal::cli::geometry_from_json(doc);
    geometry.validate(0.05);
    (void)subgoal::cli::geometry_to_json(geometry).dump();
  } catch (const subgoal::Error&) {
  }
  return 0;
}
