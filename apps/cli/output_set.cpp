#include "cli/output_set.hpp"

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <ostream>

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "cli/fault_point.hpp"
#include "cli/validate.hpp"
#include "subgoal/error.hpp"

namespace subgoal::cli {

namespace fs = std::filesystem;

namespace {

std::string os_reason(int error) { return std::strerror(error); }

/// Errors of a path the user chose (exit code 2) versus failures of the machine (exit code 1).
bool is_user_error(int error) {
  return error == EACCES || error == EPERM || error == EROFS || error == ENOTDIR || error == ENOENT ||
         error == EEXIST || error == ENAMETOOLONG || error == ELOOP || error == EINVAL;
}

void sync_folder(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;
  (void)::fsync(fd);  // best effort: some file systems do not support syncing folders
  ::close(fd);
}

bool process_alive(long pid) {
  if (pid <= 0) return false;
  return ::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM;
}

/// Removes `.NAME.tmp-PID` and `.NAME.old-PID` beside the target whose process is gone.
void remove_stale_staging(const fs::path& parent, const std::string& name) {
  std::error_code ec;
  fs::directory_iterator it(parent, ec);
  if (ec) return;
  for (const auto& entry : it) {
    const std::string file = entry.path().filename().string();
    for (const std::string& prefix : {"." + name + ".tmp-", "." + name + ".old-"}) {
      if (file.rfind(prefix, 0) != 0) continue;
      char* end = nullptr;
      const long pid = std::strtol(file.c_str() + prefix.size(), &end, 10);
      if (end == nullptr || *end != '\0') continue;
      if (pid == static_cast<long>(::getpid()) || !process_alive(pid)) fs::remove_all(entry.path(), ec);
    }
  }
}

/// Whether `folder/manifest.json` is a manifest `subgoal` wrote: a JSON object whose "tool" is
/// "subgoal" (make_manifest). A file of the same name written by anything else is not a marker.
bool is_subgoal_manifest(const fs::path& folder) {
  std::ifstream in(folder / "manifest.json", std::ios::binary);
  if (!in) return false;
  const nlohmann::json doc = nlohmann::json::parse(in, nullptr, false);
  return doc.is_object() && doc.value("tool", std::string()) == "subgoal";
}

/// The process id recorded in a lock file, or 0.
long lock_owner(int fd) {
  char text[32] = {};
  const ssize_t n = ::pread(fd, text, sizeof text - 1, 0);
  if (n <= 0) return 0;
  char* end = nullptr;
  const long pid = std::strtol(text, &end, 10);
  return end != text ? pid : 0;
}

}  // namespace

void write_whole_file(const std::string& path, std::string_view content) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw Error(fmt::format("cannot write '{}': {}", path, os_reason(errno)));
  std::size_t done = 0;
  while (done < content.size()) {
    const ssize_t n = ::write(fd, content.data() + done, content.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int error = n < 0 ? errno : ENOSPC;
      ::close(fd);
      throw Error(fmt::format("cannot write '{}': {}", path, os_reason(error)));
    }
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0 && errno != EINVAL) {
    const int error = errno;
    ::close(fd);
    throw Error(fmt::format("cannot write '{}': {}", path, os_reason(error)));
  }
  if (::close(fd) != 0) throw Error(fmt::format("cannot write '{}': {}", path, os_reason(errno)));
}

