#pragma once

// How the command-line tool reports a failure on stderr: one line of text, or with --json one
// line of JSON (docs/cli.md, "Errors").

#include <string>

#include "coactive/core/error.h"

namespace coactive::cli {

/// Writes "error: SOURCE: FIELD: MESSAGE" (empty parts left out; "internal error: ..." for
/// kInternal) to stderr, or, when `json`, the line
/// {"error": {"exit_code", "kind", "source", "field", "message"}}; returns the exit code.
int report_error(bool json, ExitCode code, const std::string& source, const std::string& field,
                 const std::string& message);

/// The same for a caught InputError (exit code 2).
int report_input_error(bool json, const InputError& error);

}  // namespace coactive::cli
