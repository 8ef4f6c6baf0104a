#include "cli/mpi.hpp"

#include <algorithm>
#include <chrono>
#include <climits>
#include <cstdint>
#include <cstdlib>
#include <ostream>
#include <thread>

#include <fmt/format.h>

#include "cli/checkpoint.hpp"
#include "cli/common.hpp"
#include "subgoal/error.hpp"
#include "subgoal/study/parallel.hpp"

#ifdef SUBGOAL_WITH_MPI
#include <mpi.h>
#endif

namespace subgoal::cli::mpi {

namespace {

/// Where a distributed command is in its fixed sequence of collective steps.
enum class Stage { idle, before_ready, before_gather, done };

struct State {
  bool initialised = false;
  int rank = 0;
  int size = 1;
  Stage stage = Stage::idle;
};

State& state() {
  static State s;
  return s;
}

/// Whether an MPI launcher started this process (Open MPI, MPICH/Hydra, PMIx launchers).
bool started_by_launcher() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK"})
    if (std::getenv(name) != nullptr) return true;
  return false;
}

/// A rank's status in a collective step: 0 ok, else its exit code; with the message when failed.
struct Status {
  int code = 0;
  std::string message;
};

[[maybe_unused]] std::vector<std::uint8_t> to_bytes(const std::string& text) { return {text.begin(), text.end()}; }

#ifdef SUBGOAL_WITH_MPI
/// Waits until every rank got here, sleeping: Open MPI's blocking collectives poll and would keep a
/// core busy on a rank that finished its share early, a core the ranks still working need.
void wait_for_all_ranks() {
  MPI_Request request = MPI_REQUEST_NULL;
  MPI_Ibarrier(MPI_COMM_WORLD, &request);
  int done = 0;
  while (MPI_Test(&request, &done, MPI_STATUS_IGNORE) == MPI_SUCCESS && done == 0)
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
}

/// Gathers a byte string from every rank on rank 0 (MPI_Gatherv). Rank 0 gets them in rank order.
std::vector<std::vector<std::uint8_t>> gather_bytes(const std::vector<std::uint8_t>& mine) {
  const State& s = state();
  if (mine.size() > static_cast<std::size_t>(INT_MAX))
    throw Error(
        fmt::format("rank {}: its results take {} bytes, more than one MPI message carries (2 GiB); split "
                    "the sweep into several commands",
                    s.rank, mine.size()));
  const int length = static_cast<int>(mine.size());
  std::vector<int> lengths(s.rank == 0 ? static_cast<std::size_t>(s.size) : 0);
  MPI_Gather(&length, 1, MPI_INT, lengths.data(), 1, MPI_INT, 0, MPI_COMM_WORLD);
  std::vector<int> offsets;
  std::vector<std::uint8_t> all;
  bool too_large = false;
  if (s.rank == 0) {
    long long total = 0;
    for (int l : lengths) {
      offsets.push_back(static_cast<int>(std::min<long long>(total, INT_MAX)));
      total += l;
    }
    too_large = total > INT_MAX;
    if (!too_large) all.resize(static_cast<std::size_t>(total));
  }
  // Every rank must know whether the Gatherv takes place, or some would wait in it forever.
  int abort_gather = too_large ? 1 : 0;
  MPI_Bcast(&abort_gather, 1, MPI_INT, 0, MPI_COMM_WORLD);
  if (abort_gather != 0) {
    if (s.rank == 0)
      throw Error(
          "the results of all ranks take more than 2 GiB, more than one MPI message carries; split the "
          "sweep into several commands");
    return {};
  }
  MPI_Gatherv(mine.data(), length, MPI_BYTE, all.data(), lengths.data(), offsets.data(), MPI_BYTE, 0, MPI_COMM_WORLD);
  std::vector<std::vector<std::uint8_t>> out;
  if (s.rank == 0)
    for (int r = 0; r < s.size; ++r) {
      const auto first = all.begin() + offsets[static_cast<std::size_t>(r)];
      out.emplace_back(first, first + lengths[static_cast<std::size_t>(r)]);
    }
  return out;
}

/// Every rank's status (MPI_Allgather of the codes, with each rank's configuration hash), and the
/// messages of failed ranks on rank 0. Returns the status of the lowest failed rank (with its rank
/// in the message), or code 0. When no rank failed but a rank's configuration hash differs from
/// rank 0's, every rank gets code 2: its runs would not belong to rank 0's result set.
Status agree(const Status& mine, std::uint64_t configuration = 0) {
  const State& s = state();
  std::vector<std::uint64_t> all(2 * static_cast<std::size_t>(s.size));
  const std::uint64_t own[2] = {static_cast<std::uint64_t>(mine.code), configuration};
  MPI_Allgather(own, 2, MPI_UINT64_T, all.data(), 2, MPI_UINT64_T, MPI_COMM_WORLD);
  std::vector<int> codes;
  for (int r = 0; r < s.size; ++r) codes.push_back(static_cast<int>(all[2 * static_cast<std::size_t>(r)]));
  if (std::all_of(codes.begin(), codes.end(), [](int c) { return c == 0; }))
    for (int r = 1; r < s.size; ++r)
      if (all[2 * static_cast<std::size_t>(r) + 1] != all[1])
        return {2, s.rank != 0 ? std::string()
                               : fmt::format("rank {} runs another configuration than rank 0 (other arguments, map "
                                             "files or subgoal version): every rank must run the same command",
                                             r)};
  const auto failed = std::find_if(codes.begin(), codes.end(), [](int c) { return c != 0; });
  if (failed == codes.end()) return {};
  const int first = static_cast<int>(failed - codes.begin());
  // The messages travel only when some rank failed (the usual path costs one Allgather).
  const std::vector<std::vector<std::uint8_t>> messages = gather_bytes(to_bytes(mine.message));
  Status out{*failed, {}};
  if (s.rank == 0) {
    const auto& m = messages[static_cast<std::size_t>(first)];
    out.message = first == 0 ? std::string(m.begin(), m.end())
                             : fmt::format("rank {}: {}", first, std::string(m.begin(), m.end()));
  }
  return out;
}
#endif

/// The second step's wire format: one byte status (0 ok, else the exit code), then either the
/// CBOR array of [index, unit] pairs or the error message.
[[maybe_unused]] std::vector<std::uint8_t> encode_share(
    const Status& status, const std::vector<std::pair<std::size_t, nlohmann::json>>& units) {
  std::vector<std::uint8_t> bytes{static_cast<std::uint8_t>(status.code)};
  if (status.code != 0) {
    bytes.insert(bytes.end(), status.message.begin(), status.message.end());
    return bytes;
  }
  nlohmann::json array = nlohmann::json::array();
  for (const auto& unit : units) array.push_back(nlohmann::json::array({unit.first, unit.second}));
  const std::vector<std::uint8_t> cbor = nlohmann::json::to_cbor(array);
  bytes.insert(bytes.end(), cbor.begin(), cbor.end());
  return bytes;
}

/// Runs the gather step with this rank's share; on rank 0 decodes every share.
std::vector<std::pair<std::size_t, nlohmann::json>> gather_step(
    const Status& status, const std::vector<std::pair<std::size_t, nlohmann::json>>& units) {
  State& s = state();
  s.stage = Stage::done;
#ifdef SUBGOAL_WITH_MPI
  const std::vector<std::uint8_t> own_share = encode_share(status, units);
  wait_for_all_ranks();
  const std::vector<std::vector<std::uint8_t>> shares = gather_bytes(own_share);
  if (s.rank != 0) return {};
  std::vector<std::pair<std::size_t, nlohmann::json>> out;
  for (int r = 0; r < s.size; ++r) {
    const std::vector<std::uint8_t>& share = shares[static_cast<std::size_t>(r)];
    if (share.empty()) throw Error(fmt::format("rank {} sent no results", r));
    if (share.front() != 0) {
      const std::string message(share.begin() + 1, share.end());
      throw PeerFailure(share.front(), r == 0 ? message : fmt::format("rank {}: {}", r, message));
    }
    const nlohmann::json array = nlohmann::json::from_cbor(share.begin() + 1, share.end());
    for (const auto& pair : array) out.emplace_back(pair.at(0).get<std::size_t>(), pair.at(1));
  }
  return out;
#else
  (void)status;
  return units;
#endif
}

}  // namespace

