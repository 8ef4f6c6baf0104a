// MPI sweeps (issue 14, docs/mpi.md). In-process: the split rules and the joining of `train`'s
// run blocks, which must equal one call exactly. With MPI in the build: `mpirun -np 2` of
// compare, detect --runs and train writes byte-identical result sets and stdout to a single
// process, and bad input (on every rank, or on one rank only) ends every rank with exit code 2.
#include <doctest/doctest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <sys/wait.h>
#include <unistd.h>

#include "cli/checkpoint.hpp"
#include "cli/common.hpp"
#include "cli/mpi.hpp"
#include "subgoal/benchmark_rooms.hpp"
#include "subgoal/study/downstream.hpp"

namespace {

using namespace subgoal;
namespace fs = std::filesystem;

}  // namespace

TEST_CASE("mpi: the blocks of block_of partition the runs contiguously and differ in size by at most one") {
  for (std::size_t count : {1u, 2u, 5u, 7u, 100u})
    for (int ranks : {1, 2, 3, 8}) {
      CAPTURE(count);
      CAPTURE(ranks);
      std::size_t next = 0, smallest = count, largest = 0;
      for (int r = 0; r < ranks; ++r) {
        const auto block = cli::mpi::block_of(count, r, ranks);
        CHECK(block.first == next);
        CHECK(block.second >= block.first);
        next = block.second;
        smallest = std::min(smallest, block.second - block.first);
        largest = std::max(largest, block.second - block.first);
      }
      CHECK(next == count);
      CHECK(largest - smallest <= 1);
    }
  // Hand-checked: 7 runs on 3 ranks -> [0,3) [3,5) [5,7).
  CHECK(cli::mpi::block_of(7, 0, 3) == std::pair<std::size_t, std::size_t>{0, 3});
  CHECK(cli::mpi::block_of(7, 1, 3) == std::pair<std::size_t, std::size_t>{3, 5});
  CHECK(cli::mpi::block_of(7, 2, 3) == std::pair<std::size_t, std::size_t>{5, 7});
}

TEST_CASE("mpi: without a launcher there is one rank and it owns everything") {
  CHECK(cli::mpi::size() == 1);
  CHECK(cli::mpi::rank() == 0);
  CHECK_FALSE(cli::mpi::distributed());
  CHECK(cli::mpi::owned(3) == std::vector<std::size_t>{0, 1, 2});
  CHECK(cli::mpi::owned_block(3) == std::pair<std::size_t, std::size_t>{0, 3});
  // One rank: the gather hands the units back unchanged.
  const std::vector<std::pair<std::size_t, nlohmann::json>> units = {{2, 1.5}, {0, "x"}};
  CHECK(cli::mpi::gather_units(units) == units);
}

TEST_CASE("mpi: train's run blocks, joined, equal one run_downstream call exactly") {
  options::DownstreamConfig config;
  config.sources = {"free-energy", "betweenness"};
  config.runs = 5;
  config.episodes = 8;
  config.near_optimal_window = 3;
  config.detection.episodes = 4;
  config.seed = 11;
  config.threads = 1;
  const GridMap map = load_benchmark_room("two-rooms");
  const options::DownstreamResult whole = options::run_downstream(map, cli::all_sources(), config);
  // Blocks as 3 ranks split 5 runs ([0,2) [2,4) [4,5)), each through the checkpoint format as they travel.
  std::vector<options::DownstreamResult> blocks;
  for (int r = 0; r < 3; ++r) {
    const auto block = cli::mpi::block_of(5, r, 3);
    const options::DownstreamResult part = options::run_downstream(
        map, cli::all_sources(), cli::mpi::run_block(config, block.first, block.second - block.first));
    CHECK(part.detected.size() == block.second - block.first);
    blocks.push_back(cli::downstream_result_from_json(
        nlohmann::json::from_cbor(nlohmann::json::to_cbor(cli::downstream_result_to_json(part)))));
  }
  const options::DownstreamResult joined = cli::mpi::merge_run_blocks(std::move(blocks), config);
  CHECK(cli::downstream_result_to_json(joined).dump() == cli::downstream_result_to_json(whole).dump());
  // A block that is not of the same comparison is refused.
  options::DownstreamResult other = whole;
  other.configurations.pop_back();
  std::vector<options::DownstreamResult> mixed = {whole, other};
  CHECK_THROWS_AS(cli::mpi::merge_run_blocks(std::move(mixed), config), Error);
}

