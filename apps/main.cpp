// The subgoal command-line tool: everything happens in subgoal::cli::run, which tests call in-process.
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <iostream>

#include <unistd.h>

#include "cli/command.hpp"
#include "cli/mpi.hpp"

namespace {
/// Discards everything: what ranks other than 0 print under mpirun (rank 0 prints; docs/mpi.md).
class NullBuffer : public std::streambuf {
 protected:
  int overflow(int c) override { return traits_type::not_eof(c); }
  std::streamsize xsputn(const char*, std::streamsize n) override { return n; }
};

/// Standard output through write(2) with a buffer that keeps what it could not write: a failed
/// write mid-command (a full disk, a closed pipe) is retried by the final flush, whose errno then
/// gives the reason (checked_output in cli.cpp), however long ago the first failure was.
class StdoutBuffer : public std::streambuf {
 public:
  StdoutBuffer() : line_buffered_(::isatty(STDOUT_FILENO) == 1) { setp(buffer_, buffer_ + sizeof buffer_); }
  ~StdoutBuffer() override { (void)drain(); }
  StdoutBuffer(const StdoutBuffer&) = delete;
  StdoutBuffer& operator=(const StdoutBuffer&) = delete;

 protected:
  int overflow(int c) override {
    if (!drain()) return traits_type::eof();
    if (c != traits_type::eof()) {
      *pptr() = static_cast<char>(c);
      pbump(1);
    }
    return traits_type::not_eof(c);
  }
  int sync() override { return drain() ? 0 : -1; }
  /// On a terminal each line shows as it is written, as stdio's line buffering did.
  std::streamsize xsputn(const char* text, std::streamsize n) override {
    const std::streamsize written = std::streambuf::xsputn(text, n);
    if (line_buffered_ && std::memchr(text, '\n', static_cast<std::size_t>(written)) != nullptr) (void)drain();
    return written;
  }

 private:
  /// Writes the buffered bytes; on an error keeps the rest (errno holds the reason).
  bool drain() {
    char* begin = pbase();
    while (begin < pptr()) {
      const ssize_t n = ::write(STDOUT_FILENO, begin, static_cast<std::size_t>(pptr() - begin));
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        const std::ptrdiff_t left = pptr() - begin;
        std::memmove(buffer_, begin, static_cast<std::size_t>(left));
        setp(buffer_, buffer_ + sizeof buffer_);
        pbump(static_cast<int>(left));
        return false;
      }
      begin += n;
    }
    setp(buffer_, buffer_ + sizeof buffer_);
    return true;
  }
  bool line_buffered_;
  char buffer_[1 << 16];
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
  // Results printed to a full disk or a closed pipe must not exit 0: run() flushes its output last
  // and reports a failed write with its reason (exit 1).
  StdoutBuffer stdout_buffer;
  std::ostream out(&stdout_buffer);
  return subgoal::cli::run(argc, argv, out, std::cerr);
}
