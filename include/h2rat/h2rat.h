// h2rat: human-to-robot attention transfer (H2R-AT) inference.
//
// A person watching a robot says a short reminder ("your fingers won't close around that cup"); h2rat turns
// the reminder and the robot's camera frame into what is wrong (one of four abnormal-execution types), where
// (an attention map over the 14x14 regions of the 448x448 frame) and which correction to make.
//
// Design (the Model/Data split of Pinocchio, the update loop of Ruckig):
//   - a Model is immutable, loaded once, shared by any number of threads (std::shared_ptr<const Model>);
//   - a Workspace holds every buffer one thread needs; after it is constructed, encode() and assess() allocate
//     nothing, take no lock and never throw: they report problems through a Status;
//   - an EncodedFrame holds everything that depends only on the frame (V and each attention layer's W_I V), so
//     a new reminder on the same frame costs only the LSTM and the cheap half of attention.
// The frame features (VGG16 pool5, 14x14x512, region-major) come from a FrameEncoder (h2rat/vision.h) or from
// any other source that produced the features the model was trained on.
//
// Usage:
//
//   #include <h2rat/h2rat.h>
//   #include <h2rat/vision.h>
//
//   std::shared_ptr<const h2rat::Model> model;
//   h2rat::Status st = h2rat::Model::load("models/h2rat-jaco.safetensors", model);
//   if (!st) { std::fprintf(stderr, "%s\n", st.message()); return 1; }
//
//   std::unique_ptr<h2rat::FrameEncoder> encoder;                   // VGG16 trunk, once per process
//   st = h2rat::FrameEncoder::open(h2rat::EncoderOptions{}, encoder);
//   if (st) st = h2rat::check_trunk(*model, *encoder, /*allow_mismatch=*/false);
//   if (!st) { std::fprintf(stderr, "%s\n", st.message()); return 1; }
//
//   h2rat::Workspace ws(model);                                      // one per thread
//   h2rat::EncodedFrame frame(model);
//   std::vector<float> features(h2rat::kFeatureCount);
//   cv::Mat image = cv::imread("frame.png");
//   st = encoder->encode(image, features.data());                    // ~0.05-1.5 s, depends on the backend
//   if (st) st = ws.encode(features.data(), features.size(), frame); // V and W_I V, once per frame
//
//   h2rat::Assessment a;
//   st = ws.assess(frame, "your fingers won't close around that cup", a);  // microseconds
//   if (st) std::printf("%s (%.2f), focus row %d col %d\n", h2rat::type_name(a.type),
//                       a.probabilities[static_cast<int>(a.type)], a.focus[0].row, a.focus[0].col);
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "h2rat/export.h"
#include "h2rat/status.h"

