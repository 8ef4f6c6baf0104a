#pragma once
/// \file parse_number.hpp
/// One number read from a whole piece of text, the rule every reader of the library shares (map
/// files, `--param` values, transition logs, large-map names, CLI lists).

#include <charconv>
#include <optional>
#include <string_view>
#include <system_error>

namespace subgoal {

/// The whole of `text` as a T by std::from_chars (C locale; no leading space or '+', nothing
/// after the number, within T's range), or nothing. Doubles may come back as NaN or infinite
/// ("nan", "inf"): callers that need a finite number check it.
template <class T>
std::optional<T> parse_whole_number(std::string_view text) noexcept {
  T value{};
  const char* last = text.data() + text.size();
  const auto [end, ec] = std::from_chars(text.data(), last, value);
  if (text.empty() || ec != std::errc() || end != last) return std::nullopt;
  return value;
}

}  // namespace subgoal
