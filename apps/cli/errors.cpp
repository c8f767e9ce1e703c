#include "errors.h"

#include <iostream>

#include <nlohmann/json.hpp>

namespace coactive::cli {

int report_error(bool json, ExitCode code, const std::string& source, const std::string& field,
                 const std::string& message) {
  const char* kind = code == ExitCode::kBadInput ? "bad_input" : code == ExitCode::kInfeasible ? "infeasible" : "internal";
  if (json) {
    const nlohmann::json error = {{"error",
                                   {{"exit_code", static_cast<int>(code)},
                                    {"kind", kind},
                                    {"source", source},
                                    {"field", field},
                                    {"message", message}}}};
    std::cerr << error.dump() << "\n";
  } else {
    std::string text = code == ExitCode::kInternal ? "internal error: " : "error: ";
    if (!source.empty()) text += source + ": ";
    if (!field.empty()) text += field + ": ";
    std::cerr << text << message << "\n";
  }
  return static_cast<int>(code);
}

int report_input_error(bool json, const InputError& error) {
  return report_error(json, ExitCode::kBadInput, error.source(), error.field(), error.message());
}

}  // namespace coactive::cli
