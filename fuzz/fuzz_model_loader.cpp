// Fuzz target: h2rat::Model::load_from_memory on arbitrary bytes (safetensors reader, metadata, vocabulary,
// shape checks). A load either fails with a message or yields a model whose accessors are consistent; a
// loaded model must then assess a reminder without crashing.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <vector>

#include "h2rat/h2rat.h"

namespace {
void require(bool ok, const char* what) {
  if (!ok) {
    std::fprintf(stderr, "fuzz_model_loader: violated: %s\n", what);
    std::abort();
  }
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::shared_ptr<const h2rat::Model> model;
  const h2rat::Status st = h2rat::Model::load_from_memory(data, size, model);
  if (!st.ok()) {
    require(st.message()[0] != '\0', "rejection has a message");
    require(st.code() != h2rat::StatusCode::internal, "no internal error on bad input");
    return 0;
  }
  require(model != nullptr, "a successful load yields a model");
  const h2rat::ModelDims& d = model->dims();
  require(d.vocab_size == static_cast<int>(model->vocabulary().size()), "vocab_size matches the vocabulary");
  require(model->token_id("cup") >= 0 && model->token_id("cup") < d.vocab_size, "token_id in range");
  // Keep the work per input bounded: only small models go on to a full assessment.
  const long long frame_cost = 1LL * h2rat::kNumRegions * h2rat::kFeatureChannels * d.hidden_dim;
  if (frame_cost <= 40'000'000LL) {
    h2rat::Workspace ws(model);
    h2rat::EncodedFrame frame(model);
    std::vector<float> features(h2rat::kFeatureCount, 0.5f);
    h2rat::Status s = ws.encode(features.data(), features.size(), frame);
    require(s.ok(), "a loaded model encodes a valid frame");
    h2rat::Assessment a;
    s = ws.assess(frame, "grab the cup, don't push it!", a);
    require(s.ok(), "a loaded model assesses a reminder");
    float sum = 0.f;
    for (float p : a.probabilities) sum += p;
    require(sum > 0.99f && sum < 1.01f, "probabilities sum to 1");
  }
  return 0;
}
