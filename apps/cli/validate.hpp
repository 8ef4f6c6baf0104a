#pragma once
/// \file validate.hpp
/// Input validation shared by every subcommand, run before any work (docs/cli-errors.md): strict
/// numbers (finite, non-empty, no negative unsigned values), map files read with every failure
/// reported as bad input (exit code 2), map names limited and turned into safe, unique file
/// names, `--param` settings split by source with repeats and unselected sources rejected, and
/// messages with control bytes escaped.

#include <cstddef>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "subgoal/experiment.hpp"
#include "subgoal/grid_map.hpp"

namespace CLI {
class App;
}

namespace subgoal::cli {

/// The longest map name the CLI accepts (names go into titles, tables and file names).
inline constexpr std::size_t max_map_name_length = 200;
/// The longest file-name stem derived from a name (the rest is replaced by a short hash).
inline constexpr std::size_t max_file_stem_length = 80;

/// `text` with every byte that would garble a terminal or a log escaped as `\xNN`: C0 controls
/// (NUL, CR, tab, ESC, ...), DEL, C1 controls, the byte-order mark U+FEFF and invalid UTF-8.
/// Printable ASCII and valid UTF-8 pass unchanged.
std::string escape_for_message(std::string_view text);

/// A file-name stem for `name` made only of [A-Za-z0-9._-] (other bytes become '_', a leading '.'
/// becomes '_', so "../x" cannot leave the folder or hide a file), at most max_file_stem_length
/// bytes. A name that had to be changed or shortened gets "-" and 8 hex digits of its hash, so two
/// different names never share a stem by accident.
std::string file_stem(std::string_view name);

/// file_stem of each name, made unique by appending "-2", "-3", ... to later repeats.
std::vector<std::string> unique_file_stems(const std::vector<std::string>& names);

/// Reads and parses a map file for `--map`: a missing, unreadable or directory path is a
/// ConfigError("map", ...), a malformed map a ParseError; both mean exit code 2.
std::shared_ptr<const GridMap> load_map_file(const std::string& path);

/// Checks the maps of one command: each name at most max_map_name_length bytes without control
/// characters, and no two maps with the same name (they could not be told apart in the results).
void check_map_names(const std::vector<std::shared_ptr<const GridMap>>& maps);

/// Splits `--param` settings by source. `SOURCE.KEY=VALUE` selects the longest selected source
/// name followed by '.'; plain `KEY=VALUE` needs exactly one selected source. Rejected with
/// ConfigError("param", ...): a malformed setting, a setting naming a registered source that is not
/// selected, and a key set twice.
SourceParams parse_source_params(const std::vector<std::string>& settings, const std::vector<std::string>& selected,
                                 const std::vector<std::string>& registered);

/// Throws ConfigError(parameter) when `values` has a repeated entry (reported as `label(value)`).
void require_unique_reals(const std::string& parameter, const std::vector<double>& values);

/// Adds strict value checks to every option of `app` and its subcommands: real options must be
/// finite numbers, unsigned options must not be negative, and no option value may be empty.
/// Violations surface as CLI11 validation errors (exit code 2).
void add_strict_value_checks(CLI::App& app);

}  // namespace subgoal::cli
