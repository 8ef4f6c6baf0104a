#pragma once
/// \file io.hpp
/// Output helpers: results are written to a temporary file beside the target and renamed into
/// place, so a failed run never leaves a half-written file.

#include <cstdint>
#include <span>
#include <string>
#include <string_view>

namespace subgoal {

/// Writes `content` to `path` atomically (temporary file + rename beside it). Throws Error on
/// failure, naming the path and the system error. Only a new name or a regular file is replaced:
/// a device, FIFO, socket or folder at `path` is a ConfigError ("path"), and a symbolic link is
/// followed (its target gets the content, the link stays).
void write_file_atomically(const std::string& path, std::string_view content);
/// Binary variant.
void write_file_atomically(const std::string& path, std::span<const std::uint8_t> content);
/// Reads a whole file. Throws Error naming the path when it cannot be read.
std::string read_file(const std::string& path);
/// Creates a directory and its parents if missing. Throws Error on failure.
void ensure_directory(const std::string& path);

}  // namespace subgoal
