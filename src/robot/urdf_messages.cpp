#include "urdf_messages.h"

#include <mutex>

#include <console_bridge/console.h>

namespace coactive::detail {
namespace {

class CollectingHandler : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN) {
      if (!collected.empty()) collected += "; ";
      collected += text;
    }
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR) {
      if (!errors.empty()) errors += "; ";
      errors += text;
    }
  }
  std::string collected;
  std::string errors;
};

std::mutex& parser_mutex() {
  static std::mutex mutex;
  return mutex;
}
CollectingHandler& handler() {
  static CollectingHandler instance;
  return instance;
}

}  // namespace

UrdfMessageCapture::UrdfMessageCapture() {
  parser_mutex().lock();
  handler().collected.clear();
  handler().errors.clear();
  console_bridge::useOutputHandler(&handler());
}

UrdfMessageCapture::~UrdfMessageCapture() {
  console_bridge::restorePreviousOutputHandler();
  parser_mutex().unlock();
}

std::string UrdfMessageCapture::text() const { return handler().collected; }
std::string UrdfMessageCapture::errors() const { return handler().errors; }

}  // namespace coactive::detail
