#include <cerrno>
#include <cstring>
#include <exception>
#include <ostream>

#include <CLI/CLI.hpp>

#include "cli/command.hpp"
#include "cli/common.hpp"
#include "cli/fault_point.hpp"
#include "cli/mpi.hpp"
#include "cli/validate.hpp"
#include "subgoal/error.hpp"

namespace subgoal::cli {

const std::vector<Command>& commands() {
  // The subcommand table, in --help order. A new subcommand is one file plus one line here.
  static const std::vector<Command> table = {
      make_list_command(),    make_detect_command(), make_compare_command(),
      make_options_command(), make_train_command(),  make_continuous_command(),
  };
  return table;
}

namespace {
/// A failed write to `out` (a full disk behind `> file`, a closed pipe) is a failure: exit 1.
int checked_output(int code, std::ostream& out, std::ostream& err) {
  // A write that failed mid-command left the stream bad and its errno long overwritten: clear the
  // state and flush once more, so the retried write(2) gives the reason (e.g. ENOSPC) again. A
  // stream that failed once is a failure even if the retry goes through (output was lost).
  const bool failed_before = !out;
  out.clear();
  errno = 0;
  out.flush();
  if (out && !failed_before) return code;
  const int error = errno;  // the failed write(2) leaves its reason, e.g. ENOSPC
  err << "error: cannot write to standard output: " << (error != 0 ? std::strerror(error) : "write failed") << "\n";
  return 1;
}
}  // namespace

int run(int argc, const char* const* argv, std::ostream& out, std::ostream& err) {
  Streams streams{out, err, {}};
  for (int i = 1; i < argc; ++i) streams.argv.emplace_back(argv[i]);
  CLI::App app{"subgoal: find subgoal (bottleneck) states and build options for hierarchical RL", "subgoal"};
  app.require_subcommand(1);
  app.set_version_flag("--version", library_version());
  std::function<int()> action;
  std::vector<std::pair<CLI::App*, std::function<int()>>> actions;
  for (const Command& command : commands()) {
    CLI::App* sub = app.add_subcommand(command.name, command.summary);
    actions.emplace_back(sub, command.setup(*sub, streams));
  }
  add_strict_value_checks(app);  // finite reals, no negative unsigned values, no empty values
  if (argc > 1 && argv[1][0] != '-') {
    bool known = false;
    std::string names;
    for (const Command& command : commands()) {
      known = known || command.name == argv[1];
      names += (names.empty() ? "" : ", ") + command.name;
    }
    if (!known) {
      err << "error: unknown command '" << escape_for_message(argv[1]) << "' (known: " << names << ")\n";
      return 2;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    out << app.help();
    return 0;
  } catch (const CLI::CallForAllHelp&) {
    out << app.help("", CLI::AppFormatMode::All);
    return 0;
  } catch (const CLI::CallForVersion&) {
    out << library_version() << "\n";
    return 0;
  } catch (const CLI::ParseError& e) {
    // Subcommand --help arrives here as a CallForHelp raised inside the sub-app.
    if (e.get_exit_code() == 0) {
      for (const auto& [sub, fn] : actions)
        if (sub->parsed()) {
          out << sub->help();
          return 0;
        }
      out << app.help();
      return 0;
    }
    err << "error: " << escape_for_message(e.what()) << "\n";
    return 2;
  }
  // Under mpirun only the commands that split their runs may run: the others would all write the same files.
  for (const auto& [sub, fn] : actions)
    if (sub->parsed() && mpi::distributed() && !mpi::is_distributed_command(sub->get_name())) {
      err << "error: `subgoal " << sub->get_name()
          << "` does not split its work across MPI ranks (compare, detect and train do): run it without mpirun\n";
      return 2;
    }
  // A failure goes through mpi::settle_failure, which lets the other ranks of a distributed run
  // know (nobody waits forever) and prints the error of the first failed rank; one process: it prints.
  try {
    arm_fault_injection();
    for (const auto& [sub, fn] : actions)
      if (sub->parsed()) {
        if (mpi::is_distributed_command(sub->get_name())) mpi::begin_command();
        return checked_output(fn(), out, err);
      }
    err << "error: no subcommand given (see --help)\n";
    return 2;
  } catch (const mpi::PeerFailure& e) {
    return mpi::settle_failure(e.code(), e.what(), err);
  } catch (const ConfigError& e) {
    return mpi::settle_failure(2, escape_for_message(e.what()), err);
  } catch (const ParseError& e) {
    return mpi::settle_failure(2, escape_for_message(e.what()), err);
  } catch (const std::exception& e) {
    return mpi::settle_failure(1, escape_for_message(e.what()), err);
  }
}

}  // namespace subgoal::cli
