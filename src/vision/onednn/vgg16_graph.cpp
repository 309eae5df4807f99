#include "vision/onednn/vgg16_graph.h"

#include <dlfcn.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <sstream>
#include <stdexcept>

#include <oneapi/dnnl/dnnl.hpp>
#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include "h2rat/h2rat.h"
#include "vision/onednn/winograd_conv.h"

namespace h2rat::onednn {
namespace {

using dnnl::memory;
using tag = dnnl::memory::format_tag;
using dt = dnnl::memory::data_type;

constexpr float kU8Max = 255.f;

// oneDNN runs on OpenMP here (Debian's libdnnl is built with DNNL_CPU_RUNTIME=OMP) and has no thread-count
// call of its own for that runtime; libgomp is already loaded by libdnnl, so ask it directly rather than
// making every h2rat user link OpenMP. The setting is per calling thread, hence applied before each run.
void set_openmp_threads(int threads) noexcept {
  if (threads <= 0) return;
  using SetNumThreads = void (*)(int);
  static const auto fn = reinterpret_cast<SetNumThreads>(dlsym(RTLD_DEFAULT, "omp_set_num_threads"));
  if (fn != nullptr) fn(threads);
}

// The team OpenMP would start on this thread now (what threads = 0 means).
int openmp_max_threads() noexcept {
  using GetMaxThreads = int (*)();
  static const auto fn = reinterpret_cast<GetMaxThreads>(dlsym(RTLD_DEFAULT, "omp_get_max_threads"));
  return fn != nullptr ? std::max(fn(), 1) : 1;
}

const char* isa_name(dnnl::cpu_isa isa) {
  switch (isa) {
    case dnnl::cpu_isa::sse41: return "sse41";
    case dnnl::cpu_isa::avx: return "avx";
    case dnnl::cpu_isa::avx2: return "avx2";
    case dnnl::cpu_isa::avx2_vnni: return "avx2_vnni";
    case dnnl::cpu_isa::avx512_mic: return "avx512_mic";
    case dnnl::cpu_isa::avx512_mic_4ops: return "avx512_mic_4ops";
    case dnnl::cpu_isa::avx512_core: return "avx512_core";
    case dnnl::cpu_isa::avx512_core_vnni: return "avx512_core_vnni";
    case dnnl::cpu_isa::avx512_core_bf16: return "avx512_core_bf16";
    case dnnl::cpu_isa::avx512_core_amx: return "avx512_core_amx";
    default: return "unknown";
  }
}

// oneDNN's ISA values are bit sets: an ISA includes another when it has all of its bits.
bool includes(dnnl::cpu_isa isa, dnnl::cpu_isa feature) {
  const unsigned have = static_cast<unsigned>(isa), want = static_cast<unsigned>(feature);
  return (have & want) == want;
}

// A 64-byte aligned buffer that oneDNN memories point into (activations, the input, the scratchpad).
struct AlignedBuffer {
  void* data = nullptr;
  size_t bytes = 0;
  void allocate(size_t n) {
    release();
    bytes = (std::max<size_t>(n, 64) + 63) / 64 * 64;
    data = std::aligned_alloc(64, bytes);
    if (data == nullptr) throw std::bad_alloc();
    std::memset(data, 0, bytes);
  }
  void release() {
    std::free(data);
    data = nullptr;
  }
  ~AlignedBuffer() { release(); }
};

// One primitive of the chain and its prepared C arguments (the C++ execute() would build a std::vector and
// copy a map on every call; the C call takes the array as is).
struct Step {
  std::string name;
  std::string impl;
  dnnl::primitive primitive;
  memory::desc src_md, dst_md;
  std::vector<std::pair<int, dnnl::memory>> extra_args;  // weights, bias (owned here)
  std::vector<dnnl_exec_arg_t> args;
  dnnl::memory src, dst;
  size_t scratchpad_bytes = 0;
  int conv_index = -1;  // >= 0 for a convolution (its ReLU output is what calibration records)
  std::unique_ptr<winograd::Conv> winograd;  // set: this step is our Winograd layer, not a oneDNN primitive
};

memory::dims nchw_dims(int c, int hw) { return {1, c, hw, hw}; }

dnnl::primitive_attr base_attr() {
  dnnl::primitive_attr attr;
  attr.set_scratchpad_mode(dnnl::scratchpad_mode::user);
  return attr;
}

bool is_reference(const std::string& impl) { return impl.rfind("ref", 0) == 0; }

}  // namespace

const char* conv_algorithm_name(ConvAlgorithm a) noexcept {
  switch (a) {
    case ConvAlgorithm::direct: return "direct";
    case ConvAlgorithm::winograd: return "winograd";
    case ConvAlgorithm::onednn_winograd: return "onednn-winograd";
  }
  return "unknown";
}

const char* graph_precision_name(GraphPrecision p) noexcept {
  switch (p) {
    case GraphPrecision::fp32: return "fp32";
    case GraphPrecision::bf16: return "bf16";
    case GraphPrecision::int8: return "int8";
  }
  return "unknown";
}

CpuCapabilities cpu_capabilities() noexcept {
  CpuCapabilities caps;
  try {
    const dnnl::cpu_isa isa = dnnl::get_effective_cpu_isa();
    caps.isa = isa_name(isa);
    caps.native_bf16 = includes(isa, dnnl::cpu_isa::avx512_core_bf16);
    caps.int8_vnni = includes(isa, dnnl::cpu_isa::avx512_core_vnni) || includes(isa, dnnl::cpu_isa::avx2_vnni);
  } catch (...) {
    caps.isa = "unknown";
  }
  return caps;
}

struct Vgg16Graph::Impl {
  GraphPrecision precision = GraphPrecision::fp32;
  ConvAlgorithm algorithm = ConvAlgorithm::direct;
  const winograd::Kernels* kernels = nullptr;  // ours, for ConvAlgorithm::winograd
  CpuCapabilities cpu;
  int threads = 0;
  int team = 1;  // the OpenMP team our Winograd layers are planned for
  dnnl::engine engine{dnnl::engine::kind::cpu, 0};
  dnnl::stream stream{engine};
  AlignedBuffer input_buffer, activations[2], scratchpad;
  AlignedBuffer winograd_shared, winograd_threads, winograd_scratchpads;  // one slice per thread
  dnnl::memory input_mem, output_mem, scratchpad_mem;
  std::vector<Step> steps;
  int layout_reorders = 0;

