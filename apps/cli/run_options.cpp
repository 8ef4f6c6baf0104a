#include "cli/run_options.hpp"

#include <cmath>

#include <fmt/format.h>

#include "cli/common.hpp"
#include "cli/validate.hpp"
#include "subgoal/error.hpp"
#include "subgoal/figures/figure.hpp"

namespace subgoal::cli {

const FlagChoices& schedule_names() {
  static const FlagChoices names(Schedule::preset_names().begin(), Schedule::preset_names().end());
  return names;
}

const FlagChoices& experience_names() {
  static const FlagChoices names = [] {
    FlagChoices out;
    for (const ExperienceInfo& info : experience_protocols()) out.push_back(info.name);
    return out;
  }();
  return names;
}

ExperienceProtocol parse_experience(const std::string& name, const std::vector<std::string>& params,
                                    const std::string& flag) {
  ParamMap map;
  for (const std::string& text : params) {
    const auto eq = text.find('=');
    if (eq == std::string::npos || eq == 0)
      throw ConfigError(flag, fmt::format("'{}' is not of the form KEY=VALUE", escape_for_message(text)));
    if (!map.emplace(text.substr(0, eq), text.substr(eq + 1)).second)
      throw ConfigError(flag, fmt::format("'{}' is given twice", escape_for_message(text.substr(0, eq))));
  }
  return make_experience(name, map);
}

std::string experience_note(const ExperienceProtocol& protocol) {
  if (protocol.kind == ExperienceKind::task) return "";
  std::string note = fmt::format(", experience {}", experience_name(protocol.kind));
  for (const auto& [key, value] : experience_params(protocol)) note += fmt::format(" {}={}", key, value);
  return note;
}

SweepConfig make_sweep(const RunOptions& o, std::vector<std::shared_ptr<const GridMap>> maps,
                       std::vector<std::string> sources, std::vector<double> slips) {
  check_flags(o);
  figures::parse_formats(o.output.figure_format);
  SweepConfig c;
  c.maps = std::move(maps);
  c.sources = std::move(sources);
  c.slips = std::move(slips);
  c.runs = o.runs;
  c.seed = o.seed;
  c.threads = o.output.threads;
  c.run.episodes = o.episodes;
  c.run.max_steps = o.max_steps;
  c.run.sarsa.discount = o.discount;
  c.run.sarsa.schedule = Schedule::preset(o.schedule);
  if (!std::isnan(o.epsilon)) c.run.sarsa.schedule.epsilon0 = o.epsilon;
  if (!std::isnan(o.epsilon_decay)) c.run.sarsa.schedule.epsilon_decay = o.epsilon_decay;
  if (!std::isnan(o.learning_rate)) c.run.sarsa.schedule.learning_rate0 = o.learning_rate;
  if (!std::isnan(o.learning_rate_decay)) c.run.sarsa.schedule.learning_rate_decay = o.learning_rate_decay;
  c.start = o.start == "map" ? StartMode::map_start : StartMode::random_corner;  // a listed choice
  c.run.acting = o.acting == "epsilon-greedy" ? ActingMode::epsilon_greedy : ActingMode::free_energy;
  c.run.experience = parse_experience(o.experience, o.experience_params, "experience-param");
  c.source_params = parse_source_params(o.params, c.sources, all_sources().names());
  c.validate();
  return c;
}

nlohmann::json sweep_to_json(const SweepConfig& c) {
  nlohmann::json maps = nlohmann::json::array();
  for (const auto& m : c.maps) maps.push_back(map_config_json(*m));
  const Schedule& s = c.run.sarsa.schedule;
  nlohmann::json doc = {{"maps", maps},
                        {"sources", c.sources},
                        {"source_params", source_params_json(c.source_params)},
                        {"slips", c.slips},
                        {"runs", c.runs},
                        {"seed", c.seed},
                        {"run_seeds", "seed + r for run r"},
                        {"episodes", c.run.episodes},
                        {"max_steps", c.run.max_steps},
                        {"start", c.start == StartMode::map_start ? "map" : "random-corner"},
                        {"acting", c.run.acting == ActingMode::epsilon_greedy ? "epsilon-greedy" : "free-energy"},
                        {"sarsa",
                         {{"discount", c.run.sarsa.discount},
                          {"epsilon0", s.epsilon0},
                          {"epsilon_decay", s.epsilon_decay},
                          {"min_epsilon", s.min_epsilon},
                          {"learning_rate0", s.learning_rate0},
                          {"learning_rate_decay", s.learning_rate_decay}}}};
  // Absent for `task`, so results of the default protocol are those made before protocols existed.
  if (c.run.experience.kind != ExperienceKind::task)
    doc["experience"] = {{"name", experience_name(c.run.experience.kind)},
                         {"params", experience_params(c.run.experience)}};
  return doc;
}

}  // namespace subgoal::cli
