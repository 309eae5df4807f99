// The Python module `h2rat`: the engine on NumPy images, for robot software written in Python.
//
//   import cv2, h2rat
//   engine = h2rat.Engine()                    # the shipped model and the VGG16 trunk, found as h2rat_infer does
//   answer = engine.assess(cv2.imread("frame.png"), "your fingers won't close around that cup")
//   answer["type"], answer["probabilities"], answer["attention"]   # the keys of `h2rat_infer --json`
//
// Built on the public API (include/h2rat) and h2rat_infer's support library (model search, --json report), so
// the module and the command line cannot drift apart. The GIL is released while the trunk runs (encode,
// assess on an image, opening the trunk), so a camera thread in Python keeps running; an Engine's own mutex
// serialises its callers. Every failure raises h2rat.Error with the engine's message and its status code.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <climits>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "encoder_cli.h"
#include "frame_checks.h"
#include "h2rat/h2rat.h"
#include "h2rat/monitor.h"
#include "h2rat/vision.h"
#include "model_search.h"
#include "report.h"

namespace py = pybind11;

namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t) { return std::chrono::duration<double, std::milli>(Clock::now() - t).count(); }

// ---- errors: h2rat.Error(message) with .code, the engine's StatusCode name -------------------------------
struct StatusError : std::exception {
  StatusError(h2rat::StatusCode c, std::string m) : code(c), message(std::move(m)) {}
  const char* what() const noexcept override { return message.c_str(); }
  h2rat::StatusCode code;
  std::string message;
};

void check(const h2rat::Status& s, const std::string& context = "") {
  if (!s) throw StatusError(s.code(), context.empty() ? s.message() : context + ": " + s.message());
}

PyObject* g_error_type = nullptr;  // h2rat.Error; one reference is held for the process's lifetime

void translate_status_error(std::exception_ptr p) {
  try {
    if (p) std::rethrow_exception(p);
  } catch (const StatusError& e) {
    py::object type = py::reinterpret_borrow<py::object>(g_error_type);
    py::object error = type(e.message);
    error.attr("code") = h2rat::status_code_name(e.code);
    PyErr_SetObject(g_error_type, error.ptr());
  }
}