namespace h2rat {

namespace detail {
struct Access;  // the engine's own way to the private halves below (src/api/model_impl.h)
}

// ---- fixed geometry of the H2R-AT model -------------------------------------------------------------------
constexpr int kFrameSize = 448;        // frames are resized to 448x448 before the trunk
constexpr int kGridSize = 14;          // pool5 is 14x14
constexpr int kNumRegions = 196;       // region i = row * 14 + col, each 32x32 pixels of the 448x448 frame
constexpr int kRegionPixels = 32;
constexpr int kFeatureChannels = 512;  // VGG16 pool5 channels
constexpr int kFeatureCount = kNumRegions * kFeatureChannels;  // features are region-major: [region][channel]
constexpr int kNumTypes = 4;
constexpr int kMaxTokens = 32;         // longer reminders keep their first 32 tokens and report truncated
constexpr int kMaxTokenBytes = 31;     // a longer word is cut (and is unknown to any sane vocabulary)
constexpr int kMaxFocus = 5;           // top regions reported in an Assessment

enum class AbnormalType : std::uint8_t {
  wrong_action = 0,
  wrong_pose = 1,
  wrong_region = 2,
  wrong_spatial_relation = 3,
};
// "wrong_action", ...; "unknown" for a value out of range.
H2RAT_API const char* type_name(AbnormalType type) noexcept;
// Parses a name produced by type_name(); returns false for anything else.
H2RAT_API bool parse_type(std::string_view name, AbnormalType& out) noexcept;

// Sizes read from the model file.
struct ModelDims {
  int vocab_size = 0;
  int embed_dim = 0;      // word embedding width
  int hidden_dim = 0;     // d: LSTM hidden size = width of V and of u
  int attention_dim = 0;  // k: width of the attention hidden layer h (two stacked attention layers)
  // Optional terms of the attention score (docs/model-format.md; 0 = the paper's network):
  int context_kernel = 0;  // K: a K x K window of the neighbours' h adds to each region's score (0, 3 or 5)
  int position = 0;        // 1: a learned per-region term P is added to W_I V in each layer
};

struct Token {
  char text[kMaxTokenBytes + 1] = {};  // NUL-terminated, after normalisation
  std::int32_t id = 0;                 // vocabulary index
  bool unknown = false;                // id is <unk>
};

// A reminder as the model reads it (Model::tokenize): what assess() would feed the LSTM.
struct TokenizedReminder {
  std::array<Token, kMaxTokens> tokens{};
  int count = 0;           // 0: the reminder has no words (assess() refuses it)
  int unknown_count = 0;   // tokens outside the vocabulary (read as <unk>)
  bool truncated = false;  // more than max_tokens() tokens: the rest were cut
  int dropped_bytes = 0;   // bytes that were not valid UTF-8 (read as separators)
};

// How the reminder path holds the LSTM's recurrent weights W_hh, which it reads once per word (the model file
// keeps float32 either way; the compact forms are made at load). Products run in float32 whatever the form.
enum class Recurrent : std::uint8_t {
  fp32 = 0,       // as in the file: the reference, parity with PyTorch within 1e-5
  fp16 = 1,       // each weight rounded to IEEE half (10-bit mantissa): half the bytes
  bf16 = 2,       // each weight rounded to bfloat16 (7-bit mantissa): half the bytes, converted with no instruction
  int8 = 3,       // 8-bit integers with a float scale per row and 64 columns: a quarter of the bytes
  automatic = 4,  // chosen at load: int8, bf16, fp16, fp32, the first whose answers match fp32's on a seeded
                  // probe (same type, attention within kRecurrentProbeL1); Model::recurrent() says which
};
// "fp32", "fp16", "bf16", "int8", "auto"; "unknown" for a value out of range.
H2RAT_API const char* recurrent_name(Recurrent recurrent) noexcept;
// Parses a name produced by recurrent_name(); returns false for anything else.
H2RAT_API bool parse_recurrent(std::string_view name, Recurrent& out) noexcept;
// What auto asks of a compact form on its probe: the largest L1 distance of either attention layer from fp32's
// over the 196 regions (a quarter of the 1e-3 the engine promises on real frames, for the margin).
constexpr double kRecurrentProbeL1 = 2.5e-4;

// The SIMD kernel the reminder path runs in this process: "avx512", "avx2" or "generic", chosen once from the CPU
// (the environment variable H2RAT_NN_KERNEL=avx2 or generic caps it).
H2RAT_API const char* reminder_kernel() noexcept;

struct LoadOptions {
  // auto by default: the reminder path's answers stay those of fp32 (same type, attention within 1e-3) at half
  // or a quarter of its weight traffic. fp32 for parity with the PyTorch reference to 1e-5.
  Recurrent recurrent = Recurrent::automatic;
};

// P(correction | type, entity): the table a model embeds (h2rat.correction_table, docs/model-format.md), or one
// read from the JSON file tools/train/correction_table.py and `h2rat_sim correction-table` write
// ({"entities", "corrections", "probabilities"[4 types][entities][corrections]}; other keys are ignored).
class H2RAT_API CorrectionTable {
 public:
  // Parses and checks the JSON (every row sums to 1, values in [0, 1]); never throws.
  static Status parse(std::string_view json_text, CorrectionTable& out) noexcept;

