// What h2rat_infer, h2rat_extract and h2rat_eval share about running the trunk: the encoder flags (--trunk,
// --backend, --precision, --algorithm, --threads), opening the FrameEncoder they ask for, reading a frame file, and
// reporting a failed Status as the exit code the tools document. One copy, so the tools cannot drift apart. Also
// the head's --recurrent flag (h2rat_infer, h2rat_eval).
// Part of the static library h2rat_app_common (apps/common/CMakeLists.txt); not part of libh2rat.
#pragma once

#include <memory>
#include <string>

#include <CLI/CLI.hpp>
#include <opencv2/core.hpp>

#include "h2rat/h2rat.h"
#include "h2rat/status.h"
#include "h2rat/vision.h"

namespace h2rat_cli {

struct EncoderFlags {
  std::string trunk, backend = "auto", precision = "auto", algorithm = "auto";
  int threads = 0;
  // Whether --backend, --precision or --algorithm names something other than auto.
  bool explicit_choice() const { return backend != "auto" || precision != "auto" || algorithm != "auto"; }
};

// Adds --trunk, --backend, --precision, --algorithm and --threads to `app`, writing into `flags`.
void add_encoder_flags(CLI::App& app, EncoderFlags& flags);

// FrameEncoder::open with what the flags ask for.
h2rat::Status open_encoder(const EncoderFlags& flags, std::unique_ptr<h2rat::FrameEncoder>& out) noexcept;

// The name of a feature cache made by this encoder: "<backend>-<precision>", plus "-winograd" for the
// Winograd convolution (its features differ from direct ones by rounding, so they are kept apart).
std::string cache_tag(const h2rat::EncoderInfo& info);

// cv::imread of a frame file, as it is (IMREAD_UNCHANGED: the encoder handles depth and channels).
// bad_image naming the path when it is missing, unreadable or not an image.
h2rat::Status read_frame(const std::string& path, cv::Mat& image) noexcept;

// --recurrent fp32|fp16|bf16|int8|auto (default: what `recurrent` holds): how the reminder path holds the LSTM's
// recurrent weights (h2rat::Recurrent, LoadOptions::recurrent).
void add_recurrent_flag(CLI::App& app, h2rat::Recurrent& recurrent);

// What --version adds about the reminder path: " (reminder path: avx512 kernel, --recurrent auto)".
std::string reminder_path_version(h2rat::Recurrent recurrent);

// Prints "<program>: <message>" on stderr; returns 2 when the input is wrong (fix the data or the command:
// invalid_argument, not_found), else 1.
int report_failure(const char* program, const h2rat::Status& s);

}  // namespace h2rat_cli