// ---- NumPy <-> the engine --------------------------------------------------------------------------------
std::string shape_of(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

// A header over the image's pixels (a C-contiguous copy first when it is a strided view such as img[..., ::-1]);
// `keep` owns the pixels while the cv::Mat is in use. Raises h2rat.Error (bad_image) for anything the engine
// should not be given: not an array, not uint8, not H x W or H x W x {1, 3, 4}, or empty.
cv::Mat image_mat(const py::handle& obj, py::array& keep) {
  using h2rat::StatusCode;
  if (!py::isinstance<py::array>(obj))
    throw StatusError(StatusCode::bad_image,
                      "image must be a NumPy uint8 array (H x W x 3 BGR as cv2.imread gives it, H x W grey or "
                      "H x W x 4 BGRA) or an h2rat.EncodedFrame, not " +
                          std::string(py::str(py::type::handle_of(obj).attr("__name__"))));
  py::array a = py::reinterpret_borrow<py::array>(obj);
  if (a.dtype().kind() != 'u' || a.itemsize() != 1)
    throw StatusError(StatusCode::bad_image, "image must be uint8 (8 bits per channel), not " +
                                                 std::string(py::str(a.dtype())) + " (convert it with .astype)");
  if (a.ndim() != 2 && a.ndim() != 3)
    throw StatusError(StatusCode::bad_image, "image must have shape (H, W) or (H, W, C), not " + shape_of(a));
  const py::ssize_t channels = a.ndim() == 3 ? a.shape(2) : 1;
  if (channels != 1 && channels != 3 && channels != 4)
    throw StatusError(StatusCode::bad_image, "image must have 1 (grey), 3 (BGR) or 4 (BGRA) channels, not " +
                                                 std::to_string(channels) + " (shape " + shape_of(a) + ")");
  if (a.shape(0) == 0 || a.shape(1) == 0)
    throw StatusError(StatusCode::bad_image, "image is empty (shape " + shape_of(a) + ")");
  if (a.shape(0) > INT_MAX / 8 || a.shape(1) > INT_MAX / 8)
    throw StatusError(StatusCode::bad_image, "image is too large (shape " + shape_of(a) + ")");
  keep = py::array_t<std::uint8_t, py::array::c_style>::ensure(a);
  if (!keep) throw py::error_already_set();
  return cv::Mat(static_cast<int>(a.shape(0)), static_cast<int>(a.shape(1)), CV_8UC(static_cast<int>(channels)),
                 const_cast<void*>(keep.data()));
}

// A JSON value as Python objects; strings decode with U+FFFD for invalid UTF-8, as h2rat_infer's output does.
py::object to_python(const nlohmann::json& j) {
  using T = nlohmann::json::value_t;
  switch (j.type()) {
    case T::null: return py::none();
    case T::boolean: return py::bool_(j.get<bool>());
    case T::number_integer: return py::int_(j.get<std::int64_t>());
    case T::number_unsigned: return py::int_(j.get<std::uint64_t>());
    case T::number_float: return py::float_(j.get<double>());
    case T::string: {
      const std::string& s = j.get_ref<const std::string&>();
      PyObject* u = PyUnicode_DecodeUTF8(s.data(), static_cast<py::ssize_t>(s.size()), "replace");
      if (!u) throw py::error_already_set();
      return py::reinterpret_steal<py::object>(u);
    }
    case T::array: {
      py::list l;
      for (const auto& v : j) l.append(to_python(v));
      return std::move(l);
    }
    case T::object: {
      py::dict d;
      for (const auto& [k, v] : j.items()) d[py::str(k)] = to_python(v);
      return std::move(d);
    }
    default: return py::none();  // binary and discarded values: not produced by the report
  }
}

py::array_t<float> float_array(const std::array<float, h2rat::kNumRegions>& v) {
  py::array_t<float> a(h2rat::kNumRegions);
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

// The answer as h2rat_infer --json writes it (report.h), with both attention maps as NumPy float32 arrays.
// `c` holds the model path, the frame's size and its warnings; the reminder's are added here.
py::dict answer_dict(const h2rat::Model& model, const h2rat::Assessment& a, h2rat_infer::AnswerContext c) {
  const std::vector<std::string> reminder = h2rat_infer::reminder_warnings(a);
  c.warnings.insert(c.warnings.end(), reminder.begin(), reminder.end());
  py::dict d = to_python(h2rat_infer::assessment_json(model, a, c));
  d["attention"] = float_array(a.attention);
  d["attention_layer1"] = float_array(a.attention_layer1);
  return d;
}

py::dict encoder_dict(const h2rat::EncoderInfo& info, const std::string& model_path) {
  py::dict d;
  d["model"] = model_path;
  d["backend"] = h2rat::backend_name(info.backend);
  d["precision"] = h2rat::precision_name(info.precision);
  d["algorithm"] = h2rat::algorithm_name(info.algorithm);
  d["isa"] = info.isa;
  d["trunk"] = info.trunk_path;
  d["trunk_sha256"] = info.trunk_sha256;
  return d;
}

// ---- what Engine and Monitor share: finding and loading the model, opening the trunk ---------------------
std::string optional_path(const py::object& p) {
  if (p.is_none()) return "";
  return py::str(py::module_::import("os").attr("fspath")(p));
}

// The model given, else the default search of h2rat_infer (model_search.h: $H2RAT_MODEL, ./models, the source
// tree, the install prefix).
std::string resolve_model(const std::string& given) {
  if (!given.empty()) return given;
  std::string searched;
  std::string path = h2rat_infer::find_default_model(searched);
  if (path.empty())
    throw StatusError(h2rat::StatusCode::not_found,
                      "no model at " + searched + "; pass model=FILE or set H2RAT_MODEL (tools/train/train.py --out "
                      "models/" + h2rat_infer::kDefaultModelName + " makes it)");
  return path;
}

std::shared_ptr<const h2rat::Model> load_model(const std::string& path) {
  std::shared_ptr<const h2rat::Model> model;
  check(h2rat::Model::load(path, model), "cannot load the model " + path);
  return model;
}

void check_border(int border) {
  if (border < -1 || border > 6)
    throw StatusError(h2rat::StatusCode::invalid_argument,
                      "border " + std::to_string(border) + " is outside [-1, 6] (-1 = the model's default)");
}

// Optional per-region entity labels (EncodedFrame::region_entity): None, or 196 ints, each -1 or an index into
// the model's entities (Engine.entities); they let assess() name the attended thing and pick a correction.
using EntityLabels = std::array<std::int16_t, h2rat::kNumRegions>;
std::optional<EntityLabels> entity_labels(const py::handle& obj, const h2rat::Model& model) {
  if (obj.is_none()) return std::nullopt;
  const auto n = static_cast<long>(model.entities().size());
  std::vector<long> values;
  try {
    values = obj.cast<std::vector<long>>();
  } catch (const py::cast_error&) {
    throw StatusError(h2rat::StatusCode::invalid_argument, "region_entity must be a sequence of 196 ints");
  }
  if (values.size() != static_cast<std::size_t>(h2rat::kNumRegions))
    throw StatusError(h2rat::StatusCode::invalid_argument,
                      "region_entity must have 196 entries (region row * 14 + col), not " +
                          std::to_string(values.size()));
  EntityLabels labels{};
  for (int r = 0; r < h2rat::kNumRegions; ++r) {
    if (values[r] < -1 || values[r] >= n)
      throw StatusError(h2rat::StatusCode::invalid_argument,
                        "region_entity[" + std::to_string(r) + "] = " + std::to_string(values[r]) +
                            " is not -1 or an entity of the model (it has " + std::to_string(n) + ")");
    labels[r] = static_cast<std::int16_t>(values[r]);
  }
  return labels;
}

// The trunk as h2rat_infer opens it (h2rat_cli::open_encoder: $H2RAT_TRUNK, then third_party_weights/), checked
// against the model.
std::unique_ptr<h2rat::FrameEncoder> open_trunk(const h2rat::Model& model, const std::string& trunk,
                                                const std::string& backend, const std::string& precision,
                                                const std::string& algorithm, int threads,
                                                bool allow_trunk_mismatch) {
  if (threads < 0)
    throw StatusError(h2rat::StatusCode::invalid_argument, "threads must be >= 0 (0 = all cores)");
  h2rat_cli::EncoderFlags flags;
  flags.trunk = trunk;
  flags.backend = backend;
  flags.precision = precision;
  flags.algorithm = algorithm;
  flags.threads = threads;
  std::unique_ptr<h2rat::FrameEncoder> encoder;
  check(h2rat_cli::open_encoder(flags, encoder), "cannot open the trunk");
  check(h2rat::check_trunk(model, *encoder, allow_trunk_mismatch));
  return encoder;
}

// ---- h2rat.EncodedFrame ----------------------------------------------------------------------------------
struct Frame {
  explicit Frame(std::shared_ptr<const h2rat::Model> m) : model(m), encoded(std::move(m)) {}
  std::shared_ptr<const h2rat::Model> model;
  h2rat::EncodedFrame encoded;
  int width = 0, height = 0;
  double encode_ms = 0;
  std::vector<std::string> warnings;  // about the image (h2rat_infer::frame_warnings)
};

// ---- h2rat.Engine ----------------------------------------------------------------------------------------
class Engine {
 public:
  Engine(const py::object& model, const py::object& trunk, const std::string& backend, const std::string& precision,
         int threads, int border, bool allow_trunk_mismatch, const std::string& algorithm)
      : border_(border) {
    check_border(border);
    const std::string given_model = optional_path(model), given_trunk = optional_path(trunk);
    py::gil_scoped_release release;  // loading the trunk takes seconds
    model_path_ = resolve_model(given_model);
    model_ = load_model(model_path_);
    workspace_ = std::make_unique<h2rat::Workspace>(model_);
    // An all-zero frame: lets assess() refuse a reminder with no words before the trunk runs (as h2rat_infer).
    blank_ = std::make_unique<h2rat::EncodedFrame>(model_);
    std::fill(features_.begin(), features_.end(), 0.f);
    check(workspace_->encode(features_.data(), features_.size(), *blank_));
    encoder_ = open_trunk(*model_, given_trunk, backend, precision, algorithm, threads, allow_trunk_mismatch);
  }

  std::unique_ptr<Frame> encode(const py::handle& image, const py::handle& region_entity) {
    py::array keep;
    const cv::Mat mat = image_mat(image, keep);
    const std::optional<EntityLabels> labels = entity_labels(region_entity, *model_);
    auto frame = std::make_unique<Frame>(model_);
    py::gil_scoped_release release;
    std::lock_guard<std::mutex> lock(mutex_);
    encode_locked(mat, *frame);
    if (labels) frame->encoded.region_entity = *labels;  // after encode(), which clears them
    return frame;
  }

  py::dict assess(const py::handle& what, const std::string& reminder, std::optional<int> border,
                  const py::handle& region_entity) {
    h2rat::AssessOptions options;
    options.border = border.value_or(border_);
    check_border(options.border);
    h2rat::Assessment a;
    h2rat_infer::Timings t;
    const Frame* answered = nullptr;
    if (py::isinstance<Frame>(what)) {
      const Frame& frame = what.cast<const Frame&>();
      if (!region_entity.is_none())
        throw StatusError(h2rat::StatusCode::invalid_argument,
                          "region_entity goes with the image: give it to encode(image, region_entity)");
      answered = &frame;
      if (frame.model != model_)
        throw StatusError(h2rat::StatusCode::invalid_argument,
                          "the frame was encoded by another Engine (another model); encode it with this one");
      py::gil_scoped_release release;
      std::lock_guard<std::mutex> lock(mutex_);
      assess_locked(frame.encoded, reminder, options, a, t);
    } else {
      py::array keep;
      const cv::Mat mat = image_mat(what, keep);
      const std::optional<EntityLabels> labels = entity_labels(region_entity, *model_);
      py::gil_scoped_release release;
      std::lock_guard<std::mutex> lock(mutex_);
      check(workspace_->assess(*blank_, reminder, a, options));  // a reminder with no words: before the trunk
      if (!scratch_) scratch_ = std::make_unique<Frame>(model_);
      encode_locked(mat, *scratch_);
      if (labels) scratch_->encoded.region_entity = *labels;
      t.encode_ms = scratch_->encode_ms;
      assess_locked(scratch_->encoded, reminder, options, a, t);
      answered = scratch_.get();
    }
    h2rat_infer::AnswerContext c = h2rat_infer::answer_context(model_path_, *model_, encoder_->info(), t,
                                                               answered->width, answered->height);
    c.warnings = answered->warnings;
    c.region_entity = answered->encoded.region_entity;
    c.labelled = std::any_of(c.region_entity.begin(), c.region_entity.end(), [](std::int16_t e) { return e >= 0; });
    if (c.labelled) {
      c.labels_source = "region_entity";
      for (std::int16_t e : c.region_entity) c.label_report.labelled_regions += e >= 0;
    }
    return answer_dict(*model_, a, std::move(c));
  }

  py::dict info() const { return encoder_dict(encoder_->info(), model_path_); }
  const std::string& model_path() const { return model_path_; }
  const h2rat::Model& model() const { return *model_; }
  int border() const { return border_; }

 private:
  void encode_locked(const cv::Mat& image, Frame& frame) {
    const auto start = Clock::now();
    check(encoder_->encode(image, features_.data()), "cannot encode the frame");
    check(workspace_->encode(features_.data(), features_.size(), frame.encoded), "cannot encode the frame");
    frame.encode_ms = ms_since(start);
    frame.width = image.cols;
    frame.height = image.rows;
    frame.warnings = h2rat_infer::frame_warnings(image);
  }

  void assess_locked(const h2rat::EncodedFrame& frame, const std::string& reminder,
                     const h2rat::AssessOptions& options, h2rat::Assessment& a, h2rat_infer::Timings& t) {
    const auto start = Clock::now();
    check(workspace_->assess(frame, reminder, a, options));
    t.assess_ms = ms_since(start);
  }

  int border_;
  std::string model_path_;
  std::shared_ptr<const h2rat::Model> model_;
  std::unique_ptr<h2rat::FrameEncoder> encoder_;
  std::unique_ptr<h2rat::Workspace> workspace_;
  std::unique_ptr<h2rat::EncodedFrame> blank_;
  std::unique_ptr<Frame> scratch_;  // the frame of assess(image, ...), reused
  std::vector<float> features_ = std::vector<float>(h2rat::kFeatureCount);
  std::mutex mutex_;  // one caller at a time: the encoder and the workspace are single-threaded
};

// ---- h2rat.Monitor ---------------------------------------------------------------------------------------
class Monitor {
 public:
  Monitor(const py::object& model, const py::object& trunk, const std::string& backend, const std::string& precision,
          int threads, int border, bool allow_trunk_mismatch, const std::string& algorithm) {
    check_border(border);
    const std::string given_model = optional_path(model), given_trunk = optional_path(trunk);
    py::gil_scoped_release release;
    model_path_ = resolve_model(given_model);
    model_ = load_model(model_path_);
    h2rat::MonitorOptions options;
    options.allow_trunk_mismatch = allow_trunk_mismatch;
    options.assess.border = border;
    check(h2rat::Monitor::open(model_, open_trunk(*model_, given_trunk, backend, precision, algorithm, threads,
                                                  allow_trunk_mismatch),
                               options, monitor_));
  }

  void push_frame(const py::handle& image, double t, const py::handle& region_entity) {
    py::array keep;
    const cv::Mat mat = image_mat(image, keep);
    const std::optional<EntityLabels> labels = entity_labels(region_entity, *model_);
    pushed_width_ = mat.cols;  // a camera's frames share one size: the answer's boxes use the last one's
    pushed_height_ = mat.rows;
    py::gil_scoped_release release;
    monitor_->push_frame(mat, t, labels ? &*labels : nullptr);  // copies the pixels
  }

  py::dict assess(const std::string& reminder) {
    h2rat::Assessment a;
    h2rat::FrameInfo seen;
    h2rat_infer::Timings t;
    {
      py::gil_scoped_release release;
      const auto start = Clock::now();
      check(monitor_->assess(reminder, a, &seen));
      t.assess_ms = ms_since(start);
      t.encode_ms = monitor_->stats().last_encode_ms;
    }
    py::dict d = answer_dict(*model_, a, h2rat_infer::answer_context(model_path_, *model_, monitor_->encoder_info(), t,
                                                                     pushed_width_, pushed_height_));
    py::dict frame;
    frame["sequence"] = seen.sequence;
    frame["timestamp"] = seen.timestamp;
    frame["age_ms"] = seen.age_ms;
    d["frame"] = frame;
    return d;
  }

  bool wait_for_encoded(std::uint64_t min_sequence, double timeout_s) {
    py::gil_scoped_release release;
    return monitor_->wait_for_encoded(
        min_sequence, std::chrono::milliseconds(static_cast<long long>(std::max(0.0, timeout_s) * 1000.0)));
  }

  py::dict stats() const {
    const h2rat::MonitorStats s = monitor_->stats();
    py::dict d;
    d["pushed"] = s.pushed;
    d["encoded"] = s.encoded;
    d["dropped"] = s.dropped;
    d["failed"] = s.failed;
    d["last_encode_ms"] = s.last_encode_ms;
    d["last_error"] = s.last_error ? py::object(py::none()) : py::object(py::str(s.last_error.message()));
    return d;
  }

  py::dict info() const { return encoder_dict(monitor_->encoder_info(), model_path_); }
  const h2rat::Model& model() const { return *model_; }
  int pushed_width_ = h2rat::kFrameSize, pushed_height_ = h2rat::kFrameSize;

 private:
  std::string model_path_;
  std::shared_ptr<const h2rat::Model> model_;
  std::unique_ptr<h2rat::Monitor> monitor_;
};

constexpr const char* kEngineDoc = R"doc(The H2R-AT engine: a model, the VGG16 trunk and a workspace.

Engine(model=None, trunk=None, backend="auto", precision="auto", threads=0, border=-1,
       allow_trunk_mismatch=False, algorithm="auto")

model   the H2R-AT model file; None: the search of h2rat_infer ($H2RAT_MODEL if set, else
        models/h2rat-jaco.safetensors here, in the source tree, then in the install prefix).
trunk   the VGG16 trunk ONNX; None: $H2RAT_TRUNK, then third_party_weights/ here, in the source tree and in
        the install prefix (third_party_weights/get-vgg16-trunk.sh makes it).
backend "auto", "opencv" or "onednn"; precision "auto", "fp32", "bf16" or "int8"; threads 0 = all cores;
algorithm "auto", "direct" or "winograd" (the trunk's convolutions, as h2rat_infer --algorithm).
border  ring of edge regions to suppress (0 = off, -1 = the model's default).
allow_trunk_mismatch  run even with a trunk the model was not trained on (the answers are then meaningless).

Raises h2rat.Error (with .code, e.g. "not_found", "bad_model_file", "bad_trunk") when the model or the trunk
is missing or invalid. Thread-safe: callers are served one at a time; the GIL is released while the trunk runs.)doc";

constexpr const char* kAssessDoc = R"doc(assess(image, reminder, border=None, region_entity=None) -> dict

image is a NumPy uint8 array (H x W x 3 BGR as cv2.imread gives it, H x W grey, H x W x 4 BGRA; any size) or
an h2rat.EncodedFrame from encode(); reminder is what the person said (str or bytes); region_entity as for
encode() (with an image only: an EncodedFrame carries its own).
Returns the fields of `h2rat_infer --json`: "type", "probabilities" (a dict over the four types),
"attention" and "attention_layer1" (NumPy float32 arrays of 196 regions, index row * 14 + col),
"focus" (top regions: row, col, weight, box in the 448x448 frame), "correction" (or None), "tokens",
"unknown_words", "timing_ms" ({"encode", "assess"}; encode 0 for an EncodedFrame), "backend", "precision", "isa".
Raises h2rat.Error for a reminder with no words or an unusable image.)doc";

constexpr const char* kMonitorDoc = R"doc(The engine inside a control loop (h2rat/monitor.h): a background thread
keeps the newest pushed frame encoded, so assess() costs only the reminder path (microseconds).

Monitor(model=None, trunk=None, backend="auto", precision="auto", threads=0, border=-1,
        allow_trunk_mismatch=False, algorithm="auto"): the model and trunk are found as by Engine.

push_frame(image, t)   copies the frame (as Engine.assess takes it) into the pending slot; t is your timestamp.
assess(reminder)       answers on the newest frame whose encoding had finished: the dict of Engine.assess plus
                       "frame": {"sequence" (1 = first pushed), "timestamp" (t given), "age_ms"}.
wait_for_encoded(min_sequence=1, timeout=10.0) -> bool   waits until that frame (or a newer one) is encoded.)doc";

}  // namespace