  bool empty() const noexcept { return corrections_.empty(); }
  const std::vector<std::string>& entities() const noexcept { return entities_; }
  const std::vector<std::string>& corrections() const noexcept { return corrections_; }
  // argmax over corrections of P(correction | type, entity) (ties: the lower index), and that probability in
  // *probability when given. -1 when the table is empty or entity is not an index into entities().
  int recommend(AbnormalType type, int entity, float* probability = nullptr) const noexcept;
  // P(correction | type, entity); 0 for indices out of range.
  float probability(AbnormalType type, int entity, int correction) const noexcept;

 private:
  std::vector<std::string> entities_, corrections_;
  std::vector<float> p_;  // [type][entity][correction], flattened
};

class H2RAT_API Model {
 public:
  // Loads a model in h2rat's safetensors format (docs/model-format.md). Never throws; on any defect of the
  // file (truncated, bad offsets, wrong shapes, NaN weights, bad metadata...) returns a Status saying which.
  static Status load(const std::string& path, std::shared_ptr<const Model>& out,
                     const LoadOptions& options = {}) noexcept;
  static Status load_from_memory(const void* data, std::size_t size, std::shared_ptr<const Model>& out,
                                 const LoadOptions& options = {}) noexcept;

  // The form of W_hh this model runs (never automatic) and, for auto, why: each candidate's probe numbers.
  Recurrent recurrent() const noexcept;
  const std::string& recurrent_choice() const noexcept;

  const ModelDims& dims() const noexcept;
  // Tokens of a reminder the model reads (at most kMaxTokens); longer reminders keep their first max_tokens().
  int max_tokens() const noexcept;
  // SHA-256 (lower-case hex) of the VGG16 trunk file the head was trained on.
  const std::string& trunk_sha256() const noexcept;
  // SHA-256 (lower-case hex) of the model file itself (of the buffer, for load_from_memory): which model answered.
  const std::string& sha256() const noexcept;
  // Border ring (in regions) suppressed by default; 0 = off.
  int default_border() const noexcept;
  // Index of a lower-case token in the vocabulary, or the index of <unk>.
  int token_id(std::string_view token) const noexcept;
  const std::vector<std::string>& vocabulary() const noexcept;
  // Free-form metadata from the file (training details, model card link...), "" when absent.
  std::string metadata(std::string_view key) const;
  // Tokenises a reminder exactly as assess() does (docs/tokenizer.md), against this model's vocabulary.
  // Allocates nothing and never throws; any bytes are accepted.
  void tokenize(std::string_view reminder, TokenizedReminder& out) const noexcept;
  // The model's correction table (empty when it has none). Its entities() are the scene entity classes that
  // EncodedFrame::region_entity indexes; assess() reports its recommend() for the entity the attention lands on.
  const CorrectionTable& correction_table() const noexcept;
  // Shorthands for correction_table()'s corrections(), recommend() and entities().
  const std::vector<std::string>& corrections() const noexcept;
  int recommend(AbnormalType type, int entity, float* probability = nullptr) const noexcept;
  const std::vector<std::string>& entities() const noexcept;

  ~Model();
  struct Impl;  // defined inside the library only

 private:
  friend struct detail::Access;
  Model();
  std::unique_ptr<Impl> impl_;
};

// Everything that depends only on the frame: V = tanh(W_i F + b_i) and W_I^l V for each attention layer, plus
// the optional per-region entity labels used to name the attended thing. Allocated once for a model.
class H2RAT_API EncodedFrame {
 public:
  explicit EncodedFrame(std::shared_ptr<const Model> model);
  ~EncodedFrame();
  EncodedFrame(EncodedFrame&&) noexcept;
  EncodedFrame& operator=(EncodedFrame&&) noexcept;
  bool valid() const noexcept;  // true after a successful Workspace::encode

  // Optional: which scene entity class (index into the model's entity list, -1 = none) covers each region
  // most; lets assess() name the attended thing and pick a correction. Cleared by encode().
  std::array<std::int16_t, kNumRegions> region_entity{};

