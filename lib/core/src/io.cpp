#include "subgoal/io.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <system_error>

#include <unistd.h>

#include <fmt/format.h>

#include "subgoal/error.hpp"

namespace subgoal {
namespace {

/// Where `path` is written: itself, or for a symbolic link the file it points to (so the link
/// stays a link and its target gets the new content). Refuses anything but a regular file or a
/// new name: a device, FIFO, socket or folder would be replaced by the rename.
std::filesystem::path write_target(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::path target(path);
  if (fs::is_symlink(fs::symlink_status(target, ec))) {
    target = fs::weakly_canonical(target, ec);
    if (ec) throw Error(fmt::format("cannot write '{}': cannot resolve the link: {}", path, ec.message()));
  }
  const fs::file_status status = fs::status(target, ec);
  if (fs::exists(status) && !fs::is_regular_file(status))
    throw ConfigError("path", fmt::format("cannot write '{}': it exists and is not a regular file ({}); only a new "
                                          "name or a regular file is replaced",
                                          path, fs::is_directory(status) ? "a folder" : "a device, FIFO or socket"));
  return target;
}

void write_bytes(const std::string& path, const char* data, std::size_t size) {
  namespace fs = std::filesystem;
  const fs::path target = write_target(path);
  // The temporary file sits beside the target so the rename stays on one file system.
  const fs::path temp =
      target.parent_path() / fmt::format(".{}.tmp-{}", target.filename().string(), static_cast<long>(::getpid()));
  {
    std::ofstream out(temp, std::ios::binary | std::ios::trunc);
    if (!out) throw Error(fmt::format("cannot write '{}': {}", path, std::strerror(errno)));
    errno = 0;
    out.write(data, static_cast<std::streamsize>(size));
    out.flush();
    if (!out) {
      const int error = errno;  // the failed write(2) leaves its reason, e.g. ENOSPC
      std::error_code ignored;
      fs::remove(temp, ignored);
      throw Error(fmt::format("cannot write '{}': {}", path, error != 0 ? std::strerror(error) : "write failed"));
    }
  }
  std::error_code ec;
  fs::rename(temp, target, ec);
  if (ec) {
    std::error_code ignored;
    fs::remove(temp, ignored);
    throw Error(fmt::format("cannot write '{}': {}", path, ec.message()));
  }
}

}  // namespace

void write_file_atomically(const std::string& path, std::string_view content) {
  write_bytes(path, content.data(), content.size());
}

void write_file_atomically(const std::string& path, std::span<const std::uint8_t> content) {
  write_bytes(path, reinterpret_cast<const char*>(content.data()), content.size());
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(fmt::format("cannot read '{}': {}", path, std::strerror(errno)));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw Error(fmt::format("cannot read '{}': read failed", path));
  return text.str();
}

void ensure_directory(const std::string& path) {
  std::error_code ec;
  std::filesystem::create_directories(path, ec);
  if (ec) throw Error(fmt::format("cannot create directory '{}': {}", path, ec.message()));
  if (!std::filesystem::is_directory(path)) throw Error(fmt::format("'{}' exists and is not a directory", path));
}

}  // namespace subgoal