PYBIND11_MODULE(h2rat, m) {
  m.doc() = R"doc(h2rat: human-to-robot attention transfer (H2R-AT) inference.

A person watching a robot says a short reminder ("your fingers won't close around that cup"); h2rat turns the
reminder and the robot's camera frame into what is wrong (one of four abnormal-execution types), where (an
attention map over the 14 x 14 regions of the frame) and which correction to make.

    import cv2, h2rat
    engine = h2rat.Engine()
    answer = engine.assess(cv2.imread("frame.png"), "your fingers won't close around that cup")
    print(answer["type"], answer["probabilities"], answer["focus"][0])

Engine answers on a frame (or on an EncodedFrame, for many reminders on one frame); Monitor keeps the newest
camera frame encoded in a background thread. Errors raise h2rat.Error, whose .code names the engine's status.)doc";

  g_error_type = PyErr_NewExceptionWithDoc(
      "h2rat.Error",
      "An h2rat failure: the engine's message; .code is its status (invalid_argument, not_found, bad_model_file, "
      "bad_model, bad_trunk, trunk_mismatch, bad_image, unsupported, ...).",
      PyExc_RuntimeError, nullptr);
  if (!g_error_type) throw py::error_already_set();
  m.add_object("Error", py::reinterpret_borrow<py::object>(g_error_type));
  py::register_exception_translator(translate_status_error);

  m.attr("__version__") = h2rat::version();
  m.attr("FRAME_SIZE") = h2rat::kFrameSize;
  m.attr("GRID_SIZE") = h2rat::kGridSize;
  m.attr("NUM_REGIONS") = h2rat::kNumRegions;
  py::tuple types(h2rat::kNumTypes);
  for (int i = 0; i < h2rat::kNumTypes; ++i) types[i] = h2rat::type_name(static_cast<h2rat::AbnormalType>(i));
  m.attr("TYPES") = types;

  py::class_<Frame>(m, "EncodedFrame",
                    "A frame encoded by Engine.encode(): ask many reminders on it with Engine.assess(frame, "
                    "reminder), each costing microseconds. Only the Engine that made it can use it.")
      .def_property_readonly("width", [](const Frame& f) { return f.width; }, "Width of the original image")
      .def_property_readonly("height", [](const Frame& f) { return f.height; }, "Height of the original image")
      .def_property_readonly("encode_ms", [](const Frame& f) { return f.encode_ms; },
                             "Trunk + the head's frame half, in milliseconds")
      .def("__repr__", [](const Frame& f) {
        return "<h2rat.EncodedFrame " + std::to_string(f.width) + "x" + std::to_string(f.height) + ">";
      });

  py::class_<Engine>(m, "Engine", kEngineDoc)
      .def(py::init<const py::object&, const py::object&, const std::string&, const std::string&, int, int, bool,
                    const std::string&>(),
           py::arg("model") = py::none(), py::arg("trunk") = py::none(), py::arg("backend") = "auto",
           py::arg("precision") = "auto", py::arg("threads") = 0, py::arg("border") = -1,
           py::arg("allow_trunk_mismatch") = false, py::arg("algorithm") = "auto")
      .def("encode", &Engine::encode, py::arg("image"), py::arg("region_entity") = py::none(),
           "encode(image, region_entity=None) -> EncodedFrame: runs the trunk and the head's frame half once (the "
           "GIL is released); image as for assess(). region_entity: 196 ints (region row * 14 + col), each -1 or "
           "an index into Engine.entities, naming what covers each region so assess() can pick a correction.")
      .def("assess", &Engine::assess, py::arg("image"), py::arg("reminder"), py::arg("border") = py::none(),
           py::arg("region_entity") = py::none(), kAssessDoc)
      .def_property_readonly("entities", [](const Engine& e) { return e.model().entities(); },
                             "The model's entity classes (the values of region_entity index this list)")
      .def_property_readonly("corrections", [](const Engine& e) { return e.model().corrections(); },
                             "The model's corrections (the names assess() may return as \"correction\")")
      .def_property_readonly("info", &Engine::info,
                             "{\"model\", \"backend\", \"precision\", \"algorithm\", \"isa\", \"trunk\", \"trunk_sha256\"}: what runs")
      .def_property_readonly("model_path", &Engine::model_path, "The model file loaded")
      .def_property_readonly("border", &Engine::border, "The default border ring (-1 = the model's)");

  py::class_<Monitor>(m, "Monitor", kMonitorDoc)
      .def(py::init<const py::object&, const py::object&, const std::string&, const std::string&, int, int, bool,
                    const std::string&>(),
           py::arg("model") = py::none(), py::arg("trunk") = py::none(), py::arg("backend") = "auto",
           py::arg("precision") = "auto", py::arg("threads") = 0, py::arg("border") = -1,
           py::arg("allow_trunk_mismatch") = false, py::arg("algorithm") = "auto")
      .def("push_frame", &Monitor::push_frame, py::arg("image"), py::arg("t"), py::arg("region_entity") = py::none(),
           "push_frame(image, t, region_entity=None): copies the frame into the pending slot (a frame still "
           "pending is dropped); t is the caller's timestamp, reported back in assess()[\"frame\"][\"timestamp\"]; "
           "region_entity as for Engine.encode.")
      .def_property_readonly("entities", [](const Monitor& m) { return m.model().entities(); }, "As Engine.entities")
      .def_property_readonly("corrections", [](const Monitor& m) { return m.model().corrections(); },
                             "As Engine.corrections")
      .def("assess", &Monitor::assess, py::arg("reminder"),
           "assess(reminder) -> dict: Engine.assess's answer on the current frame, plus \"frame\": {\"sequence\", "
           "\"timestamp\", \"age_ms\"}. Raises h2rat.Error before any frame was encoded.")
      .def("wait_for_encoded", &Monitor::wait_for_encoded, py::arg("min_sequence") = 1, py::arg("timeout") = 10.0,
           "wait_for_encoded(min_sequence=1, timeout=10.0) -> bool: True once frame min_sequence (or newer) is "
           "encoded, False after timeout seconds.")
      .def_property_readonly("stats", &Monitor::stats,
                             "{\"pushed\", \"encoded\", \"dropped\", \"failed\", \"last_encode_ms\", \"last_error\"}")
      .def_property_readonly("info", &Monitor::info, "As Engine.info");
}
