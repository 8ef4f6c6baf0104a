#include "cli/validate.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <set>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <CLI/CLI.hpp>

#include "subgoal/error.hpp"
#include "subgoal/io.hpp"
#include "subgoal/parse_number.hpp"

namespace subgoal::cli {

namespace {

/// The length of the valid UTF-8 sequence starting at `text[i]`, or 0 when it is not one.
std::size_t utf8_length(std::string_view text, std::size_t i) {
  const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(text[k]); };
  const unsigned char b = byte(i);
  std::size_t n = 0;
  std::uint32_t code = 0;
  if (b >= 0xC2 && b <= 0xDF) {
    n = 2;
    code = b & 0x1Fu;
  } else if (b >= 0xE0 && b <= 0xEF) {
    n = 3;
    code = b & 0x0Fu;
  } else if (b >= 0xF0 && b <= 0xF4) {
    n = 4;
    code = b & 0x07u;
  } else {
    return 0;
  }
  if (i + n > text.size()) return 0;
  for (std::size_t k = 1; k < n; ++k) {
    if ((byte(i + k) & 0xC0u) != 0x80u) return 0;
    code = (code << 6) | (byte(i + k) & 0x3Fu);
  }
  // Overlong forms, surrogates and values above U+10FFFF are not valid UTF-8.
  if ((n == 3 && code < 0x800) || (n == 4 && (code < 0x10000 || code > 0x10FFFF)) || (code >= 0xD800 && code <= 0xDFFF))
    return 0;
  // C1 controls and the byte-order mark are valid but invisible: escape them too.
  if ((code >= 0x80 && code <= 0x9F) || code == 0xFEFF) return 0;
  return n;
}

std::uint32_t fnv1a(std::string_view text) {
  std::uint32_t h = 2166136261u;
  for (const char c : text) {
    h ^= static_cast<unsigned char>(c);
    h *= 16777619u;
  }
  return h;
}

bool safe_file_char(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' || c == '_' || c == '-';
}

}  // namespace

std::string escape_for_message(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (std::size_t i = 0; i < text.size();) {
    const auto b = static_cast<unsigned char>(text[i]);
    if (b >= 0x20 && b < 0x7F) {
      out += text[i++];
      continue;
    }
    if (b >= 0x80) {
      const std::size_t n = utf8_length(text, i);
      if (n > 0) {
        out.append(text.substr(i, n));
        i += n;
        continue;
      }
    }
    out += fmt::format("\\x{:02X}", b);
    ++i;
  }
  return out;
}

std::string file_stem(std::string_view name) {
  std::string stem;
  for (const char c : name) stem += safe_file_char(c) ? c : '_';
  if (!stem.empty() && stem.front() == '.') stem.front() = '_';
  const bool changed = stem != name || stem.empty();
  if (stem.size() > max_file_stem_length) stem.resize(max_file_stem_length);
  if (changed || stem.size() < name.size()) stem += fmt::format("-{:08x}", fnv1a(name));
  return stem;
}

std::vector<std::string> unique_file_stems(const std::vector<std::string>& names) {
  std::vector<std::string> stems;
  std::set<std::string> used;
  for (const std::string& name : names) {
    const std::string base = file_stem(name);
    std::string stem = base;
    for (int k = 2; used.count(stem) > 0; ++k) stem = fmt::format("{}-{}", base, k);
    used.insert(stem);
    stems.push_back(stem);
  }
  return stems;
}

std::shared_ptr<const GridMap> load_map_file(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (ec || !fs::exists(status))
    throw ConfigError("map", fmt::format("'{}' does not exist{}", path, ec ? ": " + ec.message() : ""));
  if (fs::is_directory(status)) throw ConfigError("map", fmt::format("'{}' is a directory, not a map file", path));
  std::string text;
  try {
    text = read_file(path);
  } catch (const ParseError&) {
    throw;
  } catch (const Error& e) {
    throw ConfigError("map", e.what());
  }
  return std::make_shared<const GridMap>(GridMap::parse(text, path));
}

void check_map_names(const std::vector<std::shared_ptr<const GridMap>>& maps) {
  for (std::size_t i = 0; i < maps.size(); ++i) {
    const std::string& name = maps[i]->name();
    if (name.size() > max_map_name_length)
      throw ConfigError("map", fmt::format("the map name '{}...' has {} characters (allowed: at most {})",
                                           escape_for_message(name.substr(0, 40)), name.size(), max_map_name_length));
    for (const char c : name)
      if (static_cast<unsigned char>(c) < 0x20 || c == 0x7F)
        throw ConfigError("map", fmt::format("the map name '{}' contains a control character (not allowed)",
                                             escape_for_message(name)));
    for (std::size_t j = 0; j < i; ++j)
      if (maps[j]->name() == name)
        throw ConfigError("map", fmt::format("two maps are named '{}' (maps {} and {}); their results could not be "
                                             "told apart: give each map file its own `name` line",
                                             name, j + 1, i + 1));
  }
}

