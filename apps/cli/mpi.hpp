#pragma once
/// \file mpi.hpp
/// Sweeps across processes and machines with MPI (docs/mpi.md). Under `mpirun -np N`, `compare`,
/// `detect --runs` and `train` split their independent runs across the N ranks; every rank
/// computes its share on its own `--threads`, sends the results to rank 0 in the `--resume`
/// checkpoint format (CBOR, exact for every double), and rank 0 alone prints, writes the result
/// set and reports errors. Because every run's seed depends only on its index, the result set is
/// byte-identical to a single-process run with the same arguments.
///
/// Without MPI in the build (`SUBGOAL_WITH_MPI=OFF`, or no MPI found), or when the process was
/// not started by an MPI launcher, there is one rank and every function here is a no-op: the
/// single-process code paths stay as they were.
///
/// Failures never leave a rank waiting: a distributed command passes two collective steps in a
/// fixed order, `all_ready` (input checked, output prepared, before any work) and `gather_units`
/// (results to rank 0). A rank that fails before or between them joins the pending step with its
/// error (`settle_failure`, called by `cli::run`), so every rank leaves with an exit code and rank
/// 0 prints the error of the first rank that failed.

#include <cstddef>
#include <functional>
#include <iosfwd>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "subgoal/study/downstream.hpp"
#include "subgoal/study/sweep.hpp"

namespace subgoal::cli {
class ProgressBar;
}

namespace subgoal::cli::mpi {

/// Whether this binary was built with MPI support.
bool built_with_mpi() noexcept;

/// Owns MPI for the life of `main`: initialises it when the process was started by an MPI
/// launcher (Open MPI's OMPI_COMM_WORLD_SIZE, or PMI_SIZE / PMIX_RANK of MPICH and PMIx
/// launchers are set) and finalises it at the end. Without a launcher nothing is initialised
/// (no start-up cost; `size()` is 1). At most one instance may exist.
class Session {
 public:
  Session(int& argc, char**& argv);
  ~Session();
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;
};

/// This process's rank in [0, size()), 0 without MPI.
int rank() noexcept;
/// The number of ranks, 1 without MPI.
int size() noexcept;
/// Whether this rank prints, writes files and reports errors (rank 0).
inline bool is_root() noexcept { return rank() == 0; }
/// Whether the runs are split across more than one rank.
inline bool distributed() noexcept { return size() > 1; }

/// The commands that split their runs across ranks: compare, detect, train.
bool is_distributed_command(const std::string& name);

/// Raised on every rank by a collective step when another rank failed: `code` is the exit code
/// of the first rank that failed (lowest rank), `what()` its message prefixed with its rank (on
/// rank 0; empty on the others).
class PeerFailure : public std::exception {
 public:
  PeerFailure(int code, std::string message) : code_(code), message_(std::move(message)) {}
  int code() const noexcept { return code_; }
  const char* what() const noexcept override { return message_.c_str(); }

 private:
  int code_;
  std::string message_;
};

/// Marks the start of a distributed command's action on every rank (called by `cli::run`): from
/// now on the two collective steps are pending.
void begin_command();

/// The first collective step: every rank has checked its input and prepared its output. Returns
/// when every rank got here; throws PeerFailure when another rank failed first, or (code 2) when
/// a rank's `configuration()` (the command's resolved configuration as text: arguments, map texts,
/// version; called only with several ranks) differs from rank 0's. A no-op with one rank.
void all_ready(const std::function<std::string()>& configuration);

/// The indices in [0, count) this rank computes: i with i % size() == rank() (interleaved, so that
/// ranks share expensive and cheap units alike; the result does not depend on the split).
std::vector<std::size_t> owned(std::size_t count);

/// The contiguous block [first, second) of [0, count) this rank computes: count / size() indices
/// each, the first count % size() ranks one more (used where a block is one library call, like the
/// runs of one `train` environment).
std::pair<std::size_t, std::size_t> owned_block(std::size_t count);
/// The block of `rank` among `ranks` (owned_block's rule as a pure function; ranks >= 1).
std::pair<std::size_t, std::size_t> block_of(std::size_t count, int rank, int ranks);

/// The second collective step: every rank sends its (index, unit) pairs to rank 0 as CBOR; rank 0
/// returns every rank's pairs in rank order, the others return an empty vector (and then end the
/// command without output). Throws PeerFailure on rank 0 when another rank failed, Error when a
/// rank's share exceeds the 2 GiB of one MPI message.
std::vector<std::pair<std::size_t, nlohmann::json>> gather_units(
    const std::vector<std::pair<std::size_t, nlohmann::json>>& mine);

/// Called by `cli::run` when this rank's command failed with `code` and `message`: joins the
/// pending collective step with the failure, then prints the error of the first failed rank on
/// rank 0 (on `err`). Returns the exit code this rank should end with.
int settle_failure(int code, const std::string& message, std::ostream& err);

/// The runs of a sweep (`compare`, `detect --runs`) split across ranks: this rank computes the
/// runs `owned(completed.size())` on `config.threads` threads (progress on `bar`: this rank's
/// share), then `gather_units` brings every run to rank 0 in the checkpoint format
/// (`run_result_to_json`). Returns true on rank 0, with every slot of `completed` filled exactly
/// as a single process fills it; false on the other ranks (which then end without output).
bool distributed_sweep(const SweepConfig& config, std::vector<RunResult>& completed, ProgressBar& bar);

/// `train`'s runs [first, first + count) of one environment as a `run_downstream` call: the same
/// configuration with `runs = count` and `seed = seed + first`, since run r uses only the seed
/// `seed + r` (docs/mpi.md, "What is split").
options::DownstreamConfig run_block(const options::DownstreamConfig& config, std::size_t first, std::size_t count);

/// Joins the results of consecutive run blocks of one environment (in run order) into the result
/// of all the runs: per-run data concatenated, then the summaries over runs recomputed
/// (`options::summarize_runs`). Throws Error when the blocks disagree on the tasks or
/// configurations.
options::DownstreamResult merge_run_blocks(std::vector<options::DownstreamResult> blocks,
                                           const options::DownstreamConfig& config);

}  // namespace subgoal::cli::mpi
