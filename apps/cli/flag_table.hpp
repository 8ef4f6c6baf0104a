#pragma once
/// \file flag_table.hpp
/// One listing per command, as source configs have one per source (subgoal/param_table.hpp). A
/// command's options struct lists each of its flags once, in a member
///
///     template <class V> void visit(V& v) {
///       v.integer("runs", runs, ParamRange::closed(1, 100000), "independent runs; run r uses seed + r");
///       v.group(FlagGroup::output);  // the flags after this one change no result
///       v.choice("format", format, {"table", "json", "csv"}, "stdout format");
///     }
///
/// and everything else derives from that listing: the CLI11 options and their `--help`
/// (`FlagAdder`), the range and choice checks run before any work, with the wording of source
/// parameters (`check_flags`), the `--resume` fingerprint of the flags that change results
/// (`flag_fingerprint`), and the tables of `subgoal list --flags COMMAND` and docs/commands.md
/// (`describe_flags`). Defaults are the struct's member initialisers, which take them from the
/// library's configs where the library has one, so each default is written once.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "subgoal/param_table.hpp"

namespace CLI {
class App;
}

namespace subgoal::cli {

/// Whether a flag changes what a run computes (`run`: it is part of the `--resume` fingerprint)
/// or only where and how the results are shown (`output`: --out, --format, --threads, ...).
enum class FlagGroup { run, output };

/// A flag as listings show it: its parameter descriptor (key = the flag without `--`) and its shape.
struct FlagDescriptor {
  ParamDescriptor param;
  std::string kind;  ///< real, integer, seed, text, choice, boolean or switch
  FlagGroup group = FlagGroup::run;
  bool repeatable = false;  ///< may be given more than once (`--map A --map B`)
  bool is_switch = false;   ///< takes no value (`--progress`)
};

/// The allowed names of a text flag with a fixed set of values (`--format table|json|csv`).
using FlagChoices = std::vector<std::string_view>;

/// Declares each listed flag on a CLI11 app; the help is the listing's, followed by its range.
class FlagAdder {
 public:
  explicit FlagAdder(CLI::App& app) : app_(app) {}
  void group(FlagGroup g) { group_ = g; }
  void real(std::string_view key, double& member, ParamRange range, std::string_view help);
  /// A real whose unset value (NaN) means "the preset's value" (`--epsilon` of detect and compare).
  void optional_real(std::string_view key, double& member, ParamRange range, std::string_view help);
  void integer(std::string_view key, int& member, ParamRange range, std::string_view help);
  void seed(std::string_view key, std::uint64_t& member, std::string_view help);
  void text(std::string_view key, std::string& member, std::string_view help);
  void choice(std::string_view key, std::string& member, const FlagChoices& names, std::string_view help);
  void texts(std::string_view key, std::vector<std::string>& member, std::string_view help);
  void flag(std::string_view key, bool& member, std::string_view help);
  /// A boolean that takes a value (`--exclude-goal false`), unlike a switch.
  void boolean(std::string_view key, bool& member, std::string_view help);

