#pragma once
/// \file checkpoint.hpp
/// `--resume` (docs/cli-errors.md, "Resume"): `compare` and `train` store every completed unit
/// of work (a detection run of the sweep; one environment of `train`) in a folder beside the
/// output folder, `.NAME.resume/`, as CBOR records that round-trip every double exactly. Records
/// are appended to one segment file per process (`units-N.seg`: index, length, CBOR body, the
/// FNV-1a 64 of those, each integer 8 bytes little-endian), so a job of 10^5 runs writes a handful of files,
/// not 10^5; a record torn by a kill fails its hash and is recomputed. A resumed
/// run loads the stored units, computes only the missing ones and therefore writes results
/// byte-identical to an uninterrupted run. The folder records the configuration it belongs to; a
/// different configuration is refused (exit code 2). It is removed once the result set is committed.

#include <cstddef>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "subgoal/study/downstream.hpp"
#include "subgoal/study/sweep.hpp"

namespace subgoal::cli {

class Checkpoints {
 public:
  /// Opens the checkpoint folder of output folder `target` for a run whose configuration is
  /// `fingerprint`. With `resume`, stored units of the same configuration are kept (a different
  /// configuration is a ConfigError("resume", ...)); without it the folder starts empty.
  Checkpoints(const std::string& target, const nlohmann::json& fingerprint, bool resume);
  ~Checkpoints();
  Checkpoints(const Checkpoints&) = delete;
  Checkpoints& operator=(const Checkpoints&) = delete;
  /// The stored unit `index`, if any.
  std::optional<nlohmann::json> load(std::size_t index) const;
  /// Stores unit `index` atomically (temporary file + rename); thread-safe.
  void save(std::size_t index, const nlohmann::json& value);
  /// How many units were loaded from an earlier run (reused, not recomputed).
  std::size_t loaded() const;
  /// A loaded unit that turned out not to fit its index: no longer counted as reused.
  void reject(std::size_t index);
  /// Removes the folder (after the result set is committed).
  void remove();

 private:
  std::string folder_;
  std::map<std::size_t, std::string> stored_;  // index -> CBOR body, read at construction
  std::string segment_path_;                   // this process's segment
  int segment_fd_ = -1;
  mutable std::mutex mutex_;
  mutable std::size_t loaded_ = 0;  // counted by the const load()
  std::size_t saved_ = 0;
};

/// How many distinct units the checkpoint folder of output folder `target` holds (valid records).
std::size_t count_stored_units(const std::string& target);

/// `argv` without `--resume`: a resumed set is the set of the uninterrupted command, and its
/// manifest says so (byte-identical manifests).
std::vector<std::string> argv_without_resume(const std::vector<std::string>& argv);

/// Exact, lossless conversions of the stored units.
nlohmann::json run_result_to_json(const RunResult& run);
RunResult run_result_from_json(const nlohmann::json& json);
/// run_result_from_json, or nothing when the stored value does not have the shape of a run.
std::optional<RunResult> run_result_from_stored(const nlohmann::json& json);
nlohmann::json downstream_result_to_json(const options::DownstreamResult& result);
options::DownstreamResult downstream_result_from_json(const nlohmann::json& json);

}  // namespace subgoal::cli
