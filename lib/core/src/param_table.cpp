#include "subgoal/param_table.hpp"

#include <optional>

#include <fmt/ranges.h>

#include "subgoal/parse_number.hpp"

namespace subgoal {

namespace {

std::string format_end(double value, bool integral) {
  return integral ? fmt::format("{}", static_cast<long long>(value)) : format_param_real(value);
}

}  // namespace

std::string ParamRange::text(bool integral) const {
  return fmt::format("{}{}, {}{}", lo_open ? '(' : '[', format_end(lo, integral), format_end(hi, integral),
                     hi_open ? ')' : ']');
}

std::string_view param_kind_name(ParamKind kind) noexcept {
  switch (kind) {
    case ParamKind::real:
      return "real";
    case ParamKind::integer:
      return "integer";
    case ParamKind::boolean:
      return "boolean";
    case ParamKind::enumeration:
      return "enumeration";
  }
  return "?";
}

std::string format_param_real(double value) { return fmt::format("{}", value); }

const std::string* ParamTableReader::find(std::string_view key) {
  known_.emplace(key);
  const auto it = params_.find(key);
  return it == params_.end() ? nullptr : &it->second;
}

void ParamTableReader::real(std::string_view key, double& member, ParamRange range, std::string_view,
                            std::string_view) {
  const std::string* text = find(key);
  if (!text) return;
  const std::optional<double> parsed = parse_whole_number<double>(*text);
  const std::string name = fmt::format("{}.{}", prefix_, key);
  if (!parsed || !std::isfinite(*parsed))
    throw ConfigError(name, fmt::format("'{}' is not a number; allowed range {}", *text, range.text()));
  const double value = *parsed;
  if (!range.contains(value))
    throw ConfigError(name, fmt::format("{} is outside the allowed range {}", value, range.text()));
  member = value;
}

void ParamTableReader::integer(std::string_view key, int& member, ParamRange range, std::string_view,
                               std::string_view) {
  const std::string* text = find(key);
  if (!text) return;
  const std::optional<int> parsed = parse_whole_number<int>(*text);
  const std::string name = fmt::format("{}.{}", prefix_, key);
  if (!parsed)
    throw ConfigError(name, fmt::format("'{}' is not an integer; allowed range {}", *text, range.text(true)));
  const int value = *parsed;
  if (!range.contains(value))
    throw ConfigError(name, fmt::format("{} is outside the allowed range {}", value, range.text(true)));
  member = value;
}

void ParamTableReader::boolean(std::string_view key, bool& member, std::string_view, std::string_view) {
  const std::string* text = find(key);
  if (!text) return;
  if (*text == "true" || *text == "1" || *text == "yes") {
    member = true;
  } else if (*text == "false" || *text == "0" || *text == "no") {
    member = false;
  } else {
    throw ConfigError(fmt::format("{}.{}", prefix_, key),
                      fmt::format("'{}' is not a boolean; allowed: true, false", *text));
  }
}

void ParamTableReader::throw_not_allowed(std::string_view key, const std::string& text,
                                         const std::vector<std::string_view>& names) const {
  throw ConfigError(fmt::format("{}.{}", prefix_, key),
                    fmt::format("'{}' is not allowed; choose one of: {}", text, fmt::join(names, ", ")));
}

void ParamTableReader::finish() const {
  for (const auto& [key, value] : params_) {
    if (!known_.contains(key)) {
      throw ConfigError(fmt::format("{}.{}", prefix_, key),
                        fmt::format("unknown parameter (known: {})", fmt::join(known_, ", ")));
    }
  }
}

void ParamTableChecker::real(std::string_view key, const double& member, ParamRange range, std::string_view,
                             std::string_view) const {
  if (!range.contains(member))
    throw ConfigError(std::string(key), fmt::format("{} is outside the allowed range {}", member, range.text()));
}

void ParamTableChecker::integer(std::string_view key, const int& member, ParamRange range, std::string_view,
                                std::string_view) const {
  if (!range.contains(member))
    throw ConfigError(std::string(key), fmt::format("{} is outside the allowed range {}", member, range.text(true)));
}

void ParamTableDescriber::real(std::string_view key, const double& member, ParamRange range, std::string_view help,
                               std::string_view equation) {
  rows.push_back({std::string(key),
                  ParamKind::real,
                  format_param_real(member),
                  range.text(),
                  std::string(help),
                  std::string(equation),
                  range,
                  {}});
}

void ParamTableDescriber::integer(std::string_view key, const int& member, ParamRange range, std::string_view help,
                                  std::string_view equation) {
  rows.push_back({std::string(key),
                  ParamKind::integer,
                  std::to_string(member),
                  range.text(true),
                  std::string(help),
                  std::string(equation),
                  range,
                  {}});
}

void ParamTableDescriber::boolean(std::string_view key, const bool& member, std::string_view help,
                                  std::string_view equation) {
  rows.push_back({std::string(key),
                  ParamKind::boolean,
                  member ? "true" : "false",
                  "true, false",
                  std::string(help),
                  std::string(equation),
                  {},
                  {"true", "false"}});
}

std::string param_table_markdown(const std::vector<ParamDescriptor>& rows) {
  std::string out = "| key | default | allowed | meaning |\n|---|---|---|---|\n";
  for (const ParamDescriptor& d : rows) {
    std::string meaning;
    for (char c : d.help) meaning += c == '|' ? std::string("\\|") : std::string(1, c);  // a cell cannot hold a bare |
    if (!d.equation.empty()) meaning += fmt::format(" ({})", d.equation);
    out += fmt::format("| `{}` | `{}` | {} | {} |\n", d.key, d.default_value, d.allowed, meaning);
  }
  return out;
}

std::string param_table_text(const std::vector<ParamDescriptor>& rows) {
  std::size_t width = 0;
  for (const ParamDescriptor& d : rows) width = std::max(width, d.key.size() + 1 + d.default_value.size());
  std::string out;
  for (const ParamDescriptor& d : rows) {
    const std::string setting = d.key + "=" + d.default_value;
    out += fmt::format("  {:<{}}  {} {}: {}{}\n", setting, width, param_kind_name(d.kind), d.allowed, d.help,
                       d.equation.empty() ? "" : fmt::format(" ({})", d.equation));
  }
  return out;
}

}  // namespace subgoal