 private:
  CLI::App& app_;
  FlagGroup group_ = FlagGroup::run;
};

/// Checks each listed flag's value against its range or names; ConfigError names the key:
/// `runs: 0 is outside the allowed range [1, 100000]`, `format: 'x' is not allowed; choose one of:
/// table, json, csv` (the wording of source parameters).
class FlagChecker {
 public:
  void group(FlagGroup) {}
  void real(std::string_view key, const double& member, ParamRange range, std::string_view help) const;
  void optional_real(std::string_view key, const double& member, ParamRange range, std::string_view help) const;
  void integer(std::string_view key, const int& member, ParamRange range, std::string_view help) const;
  void seed(std::string_view, const std::uint64_t&, std::string_view) const {}
  void text(std::string_view, const std::string&, std::string_view) const {}
  void choice(std::string_view key, const std::string& member, const FlagChoices& names, std::string_view help) const;
  void texts(std::string_view, const std::vector<std::string>&, std::string_view) const {}
  void flag(std::string_view, const bool&, std::string_view) const {}
  void boolean(std::string_view, const bool&, std::string_view) const {}
};

/// Collects the listing's rows; defaults are the visited struct's values.
class FlagDescriber {
 public:
  void group(FlagGroup g) { group_ = g; }
  void real(std::string_view key, const double& member, ParamRange range, std::string_view help);
  void optional_real(std::string_view key, const double& member, ParamRange range, std::string_view help);
  void integer(std::string_view key, const int& member, ParamRange range, std::string_view help);
  void seed(std::string_view key, const std::uint64_t& member, std::string_view help);
  void text(std::string_view key, const std::string& member, std::string_view help);
  void choice(std::string_view key, const std::string& member, const FlagChoices& names, std::string_view help);
  void texts(std::string_view key, const std::vector<std::string>& member, std::string_view help);
  void flag(std::string_view key, const bool& member, std::string_view help);
  void boolean(std::string_view key, const bool& member, std::string_view help);
  std::vector<FlagDescriptor> rows;

 private:
  FlagDescriptor& add(std::string_view key, std::string_view kind, std::string value, std::string allowed,
                      std::string_view help);
  FlagGroup group_ = FlagGroup::run;
};

/// The values of the flags that change results, {key: value}: what a `--resume` must repeat.
class FlagFingerprint {
 public:
  void group(FlagGroup g) { group_ = g; }
  void real(std::string_view key, const double& member, ParamRange, std::string_view) { put(key, member); }
  void optional_real(std::string_view key, const double& member, ParamRange, std::string_view) { put(key, member); }
  void integer(std::string_view key, const int& member, ParamRange, std::string_view) { put(key, member); }
  void seed(std::string_view key, const std::uint64_t& member, std::string_view) { put(key, member); }
  void text(std::string_view key, const std::string& member, std::string_view) { put(key, member); }
  void choice(std::string_view key, const std::string& member, const FlagChoices&, std::string_view) {
    put(key, member);
  }
  void texts(std::string_view key, const std::vector<std::string>& member, std::string_view) { put(key, member); }
  void flag(std::string_view key, const bool& member, std::string_view) { put(key, member); }
  void boolean(std::string_view key, const bool& member, std::string_view) { put(key, member); }
  nlohmann::json values = nlohmann::json::object();

 private:
  template <class T>
  void put(std::string_view key, const T& value) {
    if (group_ == FlagGroup::run) values[std::string(key)] = value;
  }
  void put(std::string_view key, const double& value);
  FlagGroup group_ = FlagGroup::run;
};

/// Declares the flags of `options` on `app`.
template <class Options>
void add_flags(CLI::App& app, Options& options) {
  FlagAdder adder(app);
  options.visit(adder);
}

/// Throws ConfigError when a listed flag of `options` is outside its range or names.
template <class Options>
void check_flags(Options options) {
  FlagChecker checker;
  options.visit(checker);
}

/// The listing of `options`, with its values as the defaults.
template <class Options>
std::vector<FlagDescriptor> describe_flags(Options& options) {
  FlagDescriber describer;
  options.visit(describer);
  return std::move(describer.rows);
}

/// The result-changing flags of `options` as {key: value}.
template <class Options>
nlohmann::json flag_fingerprint(Options options) {
  FlagFingerprint fingerprint;
  options.visit(fingerprint);
  return std::move(fingerprint.values);
}

/// A Markdown table `| flag | default | allowed | meaning |` (docs/commands.md embeds one per command).
std::string flag_table_markdown(const std::vector<FlagDescriptor>& rows);
/// A plain-text listing, one flag a line.
std::string flag_table_text(const std::vector<FlagDescriptor>& rows);
/// The listing as JSON: [{flag, kind, default, allowed, help, group, repeatable}].
nlohmann::json flag_table_json(const std::vector<FlagDescriptor>& rows);

}  // namespace subgoal::cli
