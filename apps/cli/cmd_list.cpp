// `subgoal list`: the built-in environments, the registered sources and the schedule presets.
#include <ostream>

#include <fmt/format.h>
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "cli/command.hpp"
#include "cli/common.hpp"
#include "subgoal/benchmark_rooms.hpp"
#include "subgoal/error.hpp"
#include "subgoal/sarsa.hpp"

namespace subgoal::cli {

Command make_list_command() {
  return {"list", "list built-in environments, registered sources and schedule presets",
          [](CLI::App& sub, Streams& io) -> std::function<int()> {
            auto format = std::make_shared<std::string>("table");
            sub.add_option("--format", *format, "table or json")->capture_default_str();
            return [format, &io]() {
              if (*format != "table" && *format != "json")
                throw ConfigError("format", fmt::format("'{}' is not allowed (allowed: table, json)", *format));
              nlohmann::json out = {{"environments", nlohmann::json::array()}, {"sources", nlohmann::json::array()}};
              std::vector<std::vector<std::string>> envs = {
                  {"environment", "alias", "states", "actions", "cap", "doorways", "description"}};
              for (const auto& room : benchmark_rooms()) {
                const GridMap map = load_benchmark_room(room.name);
                envs.push_back({std::string(room.name), std::string(room.alias), std::to_string(map.num_states()),
                                std::to_string(map.num_actions()), std::to_string(map.episode_cap()),
                                std::to_string(map.bottleneck_groups().size()), std::string(room.summary)});
                out["environments"].push_back({{"name", room.name},
                                               {"alias", room.alias},
                                               {"states", map.num_states()},
                                               {"actions", map.num_actions()},
                                               {"cap", map.episode_cap()},
                                               {"doorways", map.bottleneck_groups().size()},
                                               {"summary", room.summary}});
              }
              std::vector<std::vector<std::string>> sources = {{"source", "description"}};
              for (const auto& info : all_sources().entries()) {
                sources.push_back({info.name, info.summary});
                out["sources"].push_back({{"name", info.name}, {"summary", info.summary}});
              }
              std::vector<std::string> presets;
              for (auto p : Schedule::preset_names()) presets.emplace_back(p);
              out["schedules"] = presets;
              if (*format == "json") {
                io.out << out.dump(1) << "\n";
              } else {
                io.out << format_table(envs) << "\n"
                       << format_table(sources) << "\nschedule presets: " << fmt::format("{}", fmt::join(presets, ", "))
                       << "\n";
              }
              return 0;
            };
          }};
}

}  // namespace subgoal::cli
