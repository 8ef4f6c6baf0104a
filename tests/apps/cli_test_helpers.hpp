#pragma once
// Shared by the CLI tests: run the CLI in-process and capture what it prints.
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "cli/command.hpp"

namespace subgoal::testing {

/// Exit code and the two streams of one in-process CLI run.
struct CliResult {
  int code = 0;
  std::string out;
  std::string err;
};

/// Runs `subgoal ARGS...` through cli::run.
inline CliResult run_cli(std::vector<std::string> args) {
  args.insert(args.begin(), "subgoal");
  std::vector<const char*> argv;
  for (const auto& a : args) argv.push_back(a.c_str());
  std::ostringstream out, err;
  const int code = subgoal::cli::run(static_cast<int>(argv.size()), argv.data(), out, err);
  return {code, out.str(), err.str()};
}

/// A path under the temporary directory that does not exist yet. The process id keeps two suites
/// running at once (two checkouts, two build trees) out of each other's folders.
inline std::filesystem::path fresh_dir(const std::string& name) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("subgoal-test-" + std::to_string(::getpid()) + "-" + name);
  std::filesystem::remove_all(dir);
  return dir;
}

}  // namespace subgoal::testing
