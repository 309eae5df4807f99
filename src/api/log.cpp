// The log callback behind h2rat::set_log_callback. Messages are rare (opening an encoder, a fallback), so a
// mutex is fine here; nothing on the per-frame or per-reminder path logs.
#include "api/log.h"

#include <cstdarg>
#include <cstdio>
#include <mutex>

namespace h2rat {
namespace {

void to_stderr(LogLevel level, const char* message, void*) {
  if (level == LogLevel::warning) std::fprintf(stderr, "h2rat: warning: %s\n", message);
}

struct Sink {
  std::mutex mutex;
  LogCallback callback = to_stderr;
  void* user_data = nullptr;
};

Sink& sink() {
  static Sink s;
  return s;
}

}  // namespace

void set_log_callback(LogCallback callback, void* user_data) noexcept {
  Sink& s = sink();
  std::lock_guard<std::mutex> lock(s.mutex);
  s.callback = callback ? callback : to_stderr;
  s.user_data = callback ? user_data : nullptr;
}

void log_message(LogLevel level, const char* fmt, ...) noexcept {
  char message[512];
  va_list args;
  va_start(args, fmt);
  std::vsnprintf(message, sizeof(message), fmt, args);
  va_end(args);
  Sink& s = sink();
  std::lock_guard<std::mutex> lock(s.mutex);  // one message at a time, and never a callback being replaced
  s.callback(level, message, s.user_data);
}

}  // namespace h2rat
