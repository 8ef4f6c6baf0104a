#include "cli/flag_table.hpp"

#include <cmath>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <CLI/CLI.hpp>

#include "subgoal/error.hpp"

namespace subgoal::cli {

namespace {

std::string flag_name(std::string_view key) { return "--" + std::string(key); }

std::string group_title(FlagGroup group) { return group == FlagGroup::run ? "Run" : "Output"; }

std::string names_text(const FlagChoices& names) { return fmt::format("{}", fmt::join(names, ", ")); }

/// The help line `--help` prints: the listing's help and what the flag allows.
std::string help_line(std::string_view help, const std::string& allowed) {
  return allowed.empty() ? std::string(help) : fmt::format("{}; allowed: {}", help, allowed);
}

CLI::Option* finish(CLI::Option* option, FlagGroup group, bool show_default) {
  option->group(group_title(group));
  if (show_default) option->capture_default_str();
  return option;
}

}  // namespace

// --- FlagAdder ---------------------------------------------------------------------------------

void FlagAdder::real(std::string_view key, double& member, ParamRange range, std::string_view help) {
  finish(app_.add_option(flag_name(key), member, help_line(help, range.text())), group_, true);
}

void FlagAdder::optional_real(std::string_view key, double& member, ParamRange range, std::string_view help) {
  finish(app_.add_option(flag_name(key), member, help_line(help, range.text())), group_, false);
}

void FlagAdder::integer(std::string_view key, int& member, ParamRange range, std::string_view help) {
  finish(app_.add_option(flag_name(key), member, help_line(help, range.text(true))), group_, true);
}

void FlagAdder::seed(std::string_view key, std::uint64_t& member, std::string_view help) {
  finish(app_.add_option(flag_name(key), member, help_line(help, "[0, 2^64 - 1]")), group_, true);
}

void FlagAdder::text(std::string_view key, std::string& member, std::string_view help) {
  finish(app_.add_option(flag_name(key), member, std::string(help)), group_, !member.empty());
}

void FlagAdder::choice(std::string_view key, std::string& member, const FlagChoices& names, std::string_view help) {
  finish(app_.add_option(flag_name(key), member, help_line(help, names_text(names))), group_, !member.empty());
}

void FlagAdder::texts(std::string_view key, std::vector<std::string>& member, std::string_view help) {
  finish(app_.add_option(flag_name(key), member, std::string(help)), group_, false);
}

void FlagAdder::flag(std::string_view key, bool& member, std::string_view help) {
  app_.add_flag(flag_name(key), member, std::string(help))->group(group_title(group_));
}

void FlagAdder::boolean(std::string_view key, bool& member, std::string_view help) {
  finish(app_.add_option(flag_name(key), member, help_line(help, "true, false")), group_, true);
}

// --- FlagChecker -------------------------------------------------------------------------------

void FlagChecker::real(std::string_view key, const double& member, ParamRange range, std::string_view) const {
  if (!range.contains(member))
    throw ConfigError(std::string(key),
                      fmt::format("{} is outside the allowed range {}", format_param_real(member), range.text()));
}

void FlagChecker::optional_real(std::string_view key, const double& member, ParamRange range,
                                std::string_view help) const {
  if (!std::isnan(member)) real(key, member, range, help);
}

void FlagChecker::integer(std::string_view key, const int& member, ParamRange range, std::string_view) const {
  if (!range.contains(member))
    throw ConfigError(std::string(key), fmt::format("{} is outside the allowed range {}", member, range.text(true)));
}

void FlagChecker::choice(std::string_view key, const std::string& member, const FlagChoices& names,
                         std::string_view) const {
  for (std::string_view name : names)
    if (name == member) return;
  throw ConfigError(std::string(key), fmt::format("'{}' is not allowed; choose one of: {}", member, names_text(names)));
}

// --- FlagDescriber -----------------------------------------------------------------------------

FlagDescriptor& FlagDescriber::add(std::string_view key, std::string_view kind, std::string value, std::string allowed,
                                   std::string_view help) {
  FlagDescriptor d;
  d.param.key = std::string(key);
  d.kind = std::string(kind);
  d.param.kind = kind == "real"                          ? ParamKind::real
                 : kind == "integer" || kind == "seed"   ? ParamKind::integer
                 : kind == "switch" || kind == "boolean" ? ParamKind::boolean
                                                         : ParamKind::enumeration;
  d.param.default_value = std::move(value);
  d.param.allowed = std::move(allowed);
  d.param.help = std::string(help);
  d.group = group_;
  rows.push_back(std::move(d));
  return rows.back();
}

void FlagDescriber::real(std::string_view key, const double& member, ParamRange range, std::string_view help) {
  add(key, "real", format_param_real(member), range.text(), help).param.range = range;
}

void FlagDescriber::optional_real(std::string_view key, const double& member, ParamRange range, std::string_view help) {
  add(key, "real", std::isnan(member) ? "the preset's" : format_param_real(member), range.text(), help).param.range =
      range;
}

void FlagDescriber::integer(std::string_view key, const int& member, ParamRange range, std::string_view help) {
  add(key, "integer", std::to_string(member), range.text(true), help).param.range = range;
}

void FlagDescriber::seed(std::string_view key, const std::uint64_t& member, std::string_view help) {
  add(key, "seed", std::to_string(member), "[0, 2^64 - 1]", help).param.range =
      ParamRange::closed(0, 18446744073709551615.0);
}

void FlagDescriber::text(std::string_view key, const std::string& member, std::string_view help) {
  add(key, "text", member, "text", help);
}

void FlagDescriber::choice(std::string_view key, const std::string& member, const FlagChoices& names,
                           std::string_view help) {
  FlagDescriptor& d = add(key, "choice", member, names_text(names), help);
  for (std::string_view name : names) d.param.names.emplace_back(name);
}

void FlagDescriber::texts(std::string_view key, const std::vector<std::string>& member, std::string_view help) {
  add(key, "text", fmt::format("{}", fmt::join(member, " ")), "text", help).repeatable = true;
}

void FlagDescriber::flag(std::string_view key, const bool& member, std::string_view help) {
  add(key, "switch", member ? "on" : "off", "switch", help).is_switch = true;
}

void FlagDescriber::boolean(std::string_view key, const bool& member, std::string_view help) {
  add(key, "boolean", member ? "true" : "false", "true, false", help);
}

void FlagFingerprint::put(std::string_view key, const double& value) {
  if (group_ == FlagGroup::run) values[std::string(key)] = std::isnan(value) ? nlohmann::json() : nlohmann::json(value);
}

// --- renderings --------------------------------------------------------------------------------

namespace {
std::string shape(const FlagDescriptor& d) {
  if (d.is_switch) return flag_name(d.param.key);
  const std::string value = d.kind == "real" ? "X" : d.kind == "integer" || d.kind == "seed" ? "N" : "TEXT";
  return fmt::format("{} {}{}", flag_name(d.param.key), value, d.repeatable ? " (repeatable)" : "");
}
}  // namespace

std::string flag_table_markdown(const std::vector<FlagDescriptor>& rows) {
  std::string out = "| flag | default | allowed | meaning |\n|---|---|---|---|\n";
  for (const FlagDescriptor& d : rows) {
    std::string meaning;
    for (char c : d.param.help) meaning += c == '|' ? std::string("\\|") : std::string(1, c);
    if (d.group == FlagGroup::output) meaning += " (output flag)";
    const std::string value = d.param.default_value.empty() ? "" : fmt::format("`{}`", d.param.default_value);
    out += fmt::format("| `{}` | {} | {} | {} |\n", shape(d), value, d.param.allowed, meaning);
  }
  return out;
}

std::string flag_table_text(const std::vector<FlagDescriptor>& rows) {
  std::size_t width = 0;
  for (const FlagDescriptor& d : rows) width = std::max(width, shape(d).size());
  std::string out;
  for (const FlagDescriptor& d : rows)
    out += fmt::format("  {:<{}}  {}; default {}; allowed {}\n", shape(d), width, d.param.help,
                       d.param.default_value.empty() ? "none" : d.param.default_value, d.param.allowed);
  return out;
}

nlohmann::json flag_table_json(const std::vector<FlagDescriptor>& rows) {
  nlohmann::json out = nlohmann::json::array();
  for (const FlagDescriptor& d : rows)
    out.push_back({{"flag", flag_name(d.param.key)},
                   {"kind", d.kind},
                   {"default", d.param.default_value},
                   {"allowed", d.param.allowed},
                   {"help", d.param.help},
                   {"group", d.group == FlagGroup::run ? "run" : "output"},
                   {"repeatable", d.repeatable}});
  return out;
}

}  // namespace subgoal::cli
