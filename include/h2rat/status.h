// h2rat::Status: the result of every fallible call in the library. It never allocates (the message lives in a
// fixed buffer), so it can be returned from the real-time path.
#pragma once

#include <cstdarg>
#include <cstdio>

#include "h2rat/export.h"

namespace h2rat {

enum class StatusCode : int {
  ok = 0,
  invalid_argument,   // a caller passed something unusable (empty buffer, wrong size, bad option)
  not_found,          // a file does not exist or cannot be opened
  io_error,           // reading or writing failed
  bad_model_file,     // the model file is not a valid h2rat safetensors file
  bad_model,          // the file parses but its tensors or metadata are inconsistent
  bad_trunk,          // the VGG16 trunk file is missing, not ONNX, or of the wrong shape
  trunk_mismatch,     // the trunk is not the one the model was trained on
  bad_image,          // an image or video cannot be decoded or used
  unsupported,        // a backend or precision this build or CPU does not offer
  internal,           // a bug: please report it
};

H2RAT_API const char* status_code_name(StatusCode code) noexcept;

class Status {
 public:
  Status() noexcept = default;
  static Status Ok() noexcept { return Status(); }
  // printf-style message; truncated to the buffer.
  static Status Error(StatusCode code, const char* fmt, ...) noexcept
#if defined(__GNUC__)
      __attribute__((format(printf, 2, 3)))
#endif
  {
    Status s;
    s.code_ = code;
    va_list args;
    va_start(args, fmt);
    std::vsnprintf(s.message_, sizeof(s.message_), fmt, args);
    va_end(args);
    return s;
  }

  bool ok() const noexcept { return code_ == StatusCode::ok; }
  explicit operator bool() const noexcept { return ok(); }
  StatusCode code() const noexcept { return code_; }
  const char* message() const noexcept { return ok() ? "ok" : message_; }

 private:
  StatusCode code_ = StatusCode::ok;
  char message_[240] = {};
};

}  // namespace h2rat