bool built_with_mpi() noexcept {
#ifdef SUBGOAL_WITH_MPI
  return true;
#else
  return false;
#endif
}

Session::Session([[maybe_unused]] int& argc, [[maybe_unused]] char**& argv) {
#ifdef SUBGOAL_WITH_MPI
  if (!started_by_launcher()) return;
  // Only the main thread calls MPI; the worker threads of a rank (oneTBB) never do.
  int provided = 0;
  MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
  State& s = state();
  s.initialised = true;
  MPI_Comm_rank(MPI_COMM_WORLD, &s.rank);
  MPI_Comm_size(MPI_COMM_WORLD, &s.size);
#else
  (void)started_by_launcher;
#endif
}

Session::~Session() {
#ifdef SUBGOAL_WITH_MPI
  if (!state().initialised) return;
  wait_for_all_ranks();  // the other ranks sleep while rank 0 writes the result set
  MPI_Finalize();
#endif
}

int rank() noexcept { return state().rank; }
int size() noexcept { return state().size; }

bool is_distributed_command(const std::string& name) {
  return name == "compare" || name == "detect" || name == "train";
}

void begin_command() {
  if (distributed()) state().stage = Stage::before_ready;
}

void all_ready([[maybe_unused]] const std::function<std::string()>& configuration) {
  State& s = state();
  if (s.stage != Stage::before_ready) return;
#ifdef SUBGOAL_WITH_MPI
  // Before the stage moves on: should this throw, the rank still joins the agreement with its error.
  const std::uint64_t hash = fnv1a64(configuration());
  s.stage = Stage::before_gather;
  const Status status = agree({}, hash);
  if (status.code != 0) {
    s.stage = Stage::done;
    throw PeerFailure(status.code, status.message);
  }
#endif
}