SourceParams parse_source_params(const std::vector<std::string>& settings, const std::vector<std::string>& selected,
                                 const std::vector<std::string>& registered) {
  SourceParams out;
  for (const std::string& text : settings) {
    const auto eq = text.find('=');
    if (eq == std::string::npos || eq == 0)
      throw ConfigError("param", fmt::format("'{}' is not of the form SOURCE.KEY=VALUE", escape_for_message(text)));
    std::string key = text.substr(0, eq);
    std::string source;
    // A key may itself not contain '.', so the longest source-name prefix before a '.' selects the source.
    for (const std::string& s : selected)
      if (key.size() > s.size() + 1 && key.compare(0, s.size(), s) == 0 && key[s.size()] == '.' &&
          s.size() > source.size())
        source = s;
    if (source.empty()) {
      // A registered source's prefix that is not selected is a mistake, not a key of the selected source.
      for (const std::string& s : registered)
        if (key.size() > s.size() + 1 && key.compare(0, s.size(), s) == 0 && key[s.size()] == '.')
          throw ConfigError("param", fmt::format("'{}' sets a parameter of '{}', which is not selected (selected: {})",
                                                 escape_for_message(text), s, fmt::join(selected, ", ")));
      if (selected.size() != 1)
        throw ConfigError("param", fmt::format("'{}': name the source (SOURCE.KEY=VALUE) when several sources run",
                                               escape_for_message(text)));
      source = selected.front();
    } else {
      key = key.substr(source.size() + 1);
    }
    auto& params = out[source];
    if (params.count(key) > 0)
      throw ConfigError("param", fmt::format("'{}.{}' is set twice (each parameter may be given once)", source,
                                             escape_for_message(key)));
    params[key] = text.substr(eq + 1);
  }
  return out;
}

void require_unique_reals(const std::string& parameter, const std::vector<double>& values) {
  for (std::size_t i = 0; i < values.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (values[i] == values[j])
        throw ConfigError(parameter, fmt::format("{:g} is listed twice (each value may appear once)", values[i]));
}

void add_strict_value_checks(CLI::App& app) {
  // Every number on the command line is read by the one whole-text decimal rule of the library's
  // readers (parse_whole_number, as --slips, --param and map files): no octal (010), hex (0x10,
  // 0x1p-2), '+' or surrounding spaces, nothing out of the type's range. Integers are handed on to
  // CLI11 in canonical decimal, since its own conversion reads a leading 0 as octal.
  const CLI::Validator non_empty(
      [](std::string& value) { return value.empty() ? std::string("an empty value is not allowed") : std::string(); },
      "", "NONEMPTY");
  const CLI::Validator finite(
      [](std::string& value) {
        const auto v = parse_whole_number<double>(value);
        if (!v)
          return fmt::format("'{}' is not a number (decimal digits, within a double's range)",
                             escape_for_message(value));
        if (!std::isfinite(*v)) return fmt::format("'{}' is not a finite number", escape_for_message(value));
        return std::string();
      },
      "", "FINITE");
  const CLI::Validator decimal_integer(
      [](std::string& value) {
        const auto v = parse_whole_number<long long>(value);
        if (!v)
          return fmt::format("'{}' is not an integer (decimal digits, within [-2^63, 2^63 - 1])",
                             escape_for_message(value));
        value = std::to_string(*v);
        return std::string();
      },
      "", "INTEGER");
  const CLI::Validator non_negative_integer(
      [](std::string& value) {
        const auto v = parse_whole_number<unsigned long long>(value);
        if (!v || value.front() == '-')
          return fmt::format("'{}' is not a non-negative integer (decimal digits, at most 2^64 - 1)",
                             escape_for_message(value));
        value = std::to_string(*v);
        return std::string();
      },
      "", "NONNEGATIVE");
  for (CLI::Option* option : app.get_options()) {
    if (option->get_expected_max() == 0) continue;  // a flag
    const std::string type = option->get_type_name();
    if (type == "FLOAT")
      option->check(finite);
    else if (type == "UINT")
      option->transform(non_negative_integer);
    else if (type == "INT")
      option->transform(decimal_integer);
    else
      option->check(non_empty);
  }
  for (CLI::App* sub : app.get_subcommands({})) add_strict_value_checks(*sub);
}

}  // namespace subgoal::cli
