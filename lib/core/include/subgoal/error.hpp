#pragma once
/// \file error.hpp
/// The library's exception hierarchy. Everything thrown on purpose derives from `subgoal::Error`.

#include <cstdint>
#include <stdexcept>
#include <string>

namespace subgoal {

/// Base of all errors raised by the library on bad input or failed I/O.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A configuration value outside its allowed range; the message names the parameter and the range.
class ConfigError : public Error {
 public:
  ConfigError(std::string parameter, const std::string& message)
      : Error(parameter + ": " + message), parameter_(std::move(parameter)) {}
  /// The offending parameter's name, e.g. "slip".
  const std::string& parameter() const noexcept { return parameter_; }

 private:
  std::string parameter_;
};

/// A malformed map or data file; `what()` reads "file:line:column: message".
class ParseError : public Error {
 public:
  /// The message is "file:line:column: message", or "file: message" when `line` is 0 (the problem
  /// concerns the whole file, e.g. a missing key of a JSON document).
  ParseError(std::string file, int line, int column, const std::string& message)
      : Error(line > 0 ? file + ":" + std::to_string(line) + ":" + std::to_string(column) + ": " + message
                       : file + ": " + message),
        file_(std::move(file)),
        line_(line),
        column_(column) {}
  const std::string& file() const noexcept { return file_; }
  /// 1-based line number (0 when the problem concerns the whole file).
  int line() const noexcept { return line_; }
  /// 1-based column number (0 when the problem concerns the whole line or file).
  int column() const noexcept { return column_; }

 private:
  std::string file_;
  int line_;
  int column_;
};

/// Throws ConfigError unless `lo <= value <= hi`, naming `parameter` and the closed range.
void require_in_range(const char* parameter, double value, double lo, double hi);
/// Throws ConfigError unless `value > 0`.
void require_positive(const char* parameter, double value);
/// Throws ConfigError("seed", ...) when run r's seed `seed + r` (r < runs) would pass 2^64 - 1 and
/// wrap around to a seed another run already has.
void require_run_seeds(std::uint64_t seed, long long runs);

}  // namespace subgoal
