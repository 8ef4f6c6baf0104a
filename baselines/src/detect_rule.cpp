#include "subgoal/baselines/detect_rule.hpp"

#include <array>
#include <string>

namespace subgoal::baselines {

DetectRule read_detect_rule(ParamReader& reader, DetectRule fallback) {
  static constexpr std::array<std::string_view, 2> choices{"native", "postprocess"};
  const std::string value = reader.choice("detect", fallback == DetectRule::native ? "native" : "postprocess", choices);
  return value == "native" ? DetectRule::native : DetectRule::postprocess;
}

}  // namespace subgoal::baselines
