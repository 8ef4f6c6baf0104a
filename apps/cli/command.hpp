#pragma once
/// \file command.hpp
/// The CLI's subcommand table. Each subcommand lives in its own cmd_*.cpp: an options struct that
/// lists its flags once (cli/flag_table.hpp) and a run function (parse, configuration, run,
/// report). `listed_command` builds the subcommand from the two: the flags and `--help` come from
/// the listing, and the listing's checks run before the run function does any work.

#include <functional>
#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "cli/flag_table.hpp"
#include "cli/validate.hpp"

namespace subgoal::cli {

/// Where a command prints: results to `out`, progress and errors to `err`.
struct Streams {
  std::ostream& out;
  std::ostream& err;
  std::vector<std::string> argv;  ///< the arguments after the program name, for manifests
};

/// A subcommand: `setup` adds its options to `sub` and returns the action to run after parsing.
/// Actions return the exit code (0 success, 1 runtime failure) and throw subgoal::ConfigError or
/// subgoal::ParseError for bad input (mapped to exit code 2 by `run`).
struct Command {
  std::string name;
  std::string summary;
  std::function<std::function<int()>(CLI::App& sub, Streams& streams)> setup;
  /// The command's flag listing with its defaults (`subgoal list --flags`, docs/commands.md).
  std::function<std::vector<FlagDescriptor>()> flags;
  /// Parses `args` (the arguments after the command name) into a fresh options struct and runs the
  /// listing's checks, without running the command: ConfigError or CLI::ParseError on bad input.
  std::function<void(const std::vector<std::string>& args)> check;
};

/// A subcommand built from `Options` (default-constructible, with a `visit` listing) and
/// `run(Options&, Streams&, const CLI::App& sub)`, which sees the parsed flags (`sub.count`).
template <class Options, class Run>
Command listed_command(std::string name, std::string summary, Run run) {
  Command command{std::move(name), std::move(summary), {}, {}, {}};
  command.setup = [run](CLI::App& sub, Streams& io) -> std::function<int()> {
    auto options = std::make_shared<Options>();
    add_flags(sub, *options);
    return [options, run, &io, &sub] {
      check_flags(*options);
      return run(*options, io, sub);
    };
  };
  command.flags = [] {
    Options options;
    return describe_flags(options);
  };
  command.check = [](const std::vector<std::string>& args) {
    CLI::App app;
    Options options;
    add_flags(app, options);
    add_strict_value_checks(app);
    std::vector<std::string> reversed(args.rbegin(), args.rend());  // CLI11 reads a vector from its back
    app.parse(reversed);
    check_flags(options);
  };
  return command;
}

/// The table of subcommands, in `--help` order.
const std::vector<Command>& commands();

/// The whole CLI, callable in-process by tests. Exit codes: 0 success, 2 usage or configuration
/// error, 1 runtime failure. Never calls exit().
int run(int argc, const char* const* argv, std::ostream& out, std::ostream& err);

// One factory per subcommand file (cmd_NAME.cpp).
Command make_list_command();
Command make_detect_command();
Command make_compare_command();
Command make_options_command();
Command make_train_command();
Command make_continuous_command();

}  // namespace subgoal::cli
