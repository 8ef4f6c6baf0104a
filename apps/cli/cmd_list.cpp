// `subgoal list`: the built-in environments, the generated map families (their name syntax), the
// registered sources, the experience protocols and the schedule presets;
// `subgoal list --params SOURCE`: a source's parameter table (generated from its config's table);
// `subgoal list --flags COMMAND`: a command's flag table (generated from its listing).
#include <ostream>

#include <fmt/format.h>
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "cli/command.hpp"
#include "cli/common.hpp"
#include "subgoal/benchmark_rooms.hpp"
#include "subgoal/error.hpp"
#include "subgoal/experience.hpp"
#include "subgoal/param_table.hpp"
#include "subgoal/sarsa.hpp"

namespace subgoal::cli {

namespace {

/// `subgoal list --params SOURCE`: the table as text, JSON or Markdown (docs/sources/*.md embed it).
int list_parameters(const std::string& source, const std::string& format, Streams& io) {
  const SourceInfo& info = all_sources().find(source);
  if (!info.parameters) throw ConfigError("params", fmt::format("source '{}' has no parameter table", source));
  const std::vector<ParamDescriptor> rows = info.parameters();
  if (format == "markdown") {
    io.out << param_table_markdown(rows);
  } else if (format == "json") {
    nlohmann::json out = nlohmann::json::array();
    for (const ParamDescriptor& d : rows)
      out.push_back({{"key", d.key},
                     {"kind", param_kind_name(d.kind)},
                     {"default", d.default_value},
                     {"allowed", d.allowed},
                     {"help", d.help},
                     {"equation", d.equation}});
    io.out << out.dump(1) << "\n";
  } else {
    io.out << fmt::format("parameters of {} (--param {}.KEY=VALUE; shown with their defaults):\n", source, source)
           << param_table_text(rows);
  }
  return 0;
}

/// `subgoal list --flags COMMAND`: the listing as text, JSON or Markdown (docs/commands.md embeds it).
int list_flags(const std::string& name, const std::string& format, Streams& io) {
  std::string names;
  for (const Command& command : commands()) {
    if (command.name == name && command.flags) {
      const std::vector<FlagDescriptor> rows = command.flags();
      if (format == "markdown")
        io.out << flag_table_markdown(rows);
      else if (format == "json")
        io.out << flag_table_json(rows).dump(1) << "\n";
      else
        io.out << fmt::format("flags of subgoal {} (shown with their defaults):\n", name) << flag_table_text(rows);
      return 0;
    }
    if (command.flags) names += (names.empty() ? "" : ", ") + command.name;
  }
  throw ConfigError("flags", fmt::format("'{}' is not a command with flags; choose one of: {}", name, names));
}

}  // namespace

Command make_list_command() {
  return {
      "list",
      "list built-in environments, generated map families, registered sources, experience protocols and schedule "
      "presets",
      [](CLI::App& sub, Streams& io) -> std::function<int()> {
        auto format = std::make_shared<std::string>("table");
        auto params = std::make_shared<std::string>();
        auto flags = std::make_shared<std::string>();
        sub.add_option("--format", *format, "table or json (with --params or --flags also markdown)")
            ->capture_default_str();
        sub.add_option("--params", *params, "list the parameters of this source (keys, defaults, ranges)");
        sub.add_option("--flags", *flags, "list the flags of this command (defaults, ranges, meaning)");
        return [format, params, flags, &io]() {
          if (!params->empty() && !flags->empty())
            throw ConfigError("flags", "--params and --flags list different tables: give one");
          if (!flags->empty()) {
            if (*format != "table" && *format != "json" && *format != "markdown")
              throw ConfigError("format", fmt::format("'{}' is not allowed (allowed: table, json, markdown)", *format));
            return list_flags(*flags, *format, io);
          }
          if (!params->empty()) {
            if (*format != "table" && *format != "json" && *format != "markdown")
              throw ConfigError("format", fmt::format("'{}' is not allowed (allowed: table, json, markdown)", *format));
            return list_parameters(*params, *format, io);
          }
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
          // Maps made by name: the same names `detect --env` and `compare --envs` / `train --envs` accept.
          std::vector<std::vector<std::string>> generated = {{"generated map", "accepted by", "description"}};
          out["generated_maps"] = nlohmann::json::array();
          for (const GeneratedMapFamily& family : generated_map_families()) {
            const char* accepted = family.one_map ? "--env, --envs" : "--envs";
            generated.push_back({std::string(family.syntax), accepted, std::string(family.summary)});
            out["generated_maps"].push_back({{"syntax", family.syntax},
                                             {"accepted_by", family.one_map ? nlohmann::json::array({"--env", "--envs"})
                                                                            : nlohmann::json::array({"--envs"})},
                                             {"summary", family.summary}});
          }
          std::vector<std::vector<std::string>> sources = {{"source", "description"}};
          for (const auto& info : all_sources().entries()) {
            sources.push_back({info.name, info.summary});
            out["sources"].push_back({{"name", info.name}, {"summary", info.summary}});
          }
          // The experience protocols with their parameters (KEY=DEFAULT), from their tables.
          std::vector<std::vector<std::string>> protocols = {{"experience", "parameters", "description"}};
          out["experience_protocols"] = nlohmann::json::array();
          for (const ExperienceInfo& info : experience_protocols()) {
            std::vector<std::string> keys;
            nlohmann::json table = nlohmann::json::array();
            for (const ParamDescriptor& d : info.parameters) {
              keys.push_back(d.key + "=" + d.default_value);
              table.push_back({{"key", d.key}, {"default", d.default_value}, {"allowed", d.allowed}, {"help", d.help}});
            }
            protocols.push_back(
                {info.name, keys.empty() ? "-" : fmt::format("{}", fmt::join(keys, " ")), info.summary});
            out["experience_protocols"].push_back(
                {{"name", info.name}, {"summary", info.summary}, {"parameters", table}});
          }
          std::vector<std::string> presets;
          for (auto p : Schedule::preset_names()) presets.emplace_back(p);
          out["schedules"] = presets;
          if (*format == "json") {
            io.out << out.dump(1) << "\n";
          } else {
            io.out << format_table(envs) << "\n"
                   << format_table(generated) << "\n"
                   << format_table(sources) << "\n"
                   << format_table(protocols) << "\nschedule presets: " << fmt::format("{}", fmt::join(presets, ", "))
                   << "\n";
          }
          return 0;
        };
      },
      {},
      {}};
}

}  // namespace subgoal::cli