OutputSet::OutputSet(std::string target, std::ostream* notes) : target_(std::move(target)) {
  if (target_.empty()) throw ConfigError("out", "an empty folder name is not allowed");
  fs::path given(target_);
  if (!given.has_filename()) given = given.parent_path();  // "dir/" names "dir"
  fs::path absolute = fs::absolute(given).lexically_normal();
  if (!absolute.has_filename()) absolute = absolute.parent_path();
  const std::string name = absolute.filename().string();
  const std::string given_name = given.filename().string();
  if (name.empty() || given_name == "." || given_name == ".." || absolute == absolute.root_path())
    throw ConfigError("out", fmt::format("'{}' does not name a folder that can be replaced (give a folder name)",
                                         escape_for_message(target_)));
  absolute_target_ = absolute.string();
  const fs::path parent = absolute.parent_path();

  std::error_code ec;
  const fs::file_status status = fs::symlink_status(absolute, ec);
  if (fs::exists(status)) {
    if (!fs::is_directory(status))
      throw ConfigError("out", fmt::format("'{}' exists and is not a folder", escape_for_message(target_)));
    // A mount point (a container volume, say) cannot be renamed: the commit would fail with EBUSY
    // after all the work, so it is refused now.
    struct stat own {};
    struct stat above {};
    if (::stat(absolute.c_str(), &own) == 0 && ::stat(absolute.parent_path().c_str(), &above) == 0 &&
        own.st_dev != above.st_dev)
      throw ConfigError("out", fmt::format("'{}' is a mount point, which cannot be replaced as a whole; give a new "
                                           "folder inside it, e.g. '{}/results'",
                                           escape_for_message(target_), escape_for_message(target_)));
    if (!fs::is_empty(absolute, ec) && !is_subgoal_manifest(absolute))
      throw ConfigError("out", fmt::format("'{}' is a folder with other files and no manifest.json written by subgoal, "
                                           "so not a subgoal result set; a result set replaces its folder as a whole: "
                                           "choose a new or empty folder",
                                           escape_for_message(target_)));
  }
  fs::create_directories(parent, ec);
  if (ec || !fs::is_directory(parent))
    throw ConfigError("out", fmt::format("cannot create the folder '{}': {}", escape_for_message(parent.string()),
                                         ec ? ec.message() : "not a folder"));
  lock(parent, name, notes);
  remove_stale_staging(parent, name);
  staging_ = (parent / fmt::format(".{}.tmp-{}", name, static_cast<long>(::getpid()))).string();
  if (::mkdir(staging_.c_str(), 0755) != 0) {
    const int error = errno;
    const std::string message =
        fmt::format("cannot write in the folder '{}': {}", escape_for_message(parent.string()), os_reason(error));
    if (is_user_error(error)) throw ConfigError("out", message);
    throw Error(message);
  }
}

OutputSet::~OutputSet() {
  std::error_code ec;
  if (!committed_ && !staging_.empty()) fs::remove_all(staging_, ec);
  if (lock_fd_ >= 0) {
    // Unlink while still holding the lock: a process that opened the old file then finds, after
    // its flock, that the path no longer names it, and retries on a new file.
    (void)::unlink(lock_path_.c_str());
    ::close(lock_fd_);
  }
}

void OutputSet::lock(const fs::path& parent, const std::string& name, std::ostream* notes) {
  lock_path_ = (parent / fmt::format(".{}.lock", name)).string();
  for (int attempt = 0; attempt < 100; ++attempt) {
    const int fd = ::open(lock_path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0) {
      const int error = errno;
      const std::string message =
          fmt::format("cannot create the lock '{}': {}", escape_for_message(lock_path_), os_reason(error));
      if (is_user_error(error)) throw ConfigError("out", message);
      throw Error(message);
    }
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
      const long owner = lock_owner(fd);
      ::close(fd);
      throw ConfigError(
          "out", fmt::format("'{}' is being written by another subgoal process{}; wait for it to end, or "
                             "choose another --out",
                             escape_for_message(target_), owner > 0 ? fmt::format(" (pid {})", owner) : std::string()));
    }
    struct stat held {};
    struct stat named {};
    if (::fstat(fd, &held) != 0 || ::stat(lock_path_.c_str(), &named) != 0 || held.st_ino != named.st_ino ||
        held.st_dev != named.st_dev) {
      ::close(fd);  // the previous holder removed this file between our open and our flock
      continue;
    }
    const long previous = lock_owner(fd);
    if (previous > 0 && notes != nullptr)
      *notes << fmt::format("note: took over the lock of '{}' left by process {}, which is gone\n",
                            escape_for_message(target_), previous);
    const std::string pid = std::to_string(static_cast<long>(::getpid())) + "\n";
    if (::ftruncate(fd, 0) != 0 || ::pwrite(fd, pid.data(), pid.size(), 0) != static_cast<ssize_t>(pid.size())) {
      const int error = errno;
      ::close(fd);
      throw Error(fmt::format("cannot write the lock '{}': {}", escape_for_message(lock_path_), os_reason(error)));
    }
    lock_fd_ = fd;
    return;
  }
  throw Error(fmt::format("cannot take the lock '{}': it keeps being replaced", escape_for_message(lock_path_)));
}

