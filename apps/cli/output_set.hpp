#pragma once
/// \file output_set.hpp
/// A result set committed as a whole (docs/cli-errors.md, "Result sets"). Every file of a run is
/// written into a staging folder beside the target (`.NAME.tmp-PID`), results first and figures
/// after; `commit()` then swaps the staging folder and the target in one atomic rename
/// (renameat2 RENAME_EXCHANGE), so a reader of `--out` sees the old set or the new one, never a
/// mix, whatever the moment a run is killed. Staging folders of dead processes are removed when
/// the next run on the same target starts.

#include <filesystem>
#include <functional>
#include <iosfwd>
#include <string>
#include <string_view>
#include <vector>

#include <span>

#include "subgoal/figures/figure.hpp"

namespace subgoal::cli {

/// Writes `content` to `path` (created or truncated) and flushes it to the disk. Throws Error
/// naming the path and the operating system's reason ("No space left on device", ...).
void write_whole_file(const std::string& path, std::string_view content);

class OutputSet {
 public:
  /// Checks `target` before any work, takes the writer lock and prepares the staging folder.
  /// Throws ConfigError("out", ...) (exit code 2) when the target is unusable: an existing
  /// non-folder, a non-empty folder that is not a previous result set (only a manifest.json that
  /// `subgoal` wrote, with "tool": "subgoal", marks one: anything else would be replaced as a
  /// whole), a path whose folder cannot be created or written, or a target another live process
  /// is writing (the lock `.NAME.lock` beside it, an flock held for this object's lifetime; the
  /// message names that process). A lock left by a dead process is taken over, with a note on
  /// `notes`. Removes stale staging folders of `target`.
  explicit OutputSet(std::string target, std::ostream* notes = nullptr);
  /// Removes the staging folder unless committed, and releases the lock.
  ~OutputSet();
  OutputSet(const OutputSet&) = delete;
  OutputSet& operator=(const OutputSet&) = delete;

  /// The target as given by the user (for messages).
  const std::string& target() const noexcept { return target_; }
  /// The staging path of `relative` (e.g. "results.json", "free-energy/option-0.png").
  std::string path(std::string_view relative) const;
  /// Creates a sub-folder of the staging folder.
  void make_folder(std::string_view relative);
  /// Writes a file into the staging folder (write_whole_file).
  void write(std::string_view relative, std::string_view content);
  /// Draws a figure and writes `relative_stem` + "." + extension for each format; a failure is
  /// recorded in `figure_failures()` and does not stop the set. Returns whether it was written.
  bool write_figure(std::string_view relative_stem, const std::function<figures::Figure()>& draw,
                    std::span<const figures::Format> formats);
  /// One line per figure that could not be written.
  const std::vector<std::string>& figure_failures() const noexcept { return figure_failures_; }
  /// Replaces the target with the staging folder atomically. Throws Error on failure (the
  /// previous set then stays in place).
  void commit();

  /// The folder beside the target where `--resume` keeps completed runs (`.NAME.resume`).
  static std::string resume_folder(const std::string& target);

 private:
  void lock(const std::filesystem::path& parent, const std::string& name, std::ostream* notes);

  std::string target_;
  std::string absolute_target_;
  std::string staging_;
  std::string lock_path_;
  int lock_fd_ = -1;
  bool committed_ = false;
  std::vector<std::string> figure_failures_;
};

/// Prints each figure failure of `set` on `err` ("warning: ..."); returns the exit code of a run
/// whose results are complete: 0, or 1 when a figure is missing.
int report_figure_failures(const OutputSet& set, std::ostream& err);

}  // namespace subgoal::cli
