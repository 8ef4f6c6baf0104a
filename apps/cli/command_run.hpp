#pragma once
/// \file command_run.hpp
/// The skeleton every result-writing command shares, in one place: the `--resume` rules, the
/// output folder and its checkpoints (rank 0 only, docs/mpi.md), the ranks' agreement before any
/// work starts, the progress bar, and the commit of the result set with its report. A command is
/// then parse, configuration, run, report (docs/design.md, "The command layer").

#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "cli/checkpoint.hpp"
#include "cli/command.hpp"
#include "cli/common.hpp"
#include "cli/output_set.hpp"
#include "cli/report.hpp"
#include "cli/run_options.hpp"

namespace subgoal::cli {

class CommandRun {
 public:
  struct Setup {
    std::string command;                     ///< "compare", "train", ...: the progress label
    const OutputFlags* output;               ///< --out, progress flags
    bool resume = false;                     ///< --resume given (the command stores units)
    bool checkpointed = false;               ///< the command stores completed units for `--resume`
    nlohmann::json fingerprint;              ///< what a `--resume` must repeat (see resume_fingerprint)
    std::function<std::string()> agreement;  ///< what every MPI rank must agree on
  };

  /// Checks the `--resume` rules (ConfigError), opens the output folder and the checkpoints on
  /// rank 0 (both refuse a bad `--out` before any work), then waits for every rank's agreement; a
  /// peer's failure removes the checkpoints made for nothing and is rethrown.
  CommandRun(Setup setup, Streams& io);

  /// The result set being staged: null without `--out` and on ranks other than 0.
  OutputSet* output() { return output_ ? &*output_ : nullptr; }
  /// The checkpoints of a checkpointed command with `--out` on rank 0, else null.
  Checkpoints* checkpoints() { return checkpoints_ ? &*checkpoints_ : nullptr; }
  ProgressBar& progress() { return bar_; }

  /// After a resumed run: "resume: N of M UNITS reused from the checkpoints, K computed".
  void note_reused(std::size_t total, std::string_view units) const;

  /// Writes `report` (if any) as report.html, commits the set and removes the checkpoints;
  /// returns `code`, raised to 1 when report.html or a figure could not be written. Without an
  /// output folder it returns `code`.
  int commit(const Report* report, int code);

 private:
  Setup setup_;
  Streams& io_;
  std::optional<OutputSet> output_;
  std::optional<Checkpoints> checkpoints_;
  ProgressBar bar_;
};

/// The `--resume` fingerprint of a command: its name, the values of its listed flags that change
/// results (flag_fingerprint), the configuration that runs, and the library version.
template <class Options>
nlohmann::json resume_fingerprint(const std::string& command, const Options& options, nlohmann::json config) {
  return {{"command", command},
          {"flags", flag_fingerprint(options)},
          {"config", std::move(config)},
          {"version", library_version()}};
}

}  // namespace subgoal::cli
