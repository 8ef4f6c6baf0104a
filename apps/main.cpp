// The subgoal command-line tool: everything happens in subgoal::cli::run, which tests call in-process.
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <iostream>

#include "cli/command.hpp"
#include "cli/mpi.hpp"

namespace {
/// Discards everything: what ranks other than 0 print under mpirun (rank 0 prints; docs/mpi.md).
class NullBuffer : public std::streambuf {
 protected:
  int overflow(int c) override { return traits_type::not_eof(c); }
  std::streamsize xsputn(const char*, std::streamsize n) override { return n; }
};
}  // namespace

int main(int argc, char** argv) {
  // A file-size limit (ulimit -f) must fail a write with EFBIG, reported as exit code 1 with the
  // reason and the previous result set kept, not kill the process by SIGXFSZ (docs/cli-errors.md).
  std::signal(SIGXFSZ, SIG_IGN);
  // Under an MPI launcher `compare`, `detect` and `train` split their runs across the ranks.
  const subgoal::cli::mpi::Session mpi_session(argc, argv);
  if (!subgoal::cli::mpi::is_root()) {
    NullBuffer discard;
    std::ostream null_out(&discard), null_err(&discard);
    return subgoal::cli::run(argc, argv, null_out, null_err);
  }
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