  // release: the same convs, whose weights are freed layer by layer (or null to keep them).
  void build(const std::vector<VggConv>& convs, const Int8Ranges* ranges, std::vector<VggConv>* release);
  void add_conv(const VggConv& conv, int index, memory::desc& cur, const Int8Ranges* ranges,
                tag dst_tag = tag::any);
  void add_winograd(const VggConv& conv, int index, memory::desc& cur);
  void add_pool(const VggConv& conv, memory::desc& cur);
  void add_reorder(const std::string& name, const memory::desc& from, const memory::desc& to, float scale,
                   bool layout_only);
  void bind_memories();
  void bind_winograd();
  Status execute(ActivationObserver* observer) noexcept;
};

// Activation data type of conv `index` (its src and dst). In int8, conv1_1 stays fp32: its input is the signed
// mean-subtracted image with 3 channels (0.3 % of the FLOPs), and everything after it is u8 (post-ReLU).
static dt act_type(GraphPrecision p, int index) {
  if (p == GraphPrecision::bf16) return dt::bf16;
  if (p == GraphPrecision::int8 && index > 0) return dt::u8;
  return dt::f32;
}

void Vgg16Graph::Impl::add_reorder(const std::string& name, const memory::desc& from, const memory::desc& to,
                                   float scale, bool layout_only) {
  dnnl::primitive_attr attr = base_attr();
  if (scale != 1.f) attr.set_output_scales(0, {scale});
  dnnl::reorder::primitive_desc pd(engine, from, engine, to, attr);
  Step step;
  step.name = name;
  step.impl = pd.impl_info_str();
  step.primitive = dnnl::reorder(pd);
  step.src_md = from;
  step.dst_md = to;
  step.scratchpad_bytes = pd.scratchpad_desc().get_size();
  if (layout_only) ++layout_reorders;
  steps.push_back(std::move(step));
}

void Vgg16Graph::Impl::add_conv(const VggConv& conv, int index, memory::desc& cur, const Int8Ranges* ranges,
                                tag dst_tag) {
  const bool int8 = act_type(precision, index) == dt::u8;
  const dt act = act_type(precision, index);
  const dt wei = int8 ? dt::s8 : act;
  const int oc = conv.out_channels, ic = conv.in_channels;
  const int hw = static_cast<int>(cur.dims()[2]);
  const memory::dims w_dims{oc, ic, 3, 3}, b_dims{oc}, strides{1, 1}, pad{1, 1};
  // In int8 the last conv writes fp32 (dequantized by its output scale): pool5 is the product, so it keeps
  // full resolution instead of 255 levels.
  const bool last = index + 1 == kVggConvCount;
  const dt dst_type = int8 && last ? dt::f32 : act;
  const memory::desc dst_wanted(nchw_dims(oc, hw), dst_type, dst_tag);
  memory::desc dst_any = dst_wanted;
  const memory::desc w_any(w_dims, wei, tag::any), b_md(b_dims, dt::f32, tag::x);

  // int8 scales: activations are q = x * s (s = 255 / calibrated max); weights per output channel
  // q = w * s_w[c], with 7-bit weights where the CPU lacks VNNI (avoids vpmaddubsw's 16-bit saturation, as
  // oneDNN's int8 guide asks).
  std::vector<float> weight_scale(oc, 1.f), output_scale(oc, 1.f);
  float src_scale = 1.f;
  if (int8) {
    const float w_qmax = cpu.int8_vnni ? 127.f : 63.f;
    src_scale = kU8Max / std::max(ranges->conv_output_max[index - 1], 1e-6f);
    const float dst_scale = last ? 1.f : kU8Max / std::max(ranges->conv_output_max[index], 1e-6f);
    const size_t per_oc = static_cast<size_t>(ic) * 9;
    for (int c = 0; c < oc; ++c) {
      float m = 0.f;
      for (size_t i = 0; i < per_oc; ++i) m = std::max(m, std::fabs(conv.weight[c * per_oc + i]));
      weight_scale[c] = m > 0.f ? w_qmax / m : 1.f;
      output_scale[c] = dst_scale / (src_scale * weight_scale[c]);
    }
  }
  dnnl::primitive_attr attr = base_attr();
  if (int8) attr.set_output_scales(1 << 1, output_scale);
  dnnl::post_ops ops;
  ops.append_eltwise(1.f, dnnl::algorithm::eltwise_relu, 0.f, 0.f);
  attr.set_post_ops(ops);

  // oneDNN's Winograd kernels need 16-channel multiples: conv1_1 (3 channels) stays direct.
  const dnnl::algorithm conv_algorithm = algorithm == ConvAlgorithm::onednn_winograd && index > 0
                                             ? dnnl::algorithm::convolution_winograd
                                             : dnnl::algorithm::convolution_direct;
  auto make_pd = [&](const memory::desc& src) {
    dnnl::convolution_forward::desc d(dnnl::prop_kind::forward_inference, conv_algorithm, src, w_any, b_md, dst_any,
                                      strides, pad, pad);
    return dnnl::convolution_forward::primitive_desc(d, attr, engine);
  };
  // Prefer the layout the previous primitive produced (no reorder); accept it only if a real (non-reference)
  // kernel takes it, else let the convolution choose and reorder once.
  const memory::desc src_given(cur.dims(), act, tag::any);
  dnnl::convolution_forward::primitive_desc pd = make_pd(src_given);
  // A destination layout asked for (NHWC before our Winograd layers) that only the reference kernel writes
  // from the image's NCHW (oneDNN 2.6 on AVX2, for conv1_1's three input channels: 3.4 s a frame): take the
  // source in that layout too, or else let the convolution choose its layout and reorder its output once.
  bool reorder_output = false;
  if (dst_tag != tag::any && is_reference(pd.impl_info_str())) {
    // First the source in the same layout (the 2.4 MB image reordered, not the 51 MB output), then any.
    dnnl::convolution_forward::primitive_desc same = make_pd(memory::desc(cur.dims(), act, dst_tag));
    if (!is_reference(same.impl_info_str())) {
      pd = same;
    } else {
      dst_any = memory::desc(nchw_dims(oc, hw), dst_type, tag::any);
      dnnl::convolution_forward::primitive_desc chosen = make_pd(src_given);
      if (!is_reference(chosen.impl_info_str())) {
        pd = chosen;
        reorder_output = true;
      }
    }
  }
  const bool same_type = cur.data_type() == act;
  if (same_type && pd.src_desc() != cur) {
    try {
      dnnl::convolution_forward::primitive_desc fixed = make_pd(cur);
      if (!is_reference(fixed.impl_info_str())) pd = fixed;
    } catch (const dnnl::error&) {
      // no kernel takes that layout: keep the chosen one and reorder below
    }
  }
  if (pd.src_desc() != cur) {
    if (index == 0) {
      // The image enters in conv1_1's own layout and type: the preprocessing writes NCHW fp32 and, where the
      // kernel wants something else (bf16, blocked), this reorder is the preprocessing's last step.
      add_reorder("input", cur, pd.src_desc(), 1.f, /*layout_only=*/false);
    } else if (same_type) {
      add_reorder(conv.name + ".layout", cur, pd.src_desc(), 1.f, /*layout_only=*/true);
    } else {
      // Entering u8 after the fp32 conv1_1 (int8): quantize with conv1_1's output scale.
      add_reorder(conv.name + ".quantize", cur, pd.src_desc(), src_scale, /*layout_only=*/false);
    }
  }

  // Weights (quantized per channel for int8) and bias into the layout the kernel wants, once.
  dnnl::memory weights(pd.weights_desc(), engine);
  if (int8) {
    std::vector<int8_t> q(conv.weight.size());
    const size_t per_oc = static_cast<size_t>(ic) * 9;
    for (int c = 0; c < oc; ++c)
      for (size_t i = 0; i < per_oc; ++i)
        q[c * per_oc + i] = static_cast<int8_t>(std::lround(conv.weight[c * per_oc + i] * weight_scale[c]));
    dnnl::memory user(memory::desc(w_dims, dt::s8, tag::oihw), engine, q.data());
    dnnl::reorder(user, weights).execute(stream, user, weights);
  } else {
    dnnl::memory user(memory::desc(w_dims, dt::f32, tag::oihw), engine, const_cast<float*>(conv.weight.data()));
    dnnl::reorder(user, weights).execute(stream, user, weights);
  }
  stream.wait();
  dnnl::memory bias(b_md, engine);
  auto* b = static_cast<float*>(bias.get_data_handle());
  // oneDNN's int8 convolution adds the bias to the s32 accumulator before the output scale.
  for (int c = 0; c < oc; ++c) b[c] = int8 ? conv.bias[c] * src_scale * weight_scale[c] : conv.bias[c];

  Step step;
  step.name = conv.name;
  step.impl = pd.impl_info_str();
  step.primitive = dnnl::convolution_forward(pd);
  step.src_md = pd.src_desc();
  step.dst_md = pd.dst_desc();
  step.extra_args = {{DNNL_ARG_WEIGHTS, weights}, {DNNL_ARG_BIAS, bias}};
  step.conv_index = index;
  step.scratchpad_bytes = pd.scratchpad_desc().get_size();
  steps.push_back(std::move(step));
  cur = pd.dst_desc();
  if (reorder_output) {
    add_reorder(conv.name + ".layout", cur, dst_wanted, 1.f, /*layout_only=*/true);
    cur = dst_wanted;
  }
}

// Our Winograd layer as a step: NHWC in (the previous step's output), NHWC out, with the pool after it fused.
void Vgg16Graph::Impl::add_winograd(const VggConv& conv, int index, memory::desc& cur) {
  const memory::dims d = cur.dims();
  const int c = static_cast<int>(d[1]), h = static_cast<int>(d[2]), w = static_cast<int>(d[3]);
  if (c != conv.in_channels) throw std::runtime_error(conv.name + ": input channels do not match the previous layer");
  const memory::desc src_md(d, dt::f32, tag::nhwc);
  if (cur != src_md) add_reorder(conv.name + ".layout", cur, src_md, 1.f, /*layout_only=*/true);
  Step step;
  step.name = conv.name;
  step.winograd = winograd::Conv::create(conv, h, w, *kernels, team, engine);
  step.impl = step.winograd->describe();
  step.src_md = src_md;
  step.dst_md = memory::desc({1, conv.out_channels, step.winograd->out_height(), step.winograd->out_width()}, dt::f32,
                             tag::nhwc);
  step.conv_index = index;
  steps.push_back(std::move(step));
  cur = steps.back().dst_md;
}

void Vgg16Graph::Impl::add_pool(const VggConv& conv, memory::desc& cur) {
  const memory::dims d = cur.dims();
  const memory::desc dst_any({d[0], d[1], d[2] / 2, d[3] / 2}, cur.data_type(), tag::any);
  dnnl::pooling_forward::desc desc(dnnl::prop_kind::forward_inference, dnnl::algorithm::pooling_max, cur, dst_any,
                                   {2, 2}, {2, 2}, {0, 0}, {0, 0});
  dnnl::pooling_forward::primitive_desc pd(desc, base_attr(), engine);
  Step step;
  step.name = conv.name + ".pool";
  step.impl = pd.impl_info_str();
  step.primitive = dnnl::pooling_forward(pd);
  step.src_md = cur;
  step.dst_md = pd.dst_desc();
  step.scratchpad_bytes = pd.scratchpad_desc().get_size();
  steps.push_back(std::move(step));
  cur = pd.dst_desc();
}

void Vgg16Graph::Impl::build(const std::vector<VggConv>& convs, const Int8Ranges* ranges,
                             std::vector<VggConv>* release) {
  auto done_with = [&](int i) {
    if (release != nullptr) std::vector<float>().swap((*release)[i].weight);
  };
  const memory::desc input_md(nchw_dims(3, kFrameSize), dt::f32, tag::nchw);
  memory::desc cur = input_md;
  for (int i = 0; i < kVggConvCount; ++i) {
    if (algorithm == ConvAlgorithm::winograd && i > 0) {
      add_winograd(convs[i], i, cur);  // the pool is fused
      done_with(i);
      continue;
    }
    // Before our Winograd layers, conv1_1 writes NHWC itself (no reorder of its 51 MB output).
    add_conv(convs[i], i, cur, ranges, algorithm == ConvAlgorithm::winograd ? tag::nhwc : tag::any);
    done_with(i);
    if (convs[i].pool_after) add_pool(convs[i], cur);
  }
  // pool5 -> region-major [row][col][channel] floats (NHWC with N = 1); converts bf16, int8 is fp32 already.
  const memory::desc output_md(nchw_dims(kFeatureChannels, kGridSize), dt::f32, tag::nhwc);
  if (algorithm != ConvAlgorithm::winograd) add_reorder("output", cur, output_md, 1.f, /*layout_only=*/false);
#if defined(__GLIBC__)
  // The released fp32 weights went back to the heap, where glibc keeps them resident (blocks below its mmap
  // threshold, which grows as large blocks are freed). Return those pages before the activation buffers
  // (fresh mappings) are made, so the two never add up.
  if (release != nullptr) malloc_trim(0);
#endif
  bind_memories();
  bind_winograd();
}

// Gives every step its source and destination: the input buffer, then two activation buffers used in turn,
// then the caller's feature array (set per run). One scratchpad serves all steps (they run one at a time).
void Vgg16Graph::Impl::bind_memories() {
  // Step i writes activations[i % 2] (the last one writes the caller's features): each buffer is as large as
  // the largest output it holds.
  size_t largest[2] = {0, 0}, scratch = 0;
  for (size_t i = 0; i < steps.size(); ++i) {
    if (i + 1 < steps.size()) largest[i % 2] = std::max(largest[i % 2], steps[i].dst_md.get_size());
    scratch = std::max(scratch, steps[i].scratchpad_bytes);
  }
  const memory::desc input_md(nchw_dims(3, kFrameSize), dt::f32, tag::nchw);
  input_buffer.allocate(input_md.get_size());
  activations[0].allocate(largest[0]);
  activations[1].allocate(largest[1]);
  scratchpad.allocate(scratch);
  input_mem = dnnl::memory(input_md, engine, input_buffer.data);
  scratchpad_mem = dnnl::memory(memory::desc({static_cast<memory::dim>(scratchpad.bytes)}, dt::u8, tag::x), engine,
                                scratchpad.data);
  dnnl::memory prev = input_mem;
  for (size_t i = 0; i < steps.size(); ++i) {
    Step& s = steps[i];
    s.src = prev;  // each step's source descriptor is its predecessor's destination descriptor
    if (i + 1 == steps.size()) {
      output_mem = dnnl::memory(s.dst_md, engine, DNNL_MEMORY_NONE);
      s.dst = output_mem;
    } else {
      s.dst = dnnl::memory(s.dst_md, engine, activations[i % 2].data);
    }
    prev = s.dst;
    if (s.winograd) continue;  // takes the pointers of src and dst at run time
    const bool is_reorder = s.primitive.get_kind() == dnnl::primitive::kind::reorder;
    s.args.push_back({is_reorder ? DNNL_ARG_FROM : DNNL_ARG_SRC, s.src.get()});
    s.args.push_back({is_reorder ? DNNL_ARG_TO : DNNL_ARG_DST, s.dst.get()});
    for (auto& [arg, mem] : s.extra_args) s.args.push_back({arg, mem.get()});
    s.args.push_back({DNNL_ARG_SCRATCHPAD, scratchpad_mem.get()});
  }
}

// One workspace for all our Winograd layers (they run one after another): the largest shared buffer and, per
// thread of the team, the largest thread slice and scratchpad any layer asks for.
void Vgg16Graph::Impl::bind_winograd() {
  winograd::WorkspaceNeeds most;
  for (const Step& s : steps) {
    if (!s.winograd) continue;
    const winograd::WorkspaceNeeds n = s.winograd->needs();
    most.shared_floats = std::max(most.shared_floats, n.shared_floats);
    most.thread_floats = std::max(most.thread_floats, n.thread_floats);
    most.thread_scratchpad_bytes = std::max(most.thread_scratchpad_bytes, n.thread_scratchpad_bytes);
  }
  if (most.thread_floats == 0) return;
  const size_t thread_bytes = (most.thread_floats * sizeof(float) + 63) / 64 * 64;
  const size_t scratch_bytes = (std::max<size_t>(most.thread_scratchpad_bytes, 1) + 63) / 64 * 64;
  winograd_shared.allocate(most.shared_floats * sizeof(float));
  winograd_threads.allocate(thread_bytes * team);
  winograd_scratchpads.allocate(scratch_bytes * team);
  winograd::Workspace w;
  w.shared = static_cast<float*>(winograd_shared.data);
  for (int t = 0; t < team; ++t) {
    w.thread.push_back(reinterpret_cast<float*>(static_cast<char*>(winograd_threads.data) + t * thread_bytes));
    w.thread_scratchpad.push_back(static_cast<char*>(winograd_scratchpads.data) + t * scratch_bytes);
  }
  for (Step& s : steps)
    if (s.winograd) s.winograd->bind(w);
}

Status Vgg16Graph::Impl::execute(ActivationObserver* observer) noexcept {
  set_openmp_threads(threads);
  for (const Step& s : steps) {
    if (s.winograd) {
      // Our layer runs on this thread's OpenMP team; oneDNN's work before it must have finished.
      void *src = nullptr, *dst = nullptr;
      if (dnnl_stream_wait(stream.get()) != dnnl_success || dnnl_memory_get_data_handle(s.src.get(), &src) != dnnl_success ||
          dnnl_memory_get_data_handle(s.dst.get(), &dst) != dnnl_success)
        return Status::Error(StatusCode::internal, "oneDNN stream failed before %s", s.name.c_str());
      if (Status st = s.winograd->run(static_cast<const float*>(src), static_cast<float*>(dst)); !st) return st;
      continue;
    }
    const dnnl_status_t st = dnnl_primitive_execute(s.primitive.get(), stream.get(), static_cast<int>(s.args.size()),
                                                    s.args.data());
    if (st != dnnl_success)
      return Status::Error(StatusCode::internal, "oneDNN failed in %s (status %d)", s.name.c_str(), static_cast<int>(st));
    if (observer != nullptr && s.conv_index >= 0) {
      if (dnnl_stream_wait(stream.get()) != dnnl_success)
        return Status::Error(StatusCode::internal, "oneDNN stream failed after %s", s.name.c_str());
      observer->observe(s.conv_index, static_cast<const float*>(s.dst.get_data_handle()),
                        s.dst_md.get_size() / sizeof(float));
    }
  }
  if (dnnl_stream_wait(stream.get()) != dnnl_success)
    return Status::Error(StatusCode::internal, "oneDNN stream failed");
  return Status::Ok();
}

Vgg16Graph::Vgg16Graph(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Vgg16Graph::~Vgg16Graph() = default;

namespace {
Status build_graph(const std::vector<VggConv>& convs, std::vector<VggConv>* release, GraphPrecision precision,
                   const Int8Ranges* ranges, int threads, ConvAlgorithm algorithm, winograd::KernelChoice kernel,
                   std::unique_ptr<Vgg16Graph::Impl>& out) noexcept;
}  // namespace

Status Vgg16Graph::build(const std::vector<VggConv>& convs, GraphPrecision precision, const Int8Ranges* ranges,
                         int threads, std::unique_ptr<Vgg16Graph>& out, ConvAlgorithm algorithm,
                         winograd::KernelChoice kernel) noexcept {
  std::unique_ptr<Impl> impl;
  const Status st = build_graph(convs, nullptr, precision, ranges, threads, algorithm, kernel, impl);
  if (st) out.reset(new Vgg16Graph(std::move(impl)));
  return st;
}

Status Vgg16Graph::build(std::vector<VggConv>&& convs, GraphPrecision precision, const Int8Ranges* ranges,
                         int threads, std::unique_ptr<Vgg16Graph>& out, ConvAlgorithm algorithm,
                         winograd::KernelChoice kernel) noexcept {
  std::unique_ptr<Impl> impl;
  const Status st = build_graph(convs, &convs, precision, ranges, threads, algorithm, kernel, impl);
  if (st) out.reset(new Vgg16Graph(std::move(impl)));
  return st;
}

namespace {
Status build_graph(const std::vector<VggConv>& convs, std::vector<VggConv>* release, GraphPrecision precision,
                   const Int8Ranges* ranges, int threads, ConvAlgorithm algorithm, winograd::KernelChoice kernel,
                   std::unique_ptr<Vgg16Graph::Impl>& out) noexcept {
  if (convs.size() != kVggConvCount)
    return Status::Error(StatusCode::bad_trunk, "the oneDNN graph needs VGG16's 13 convolutions, got %zu", convs.size());
  const CpuCapabilities cpu = cpu_capabilities();
  if (precision == GraphPrecision::bf16 && !cpu.native_bf16)
    return Status::Error(StatusCode::unsupported,
                         "bf16 needs a CPU with native bf16 (avx512_core_bf16 or AMX); oneDNN reports %s",
                         cpu.isa.c_str());
  if (precision == GraphPrecision::int8 && ranges == nullptr)
    return Status::Error(StatusCode::unsupported, "int8 needs calibration ranges");
  if (algorithm != ConvAlgorithm::direct && precision != GraphPrecision::fp32)
    return Status::Error(StatusCode::unsupported, "the %s convolution runs fp32 only, not %s",
                         conv_algorithm_name(algorithm), graph_precision_name(precision));
  const winograd::Kernels* kernels = nullptr;
  if (algorithm == ConvAlgorithm::winograd) {
    kernels = winograd::winograd_kernels(kernel);
    if (kernels == nullptr)
      return Status::Error(StatusCode::unsupported, "this CPU cannot run the requested Winograd kernel");
  }
  try {
    set_openmp_threads(threads);  // some kernels choose their blocking from the thread count at creation
    auto impl = std::make_unique<Vgg16Graph::Impl>();
    impl->precision = precision;
    impl->algorithm = algorithm;
    impl->kernels = kernels;
    impl->cpu = cpu;
    impl->threads = threads;
    impl->team = threads > 0 ? threads : openmp_max_threads();
    impl->build(convs, ranges, release);
    out = std::move(impl);
    return Status::Ok();
  } catch (const dnnl::error& e) {
    return Status::Error(StatusCode::unsupported, "oneDNN cannot build the %s %s trunk on %s: %s (status %d)",
                         graph_precision_name(precision), conv_algorithm_name(algorithm), cpu.isa.c_str(), e.what(),
                         static_cast<int>(e.status));
  } catch (const std::bad_alloc&) {
    return Status::Error(StatusCode::internal, "out of memory building the oneDNN trunk");
  } catch (const std::exception& e) {
    return Status::Error(StatusCode::internal, "building the oneDNN trunk: %s", e.what());
  }
}
}  // namespace

float* Vgg16Graph::input() noexcept { return static_cast<float*>(impl_->input_buffer.data); }

Status Vgg16Graph::run(float* features) noexcept {
  if (features == nullptr) return Status::Error(StatusCode::invalid_argument, "features is null");
  if (dnnl_memory_set_data_handle_v2(impl_->output_mem.get(), features, nullptr) != dnnl_success)
    return Status::Error(StatusCode::internal, "oneDNN rejected the feature buffer");
  return impl_->execute(nullptr);
}

Status Vgg16Graph::run_observed(float* features, ActivationObserver& observer) noexcept {
  if (impl_->precision != GraphPrecision::fp32 || impl_->algorithm != ConvAlgorithm::direct)
    return Status::Error(StatusCode::invalid_argument, "calibration runs the fp32 direct graph");
  if (features == nullptr) return Status::Error(StatusCode::invalid_argument, "features is null");
  if (dnnl_memory_set_data_handle_v2(impl_->output_mem.get(), features, nullptr) != dnnl_success)
    return Status::Error(StatusCode::internal, "oneDNN rejected the feature buffer");
  try {
    return impl_->execute(&observer);
  } catch (const std::exception& e) {
    return Status::Error(StatusCode::internal, "calibration observer: %s", e.what());
  }
}

GraphPrecision Vgg16Graph::precision() const noexcept { return impl_->precision; }
ConvAlgorithm Vgg16Graph::algorithm() const noexcept { return impl_->algorithm; }
const char* Vgg16Graph::winograd_kernel() const noexcept { return impl_->kernels ? impl_->kernels->name : ""; }
const char* Vgg16Graph::winograd_products() const noexcept {
  return impl_->kernels && impl_->kernels->products ? impl_->kernels->name : "oneDNN matmul";
}
const std::string& Vgg16Graph::isa() const noexcept { return impl_->cpu.isa; }
int Vgg16Graph::primitive_count() const noexcept { return static_cast<int>(impl_->steps.size()); }
int Vgg16Graph::executions_per_run() const noexcept {
  int n = 0;
  for (const Step& s : impl_->steps) n += s.winograd ? s.winograd->matmul_calls() : 1;
  return n;
}
int Vgg16Graph::layout_reorders() const noexcept { return impl_->layout_reorders; }

std::string Vgg16Graph::describe() const {
  std::ostringstream os;
  os << graph_precision_name(impl_->precision) << " " << conv_algorithm_name(impl_->algorithm) << " on " << impl_->cpu.isa << ", " << impl_->steps.size()
     << " primitives, " << impl_->layout_reorders << " layout reorders between layers\n";
  for (const Step& s : impl_->steps) os << "  " << s.name << ": " << s.impl << "\n";
  return os.str();
}

}  // namespace h2rat::onednn
