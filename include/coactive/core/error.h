#pragma once

#include <stdexcept>
#include <string>

namespace coactive {

/// Process exit codes shared by every command of the CLI (documented in docs/cli.md).
enum class ExitCode : int {
  kOk = 0,          ///< The command did what was asked.
  kInternal = 1,    ///< A bug or an environment failure (out of memory, unwritable output).
  kBadInput = 2,    ///< A malformed or inconsistent input file, field or argument.
  kInfeasible = 3,  ///< Valid input, but the task cannot be done (e.g. the goal is unreachable).
};

/// Bad user input: names where it came from (a file or request) and the offending field.
///
/// `what()` reads "<source>: <field>: <message>" so one line tells the user what to fix.
class InputError : public std::runtime_error {
 public:
  /// @param source file path or request the input came from (may be empty)
  /// @param field  dotted path of the offending field, e.g. "objects[2].pose.orientation"
  /// @param message what is wrong, with the offending value where it helps
  InputError(std::string source, std::string field, std::string message);

  const std::string& source() const { return source_; }
  const std::string& field() const { return field_; }
  const std::string& message() const { return message_; }

 private:
  std::string source_;
  std::string field_;
  std::string message_;
};

}  // namespace coactive