  struct Data;  // defined inside the library only

 private:
  friend struct detail::Access;
  std::unique_ptr<Data> data_;
};


struct FocusRegion {
  int row = 0, col = 0;
  float weight = 0.f;                  // layer-2 attention of the region
  std::array<int, 4> box{};            // x0, y0, x1, y1 in the 448x448 frame (x1, y1 exclusive)
};

// The answer to one reminder on one frame. Self-contained and copyable: it owns no heap memory.
struct Assessment {
  AbnormalType type = AbnormalType::wrong_action;
  std::array<float, kNumTypes> probabilities{};     // indexed by AbnormalType
  std::array<float, kNumRegions> attention_layer1{};
  std::array<float, kNumRegions> attention{};       // layer 2 (after the border filter, if on)
  std::array<FocusRegion, kMaxFocus> focus{};       // highest layer-2 attention first
  int focus_count = 0;
  std::array<Token, kMaxTokens> tokens{};
  int token_count = 0;
  int unknown_count = 0;
  bool truncated = false;                            // the reminder had more than max_tokens() tokens
  int dropped_bytes = 0;                             // bytes of the reminder that were not valid UTF-8 (ignored)
  int border = 0;                                    // border ring actually applied
  // Failure avoidance: argmax P(correction | type, attended thing); -1 when the model has no table or the
  // frame has no entity labels.
  int attended_entity = -1;
  int correction = -1;
  float correction_probability = 0.f;
};

// The up to kMaxFocus regions of highest attention, highest first (ties: the lower region index), with their
// boxes in the 448x448 frame; zero-weight regions (those the border filter suppressed) are never reported.
// Returns how many were written; the rest of `out` is reset. What assess() puts in Assessment::focus.
H2RAT_API int focus_regions(const std::array<float, kNumRegions>& attention,
                            std::array<FocusRegion, kMaxFocus>& out) noexcept;

struct AssessOptions {
  int border = -1;  // ring of edge regions to suppress; -1 = the model's default
};

// Per-thread buffers. Construct once per thread (this allocates); encode() and assess() then allocate nothing.
class H2RAT_API Workspace {
 public:
  explicit Workspace(std::shared_ptr<const Model> model);
  ~Workspace();
  Workspace(Workspace&&) noexcept;
  Workspace& operator=(Workspace&&) noexcept;

  const Model& model() const noexcept { return *model_; }

  // features: kFeatureCount floats, region-major (14x14x512 as written by --dump-features).
  Status encode(const float* features, std::size_t count, EncodedFrame& out) noexcept;
  // Tokenises the reminder (any bytes: invalid UTF-8 is handled), runs the LSTM and both attention layers.
  Status assess(const EncodedFrame& frame, std::string_view reminder, Assessment& out,
                const AssessOptions& options = {}) noexcept;

  struct Buffers;  // defined inside the library only

 private:
  std::shared_ptr<const Model> model_;
  std::unique_ptr<Buffers> buffers_;
};

// ---- logging ----------------------------------------------------------------------------------------------
// The library never prints by itself: the few things it has to say outside a Status (a warning when an
// encoder falls back to another backend, or runs a trunk mismatch the caller allowed) go to one callback.
enum class LogLevel : std::uint8_t { info, warning };
using LogCallback = void (*)(LogLevel level, const char* message, void* user_data);
// nullptr restores the default, which writes "h2rat: warning: <message>" to stderr (info is dropped).
// Thread-safe; the callback may be called from any thread that loads a model or opens an encoder, never
// from encode() or assess(), one message at a time; it must not call set_log_callback itself.
H2RAT_API void set_log_callback(LogCallback callback, void* user_data) noexcept;

// SHA-256 of a file as 64 lower-case hex characters (how models name their trunk, and how tools fingerprint
// the files they read). not_found / io_error with the path on failure.
H2RAT_API Status sha256_file(const std::string& path, std::string& hex) noexcept;

// Library version, "MAJOR.MINOR.PATCH".
H2RAT_API const char* version() noexcept;

}  // namespace h2rat