#if defined(SUBGOAL_MPIEXEC) && defined(SUBGOAL_CLI_BINARY)
namespace {

/// A fresh folder of this process (no fixed path another checkout could use at the same time).
fs::path unique_folder(const std::string& name) {
  std::string pattern = (fs::temp_directory_path() / ("subgoal-mpi-" + name + "-XXXXXX")).string();
  REQUIRE(::mkdtemp(pattern.data()) != nullptr);
  return pattern;
}

/// Runs `command` in `folder` through the shell, stdout to out.txt, stderr to err.txt; exit status.
/// `timeout` ends a hung run (status 124) instead of the whole suite.
int run_in(const fs::path& folder, const std::string& command) {
  const std::string line = "cd '" + folder.string() +
                           "' && OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 " +
                           "OMPI_MCA_rmaps_base_oversubscribe=1 timeout 120 " + command + " > out.txt 2> err.txt";
  const int status = std::system(line.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string read_all(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

/// Every regular file under `folder` (but err.txt: the launcher's own messages), by relative path.
std::map<std::string, std::string> files_of(const fs::path& folder) {
  std::map<std::string, std::string> files;
  for (const auto& entry : fs::recursive_directory_iterator(folder))
    if (entry.is_regular_file() && entry.path().filename() != "err.txt")
      files[fs::relative(entry.path(), folder).string()] = read_all(entry.path());
  return files;
}

const std::string binary = SUBGOAL_CLI_BINARY;
const std::string mpirun = std::string(SUBGOAL_MPIEXEC) + " -np 2 ";

/// `subgoal ARGS --out out` once alone and once under `mpirun -np 2`: the same files, byte for byte.
void check_identical(const std::string& name, const std::string& args) {
  const fs::path root = unique_folder(name);
  const fs::path one = root / "one", two = root / "two";
  fs::create_directories(one);
  fs::create_directories(two);
  REQUIRE(run_in(one, binary + " " + args + " --out out") == 0);
  INFO(read_all(two / "err.txt"));
  REQUIRE(run_in(two, mpirun + binary + " " + args + " --out out") == 0);
  const auto expected = files_of(one), got = files_of(two);
  CHECK(expected.size() >= 4);  // results, manifest, figures and stdout at least
  REQUIRE(expected.count("out.txt") == 1);
  CHECK_FALSE(expected.at("out.txt").empty());
  for (const auto& file : expected) {
    INFO(file.first);
    REQUIRE(got.count(file.first) == 1);
    CHECK(got.at(file.first) == file.second);
  }
  CHECK(got.size() == expected.size());
  fs::remove_all(root);
}

}  // namespace

TEST_CASE("mpi: mpirun -np 2 compare writes the single-process result set byte for byte" * doctest::test_suite("mpi")) {
  check_identical("compare",
                  "compare --envs four-rooms,two-rooms --sources free-energy,betweenness,random --slips 0,0.33 "
                  "--runs 3 --episodes 6 --threads 1 --no-progress");
}

TEST_CASE("mpi: mpirun -np 2 detect --runs writes the single-process result set byte for byte" *
          doctest::test_suite("mpi")) {
  check_identical("detect",
                  "detect --env four-rooms --source free-energy,betweenness --runs 5 --episodes 6 --threads 1 "
                  "--no-progress");
}

TEST_CASE("mpi: mpirun -np 2 train writes the single-process result set byte for byte" * doctest::test_suite("mpi")) {
  check_identical("train",
                  "train --envs two-rooms --sources free-energy --runs 3 --episodes 6 --window 3 "
                  "--detection-episodes 4 --threads 1 --no-progress");
}

TEST_CASE("mpi: the same bad input on every rank ends every rank with exit code 2 and nobody waits" *
          doctest::test_suite("mpi")) {
  const fs::path root = unique_folder("errors");
  // The same bad input on every rank: rank 0 reports it once.
  CHECK(run_in(root, mpirun + binary + " compare --envs four-rooms --runs 0 --out out") == 2);
  CHECK(read_all(root / "err.txt").find("error: runs:") != std::string::npos);
  // A command that does not split its work is refused under mpirun.
  CHECK(run_in(root, mpirun + binary + " list") == 2);
  CHECK(read_all(root / "err.txt").find("does not split its work across MPI ranks") != std::string::npos);
  // --resume needs every rank's checkpoints: refused.
  CHECK(run_in(root, mpirun + binary + " compare --envs four-rooms --runs 2 --episodes 3 --resume --out out") == 2);
  fs::remove_all(root);
}

TEST_CASE("mpi: input that only one rank refuses ends every rank with exit code 2 and nobody waits" *
          doctest::test_suite("mpi")) {
  const fs::path root = unique_folder("rank-errors");
  // Input that only rank 1 refuses (its own argument list, MPMD syntax): rank 0 must not wait for
  // it; rank 0 prints rank 1's error and leaves no output or checkpoint folder behind.
  const std::string args =
      " compare --envs four-rooms --sources free-energy --runs 2 --episodes 3 --threads 1 --out out";
  CHECK(run_in(root, std::string(SUBGOAL_MPIEXEC) + " -np 1 " + binary + args + " : -np 1 " + binary + args +
                         " --map missing-map.txt") == 2);
  CHECK(read_all(root / "err.txt").find("error: rank 1: map: 'missing-map.txt'") != std::string::npos);
  CHECK_FALSE(fs::exists(root / "out"));
  CHECK_FALSE(fs::exists(root / ".out.resume"));
  // Valid input everywhere, but rank 1 would run other runs (other slip levels): refused, or
  // rank 0 would write a result set mixing two configurations.
  CHECK(run_in(root, std::string(SUBGOAL_MPIEXEC) + " -np 1 " + binary + args + " : -np 1 " + binary + args +
                         " --slips 0") == 2);
  CHECK(read_all(root / "err.txt").find("error: rank 1 runs another configuration than rank 0") != std::string::npos);
  CHECK_FALSE(fs::exists(root / "out"));
  fs::remove_all(root);
}
#endif
