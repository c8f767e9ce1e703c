#pragma once

#include <filesystem>
#include <string>
#include <string_view>

namespace coactive {

/// Empty when `path` is a regular file (or a link to one), else what it is instead: "does not
/// exist", "is a directory" or "is not a regular file (a device, a pipe or a socket)".
std::string file_problem(const std::filesystem::path& path);

/// The whole content of the file at `path` (a pipe or a device is read like a file).
/// @throws InputError naming `field` when it is a directory ("is a directory, not `kind`") or
///         cannot be opened for reading
std::string read_text_file(const std::filesystem::path& path, const std::string& field, const std::string& kind);

/// Writes `text` to `path` through a temporary file in the same directory that is then renamed
/// over it: the file is either as it was or the whole new text, never a part of it. A path that
/// names a device or a pipe (/dev/stdout) is written in place.
/// @throws InputError naming `field` when the file cannot be created there (a missing
///         directory, no permission, a directory of that name); std::runtime_error when the
///         writing itself fails (a full disk), in which case `path` is left as it was
void write_file_atomically(const std::filesystem::path& path, std::string_view text, const std::string& field);

}  // namespace coactive
