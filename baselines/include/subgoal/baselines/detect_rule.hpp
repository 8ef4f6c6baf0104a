#pragma once
/// \file detect_rule.hpp
/// How a source whose natural output is a set of states (a cut, the extremes of an eigenvector,
/// random cells) turns into subgoals: its own set, or the shared Otsu + NMS over its score map.

#include <array>
#include <string_view>

#include "subgoal/param_table.hpp"

namespace subgoal::baselines {

/// The `detect` parameter of the set-valued sources.
enum class DetectRule {
  native,       ///< `detect=native`: the source's own set of states (see each reference page)
  postprocess,  ///< `detect=postprocess`: Otsu + NMS over scores(), as for every other source
};

/// The names of the `detect` parameter.
inline constexpr std::array<ParamChoice<DetectRule>, 2> detect_rule_choices{
    {{"native", DetectRule::native}, {"postprocess", DetectRule::postprocess}}};

}  // namespace subgoal::baselines
