// The subgoal command-line tool: everything happens in subgoal::cli::run, which tests call in-process.
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <iostream>

#include "cli/command.hpp"

int main(int argc, char** argv) {
  const int code = subgoal::cli::run(argc, argv, std::cout, std::cerr);
  // Results printed to a full disk or a closed pipe must not exit 0: flush now and check.
  if (!std::cout) return 1;  // already reported by run()
  errno = 0;
  if (std::fflush(stdout) != 0 || std::ferror(stdout)) {
    std::cerr << "error: cannot write to standard output: " << (errno ? std::strerror(errno) : "write failed") << "\n";
    return 1;
  }
  return code;
}
