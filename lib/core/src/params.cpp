#include "subgoal/params.hpp"

#include <fmt/format.h>

#include "subgoal/error.hpp"

namespace subgoal {

void parse_param(std::string_view text, ParamMap& into) {
  const auto eq = text.find('=');
  if (eq == std::string_view::npos || eq == 0)
    throw ConfigError("param", fmt::format("'{}' is not of the form key=value", text));
  into[std::string(text.substr(0, eq))] = std::string(text.substr(eq + 1));
}

}  // namespace subgoal
