#include "cli/command_run.hpp"

#include <algorithm>
#include <ostream>

#include <fmt/format.h>

#include "cli/mpi.hpp"
#include "subgoal/error.hpp"

namespace subgoal::cli {

CommandRun::CommandRun(Setup setup, Streams& io)
    : setup_(std::move(setup)),
      io_(io),
      bar_(io.err, setup_.command, progress_enabled(io.err, setup_.output->progress_mode())) {
  const std::string& out = setup_.output->out;
  if (setup_.resume && out.empty())
    throw ConfigError("resume", "--resume needs --out DIR (the checkpoints live beside it)");
  if (setup_.resume && mpi::distributed())
    throw ConfigError("resume",
                      "--resume does not combine with mpirun (each rank would need the checkpoints of "
                      "the others); rerun it without mpirun, or rerun the whole command");
  if (!out.empty() && mpi::is_root()) {  // only rank 0 writes (docs/mpi.md)
    output_.emplace(out, &io.err);
    if (setup_.checkpointed) checkpoints_.emplace(out, setup_.fingerprint, setup_.resume);
  }
  try {
    // Every rank checked its input and runs the same command: the work starts.
    mpi::all_ready(setup_.agreement);
  } catch (const mpi::PeerFailure&) {
    if (checkpoints_) checkpoints_->remove();  // made for nothing: another rank refused the input
    throw;
  }
}

void CommandRun::note_reused(std::size_t total, std::string_view units) const {
  if (!setup_.resume || !checkpoints_) return;
  io_.err << fmt::format("resume: {} of {} {} reused from the checkpoints, {} computed\n", checkpoints_->loaded(),
                         total, units, total - checkpoints_->loaded());
}

int CommandRun::commit(const Report* report, int code) {
  if (!output_) return code;
  if (report) {
    try {
      write_report(*report, output_->path("report.html"));
    } catch (const std::exception& e) {
      io_.err << "warning: report.html not written: " << e.what() << "\n";
      code = 1;
    }
  }
  output_->commit();
  if (checkpoints_) checkpoints_->remove();
  return std::max(code, report_figure_failures(*output_, io_.err));
}

}  // namespace subgoal::cli
