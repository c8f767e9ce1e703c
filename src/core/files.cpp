#include "coactive/core/files.h"

#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include "coactive/core/error.h"

namespace coactive {

std::string file_problem(const std::filesystem::path& path) {
  std::error_code error;
  const auto status = std::filesystem::status(path, error);
  if (std::filesystem::is_regular_file(status)) return "";
  if (std::filesystem::is_directory(status)) return "is a directory";
  if (std::filesystem::exists(status)) return "is not a regular file (a device, a pipe or a socket)";
  return "does not exist";
}

std::string read_text_file(const std::filesystem::path& path, const std::string& field, const std::string& kind) {
  if (file_problem(path) == "is a directory") throw InputError(path.string(), field, "is a directory, not " + kind);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string(), field, "cannot open file for reading");
  std::stringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

void write_file_atomically(const std::filesystem::path& path, std::string_view text, const std::string& field) {
  std::error_code error;
  const auto status = std::filesystem::status(path, error);
  if (std::filesystem::is_directory(status)) throw InputError(path.string(), field, "is a directory; name a file to write");
  if (std::filesystem::exists(status) && !std::filesystem::is_regular_file(status)) {
    // A device or a pipe (/dev/stdout, a FIFO): written in place, it cannot be replaced.
    std::ofstream file(path, std::ios::binary);
    if (!file) throw InputError(path.string(), field, "cannot open the file for writing");
    file.write(text.data(), static_cast<std::streamsize>(text.size()));
    if (!file.flush()) throw std::runtime_error(path.string() + ": writing failed");
    return;
  }
  std::filesystem::path temporary = path;
  temporary += ".tmp-" + std::to_string(::getpid());
  {
    std::ofstream file(temporary, std::ios::binary | std::ios::trunc);
    if (!file) throw InputError(path.string(), field, "cannot open the file for writing");
    file.write(text.data(), static_cast<std::streamsize>(text.size()));
    if (!file.flush()) {
      file.close();
      std::filesystem::remove(temporary, error);
      throw std::runtime_error(path.string() + ": writing the file failed (it is left as it was)");
    }
  }
  std::filesystem::rename(temporary, path, error);
  if (error) {
    std::filesystem::remove(temporary, error);
    throw std::runtime_error(path.string() + ": the written file could not replace it: " + error.message());
  }
}

}  // namespace coactive
