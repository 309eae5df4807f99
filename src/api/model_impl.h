// Private definitions behind the public Model, EncodedFrame and Workspace (include/h2rat/h2rat.h).
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "h2rat/h2rat.h"
#include "nn/network.h"
#include "text/vocabulary.h"

namespace h2rat {

// The format version this build reads (h2rat.format_version).
constexpr int kFormatVersion = 1;

struct H2RAT_LOCAL Model::Impl {
  nn::Weights weights;
  text::Vocabulary vocabulary;
  std::string trunk_sha256;
  std::string sha256;  // of the model file's bytes
  int border = 0;
  int max_tokens = kMaxTokens;
  CorrectionTable correction_table;  // empty when the model has none
  std::map<std::string, std::string> metadata;
  std::string recurrent_choice;  // Model::recurrent_choice()

  // Wraps a validated Impl in a Model (whose constructor is private to the API).
  static std::shared_ptr<const Model> make(std::unique_ptr<Impl> impl);
};

struct H2RAT_LOCAL EncodedFrame::Data {
  std::shared_ptr<const Model> model;
  nn::FrameFeatures features;
  bool valid = false;
};

struct H2RAT_LOCAL Workspace::Buffers {
  nn::Scratch scratch;
  std::array<std::int32_t, kMaxTokens> ids{};
};

// The private halves of the public classes, for the engine's own code (and its internal tests).
struct detail::Access {
  static const Model::Impl& impl(const Model& m) noexcept { return *m.impl_; }
  static EncodedFrame::Data& data(EncodedFrame& f) noexcept { return *f.data_; }
  static const EncodedFrame::Data& data(const EncodedFrame& f) noexcept { return *f.data_; }
};
inline const Model::Impl& impl_of(const Model& m) noexcept { return detail::Access::impl(m); }
inline EncodedFrame::Data& data_of(EncodedFrame& f) noexcept { return detail::Access::data(f); }
inline const EncodedFrame::Data& data_of(const EncodedFrame& f) noexcept { return detail::Access::data(f); }

}  // namespace h2rat
