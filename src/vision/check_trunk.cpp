// check_trunk: the model's head is trained on one trunk's features; another trunk's features are garbage to it.
#include "api/log.h"
#include "h2rat/vision.h"

namespace h2rat {

Status check_trunk(const Model& model, const FrameEncoder& encoder, bool allow_mismatch) noexcept {
  const std::string& expected = model.trunk_sha256();
  const std::string& actual = encoder.info().trunk_sha256;
  if (expected == actual) return Status::Ok();
  const char* expected_text = expected.empty() ? "(none recorded)" : expected.c_str();
  if (allow_mismatch) {
    log_message(LogLevel::warning,
                "trunk %s has SHA-256 %s but the model was trained on %s; answers may be meaningless "
                "(mismatch allowed by override)",
                encoder.info().trunk_path.c_str(), actual.c_str(), expected_text);
    return Status::Ok();
  }
  return Status::Error(StatusCode::trunk_mismatch, "trunk %s (SHA-256 %.12s...) is not the trunk the model was "
                       "trained on (%.12s...); use the matching trunk or override the check",
                       encoder.info().trunk_path.c_str(), actual.c_str(), expected_text);
}

}  // namespace h2rat
