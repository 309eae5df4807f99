// Names of the library's enums and its version.
#include <string_view>

#include "h2rat/h2rat.h"

namespace h2rat {

const char* version() noexcept { return H2RAT_VERSION; }

const char* status_code_name(StatusCode code) noexcept {
  switch (code) {
    case StatusCode::ok: return "ok";
    case StatusCode::invalid_argument: return "invalid_argument";
    case StatusCode::not_found: return "not_found";
    case StatusCode::io_error: return "io_error";
    case StatusCode::bad_model_file: return "bad_model_file";
    case StatusCode::bad_model: return "bad_model";
    case StatusCode::bad_trunk: return "bad_trunk";
    case StatusCode::trunk_mismatch: return "trunk_mismatch";
    case StatusCode::bad_image: return "bad_image";
    case StatusCode::unsupported: return "unsupported";
    case StatusCode::internal: return "internal";
  }
  return "unknown";
}

namespace {
constexpr const char* kTypeNames[kNumTypes] = {"wrong_action", "wrong_pose", "wrong_region",
                                               "wrong_spatial_relation"};
}

const char* type_name(AbnormalType type) noexcept {
  const int i = static_cast<int>(type);
  return (i >= 0 && i < kNumTypes) ? kTypeNames[i] : "unknown";
}

bool parse_type(std::string_view name, AbnormalType& out) noexcept {
  for (int i = 0; i < kNumTypes; ++i) {
    if (name == kTypeNames[i]) {
      out = static_cast<AbnormalType>(i);
      return true;
    }
  }
  return false;
}

namespace {
constexpr const char* kRecurrentNames[] = {"fp32", "fp16", "bf16", "int8", "auto"};
constexpr int kRecurrentCount = 5;
}

const char* recurrent_name(Recurrent recurrent) noexcept {
  const int i = static_cast<int>(recurrent);
  return (i >= 0 && i < kRecurrentCount) ? kRecurrentNames[i] : "unknown";
}

bool parse_recurrent(std::string_view name, Recurrent& out) noexcept {
  for (int i = 0; i < kRecurrentCount; ++i) {
    if (name == kRecurrentNames[i]) {
      out = static_cast<Recurrent>(i);
      return true;
    }
  }
  return false;
}

}  // namespace h2rat