std::vector<std::size_t> owned(std::size_t count) {
  std::vector<std::size_t> out;
  for (std::size_t i = static_cast<std::size_t>(rank()); i < count; i += static_cast<std::size_t>(size()))
    out.push_back(i);
  return out;
}

std::pair<std::size_t, std::size_t> owned_block(std::size_t count) { return block_of(count, rank(), size()); }

std::pair<std::size_t, std::size_t> block_of(std::size_t count, int rank, int ranks) {
  const auto n = static_cast<std::size_t>(ranks), r = static_cast<std::size_t>(rank);
  const std::size_t base = count / n, extra = count % n;
  const std::size_t first = r * base + std::min(r, extra);
  return {first, first + base + (r < extra ? 1 : 0)};
}

std::vector<std::pair<std::size_t, nlohmann::json>> gather_units(
    const std::vector<std::pair<std::size_t, nlohmann::json>>& mine) {
  if (state().stage != Stage::before_gather) return mine;  // one rank: nothing to gather
  return gather_step({}, mine);
}

int settle_failure(int code, const std::string& message, std::ostream& err) {
  State& s = state();
  Status first{code, message};
  try {
#ifdef SUBGOAL_WITH_MPI
    if (s.stage == Stage::before_ready) {
      s.stage = Stage::done;
      first = agree({code, message});
    } else if (s.stage == Stage::before_gather) {
      gather_step({code, message}, {});
    }
#endif
  } catch (const PeerFailure& e) {
    first = {e.code(), e.what()};  // rank 0: a lower rank failed first
  } catch (const std::exception& e) {
    first = {code, fmt::format("{} (and then: {})", message, e.what())};
  }
  s.stage = Stage::done;
  if (s.rank == 0) err << "error: " << first.message << "\n";
  return first.code;
}

bool distributed_sweep(const SweepConfig& config, std::vector<RunResult>& completed, ProgressBar& bar) {
  const std::vector<std::size_t> mine = owned(completed.size());
  std::vector<std::pair<std::size_t, nlohmann::json>> units(mine.size());
  study::ProgressReporter reporter(static_cast<long long>(mine.size()),
                                   [&](long long done, long long all) { bar.update(done, all); });
  const std::vector<World> worlds = sweep_worlds(config);
  study::for_each_run(mine.size(), config.threads, [&](std::size_t i) {
    units[i] = {mine[i], run_result_to_json(run_sweep_task(config, all_sources(), mine[i], worlds))};
    reporter.add(1);
  });
  std::vector<std::pair<std::size_t, nlohmann::json>> all = gather_units(units);
  if (!is_root()) return false;
  std::vector<char> filled(completed.size(), 0);
  for (const auto& unit : all) {
    if (unit.first >= completed.size() || filled[unit.first])
      throw Error(fmt::format("run {} arrived twice or is out of range", unit.first));
    completed[unit.first] = run_result_from_json(unit.second);
    filled[unit.first] = 1;
  }
  if (std::find(filled.begin(), filled.end(), 0) != filled.end()) throw Error("a run of the sweep did not arrive");
  return true;
}

options::DownstreamConfig run_block(const options::DownstreamConfig& config, std::size_t first, std::size_t count) {
  options::DownstreamConfig block = config;
  block.runs = static_cast<int>(count);
  block.seed = config.seed + static_cast<std::uint64_t>(first);
  return block;
}

options::DownstreamResult merge_run_blocks(std::vector<options::DownstreamResult> blocks,
                                           const options::DownstreamConfig& config) {
  if (blocks.empty()) throw Error("no run block to merge");
  options::DownstreamResult out = std::move(blocks.front());
  for (std::size_t b = 1; b < blocks.size(); ++b) {
    options::DownstreamResult& block = blocks[b];
    if (block.map_name != out.map_name || block.configurations != out.configurations ||
        block.results.size() != out.results.size() || block.tasks.size() != out.tasks.size() ||
        block.oracle != out.oracle)
      throw Error(fmt::format("run block {} of '{}' has other tasks or configurations than block 0", b, out.map_name));
    out.detected.insert(out.detected.end(), block.detected.begin(), block.detected.end());
    for (std::size_t i = 0; i < out.results.size(); ++i) {
      options::ConfigurationResult& to = out.results[i];
      options::ConfigurationResult& from = block.results[i];
      if (from.task != to.task || from.options_from != to.options_from || from.learner != to.learner)
        throw Error(fmt::format("run block {} of '{}' lists its results in another order", b, out.map_name));
      to.steps.insert(to.steps.end(), std::make_move_iterator(from.steps.begin()),
                      std::make_move_iterator(from.steps.end()));
      to.options_built.insert(to.options_built.end(), from.options_built.begin(), from.options_built.end());
    }
  }
  options::summarize_runs(out, config);
  return out;
}

}  // namespace subgoal::cli::mpi
