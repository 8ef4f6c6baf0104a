#include "subgoal/experience.hpp"

#include <array>

#include <fmt/format.h>

#include "subgoal/error.hpp"

namespace subgoal {

namespace {
struct KindName {
  ExperienceKind kind;
  std::string_view name;
};
constexpr std::array<KindName, 5> kind_names{{{ExperienceKind::task, "task"},
                                              {ExperienceKind::random_walk, "random-walk"},
                                              {ExperienceKind::random_starts, "random-starts"},
                                              {ExperienceKind::multi_goal, "multi-goal"},
                                              {ExperienceKind::explorer, "explorer"}}};
constexpr std::string_view logged_name = "logged";

std::string known_names() {
  std::string names;
  for (const auto& k : kind_names) names += std::string(k.name) + ", ";
  return names + std::string(logged_name);
}
}  // namespace

std::string_view experience_name(ExperienceKind kind) noexcept {
  for (const auto& k : kind_names)
    if (k.kind == kind) return k.name;
  return "task";
}

void ExperienceProtocol::validate() const {
  multi_goal.validate();
  explorer.validate();
}

const std::vector<ExperienceInfo>& experience_protocols() {
  static const std::vector<ExperienceInfo> rows = {
      {"task", "the SARSA agent learning the map's task (the default; the paper's experiments)", {}},
      {"random-walk", "uniformly random actions; the SARSA learner the sources watch still learns from them", {}},
      {"random-starts", "the task agent, each episode starting in a uniformly random non-goal state", {}},
      {"multi-goal", "the task agent with a new goal every K episodes, from a list drawn at the run's start",
       describe_params(MultiGoalParams{})},
      {"explorer", "the task agent choosing by Q plus a count-based bonus beta / sqrt(1 + N(s, a))",
       describe_params(ExplorerParams{})},
      {std::string(logged_name),
       "a transitions file of any agent: subgoal detect --transitions FILE, Python Source.observe_batch",
       {}},
  };
  return rows;
}

ExperienceProtocol make_experience(std::string_view name, const ParamMap& params) {
  if (name == logged_name)
    throw ConfigError("experience",
                      "'logged' replays a transitions file of your agent: give it to `subgoal detect "
                      "--transitions FILE` or Python's Source.observe_batch (docs/transitions-format.md)");
  ExperienceProtocol protocol;
  const KindName* found = nullptr;
  for (const auto& k : kind_names)
    if (k.name == name) found = &k;
  if (found == nullptr)
    throw ConfigError("experience", fmt::format("unknown protocol '{}'; the protocols: {}", name, known_names()));
  protocol.kind = found->kind;
  const std::string prefix = "experience";
  if (protocol.kind == ExperienceKind::multi_goal) {
    protocol.multi_goal = read_params(protocol.multi_goal, params, prefix);
  } else if (protocol.kind == ExperienceKind::explorer) {
    protocol.explorer = read_params(protocol.explorer, params, prefix);
  } else if (!params.empty()) {
    throw ConfigError(prefix + "." + params.begin()->first,
                      fmt::format("protocol '{}' has no parameters", found->name));
  }
  return protocol;
}

ParamMap experience_params(const ExperienceProtocol& protocol) {
  std::vector<ParamDescriptor> rows;
  if (protocol.kind == ExperienceKind::multi_goal) rows = describe_params(protocol.multi_goal);
  if (protocol.kind == ExperienceKind::explorer) rows = describe_params(protocol.explorer);
  ParamMap out;
  for (const ParamDescriptor& row : rows) out[row.key] = row.default_value;
  return out;
}

}  // namespace subgoal
