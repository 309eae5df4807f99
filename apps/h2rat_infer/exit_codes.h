// h2rat_infer's exit codes (documented in --help): scripts and controllers branch on them.
#pragma once

#include "h2rat/status.h"

namespace h2rat_infer {

enum ExitCode : int {
  kExitOk = 0,
  kExitFailure = 1,          // anything else (writing the output failed, internal error)
  kExitUsage = 2,            // bad or missing command-line arguments, unsupported backend/precision
  kExitUnreadableInput = 3,  // the image (or video) cannot be read or used
  kExitBadModel = 4,         // the H2R-AT model file is missing or invalid
  kExitTrunk = 5,            // the VGG16 trunk is missing, invalid, or not the one the model was trained on
};

constexpr const char* kExitCodeHelp =
    "Exit codes: 0 ok, 1 other failure, 2 usage, 3 unreadable input, 4 bad model, "
    "5 trunk missing/invalid/mismatched.";

// The exit code for a failed library call.
inline int exit_code_for(const h2rat::Status& s) {
  switch (s.code()) {
    case h2rat::StatusCode::ok: return kExitOk;
    case h2rat::StatusCode::invalid_argument:
    case h2rat::StatusCode::unsupported: return kExitUsage;
    case h2rat::StatusCode::bad_image: return kExitUnreadableInput;
    case h2rat::StatusCode::bad_model_file:
    case h2rat::StatusCode::bad_model: return kExitBadModel;
    case h2rat::StatusCode::bad_trunk:
    case h2rat::StatusCode::trunk_mismatch: return kExitTrunk;
    default: return kExitFailure;
  }
}

}  // namespace h2rat_infer