std::string OutputSet::path(std::string_view relative) const { return staging_ + "/" + std::string(relative); }

void OutputSet::make_folder(std::string_view relative) {
  const std::string p = path(relative);
  if (::mkdir(p.c_str(), 0755) != 0 && errno != EEXIST)
    throw Error(fmt::format("cannot create the folder '{}': {}", p, os_reason(errno)));
}

void OutputSet::write(std::string_view relative, std::string_view content) {
  write_whole_file(path(relative), content);
  fault_point(FaultKind::file);
}

bool OutputSet::write_figure(std::string_view relative_stem, const std::function<figures::Figure()>& draw,
                             std::span<const figures::Format> formats) {
  std::vector<std::pair<std::string, std::string>> files;
  try {
    const figures::Figure figure = draw();
    for (const figures::Format format : formats)
      files.emplace_back(fmt::format("{}.{}", relative_stem, figures::format_extension(format)),
                         figures::render(figure, format));
  } catch (const std::exception& e) {
    figure_failures_.push_back(fmt::format("figure '{}' not written: {}", relative_stem, escape_for_message(e.what())));
    return false;
  }
  for (const auto& [name, bytes] : files) write(name, bytes);
  return true;
}

void OutputSet::commit() {
  sync_folder(staging_);
  std::error_code ec;
  const bool exists = fs::exists(fs::symlink_status(absolute_target_, ec));
  if (!exists) {
    if (std::rename(staging_.c_str(), absolute_target_.c_str()) != 0)
      throw Error(fmt::format("cannot move the results into '{}': {}", target_, os_reason(errno)));
  } else if (::renameat2(AT_FDCWD, staging_.c_str(), AT_FDCWD, absolute_target_.c_str(), RENAME_EXCHANGE) == 0) {
    fs::remove_all(staging_, ec);  // the staging path now holds the previous set
  } else {
    // No atomic exchange on this file system: move the old set aside first (a reader then briefly
    // sees no folder, still never a mix).
    const fs::path target(absolute_target_);
    const std::string old =
        (target.parent_path() / fmt::format(".{}.old-{}", target.filename().string(), static_cast<long>(::getpid())))
            .string();
    if (std::rename(absolute_target_.c_str(), old.c_str()) != 0)
      throw Error(fmt::format("cannot replace '{}': {}", target_, os_reason(errno)));
    if (std::rename(staging_.c_str(), absolute_target_.c_str()) != 0) {
      const int error = errno;
      (void)std::rename(old.c_str(), absolute_target_.c_str());
      throw Error(fmt::format("cannot move the results into '{}': {}", target_, os_reason(error)));
    }
    fs::remove_all(old, ec);
  }
  committed_ = true;
  sync_folder(fs::path(absolute_target_).parent_path().string());
}

int report_figure_failures(const OutputSet& set, std::ostream& err) {
  for (const std::string& failure : set.figure_failures())
    err << "warning: " << failure << " (the other results are complete in '" << escape_for_message(set.target())
        << "')\n";
  return set.figure_failures().empty() ? 0 : 1;
}

std::string OutputSet::resume_folder(const std::string& target) {
  fs::path absolute = fs::absolute(fs::path(target)).lexically_normal();
  if (!absolute.has_filename()) absolute = absolute.parent_path();
  return (absolute.parent_path() / fmt::format(".{}.resume", absolute.filename().string())).string();
}

}  // namespace subgoal::cli
