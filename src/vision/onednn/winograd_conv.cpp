#include "vision/onednn/winograd_conv.h"

#include <omp.h>

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <cstring>
#include <sstream>

#include <oneapi/dnnl/dnnl.hpp>

namespace h2rat::onednn::winograd {
namespace {

using dnnl::memory;
using tag = dnnl::memory::format_tag;
using dt = dnnl::memory::data_type;

// A thread's tile block (its transformed inputs and products) is sized to stay in a 1 MiB L2 cache, but
// has at least kMinBlockTiles rows: with 256 channels and more, fewer rows make the matmul itself slow. (A
// sweep of 0.75-4 MiB on the project's shared AVX-512 machine, noisy: small blocks did best for conv1_2, 48-58
// rows for conv3_x.)
constexpr size_t kThreadBlockBytes = size_t{3} << 18;  // 768 KiB
constexpr size_t kMinBlockTiles = 48;
// With our own AVX2 products (no brgemm), every block reads all 36 points' transformed filters again (9.4 MB
// for conv3_x) from L3: twice the rows halve that. One thread, this project's Zen 3 (512 KiB L2): conv3_x's
// products 473 -> 393 ms over the same frames at 96 rows, no better at 192; the frame 0.68 -> 0.65 s.
constexpr size_t kMinBlockTilesOwnProducts = 96;
// Above this, a layer's transformed filters are not kept (they would be 4x its weights: 19-38 MB each for
// conv4_x and conv5_x) but made per output-channel block from the raw weights on every frame.
constexpr size_t kMaxKeptFilterBytes = size_t{12} << 20;
// A thread's block of transformed filters in the output-channel schedule.
constexpr size_t kFilterBlockBytes = size_t{5} << 19;  // 2.5 MiB

int ceil_div(int a, int b) { return (a + b - 1) / b; }

// The 36 points of a transform are written (and read) as 36 streams a point stride apart (rows x channels).
// A stride that is a multiple of 4 KiB (112 tiles of 64 channels, say) puts all 36 in the same L1 sets, which
// thrash. oneDNN's fast matmul wants dense tensors, so the stride is not padded: the row count is made odd
// (channel counts are multiples of 16 here), which spreads the streams over the sets.
int odd(int rows) { return rows | 1; }

// [in][tap][out]: the 3x3 taps of consecutive output channels are contiguous (the filter kernels' input).
std::vector<float> taps_in_tap_out(const VggConv& conv) {
  const int c_in = conv.in_channels, c_out = conv.out_channels;
  std::vector<float> taps(static_cast<size_t>(c_in) * 9 * c_out);
  for (int k = 0; k < c_out; ++k)
    for (int c = 0; c < c_in; ++c)
      for (int t = 0; t < 9; ++t)
        taps[(static_cast<size_t>(c) * 9 + t) * c_out + k] = conv.weight[(static_cast<size_t>(k) * c_in + c) * 9 + t];
  return taps;
}

// oneDNN primitives pick their blocking from the team size at creation; ours run one per thread.
struct SingleThreadedCreation {
  int saved = omp_get_max_threads();
  SingleThreadedCreation() { omp_set_num_threads(1); }
  ~SingleThreadedCreation() { omp_set_num_threads(saved); }
};

}  // namespace

struct Conv::Impl {
  enum class Schedule { tile_blocks, channel_blocks };

  const Kernels* kernels = nullptr;
  std::string name;
  int in_channels = 0, out_channels = 0, height = 0, width = 0, threads = 1;
  bool pool = false;
  int tiles_x = 0, tiles = 0;
  Schedule schedule = Schedule::tile_blocks;
  int block_tiles = 0;     // rows of the matmul (tiles per block; all tiles for channel blocks)
  int block_channels = 0;  // columns of the matmul (out_channels for tile blocks)
  int blocks = 0;
  std::vector<float> bias;
  std::vector<float> taps;  // channel blocks: the raw weights, [in][tap][out]

  dnnl::engine engine;
  dnnl::matmul matmul;
  memory::desc src_md, weights_md, dst_md;
  memory packed_filters;  // tile blocks: U in the matmul's own layout
  std::vector<float> plain_filters;  // tile blocks with our own products: U per point in column panels
  size_t scratchpad_bytes = 0;

  struct Thread {
    float* v = nullptr;  // tile blocks: this thread's transformed inputs
    float* u = nullptr;  // channel blocks: this thread's transformed filters
    float* m = nullptr;  // the products
    float* scratch = nullptr;  // our own products: the packed copies
    dnnl::stream stream;
    memory src, weights, dst, scratchpad;
    dnnl_exec_arg_t args[4];
  };
  std::vector<Thread> team;
  float* shared_v = nullptr;  // channel blocks: the whole layer's transformed input

  size_t v_stride() const { return static_cast<size_t>(block_tiles) * in_channels; }
  size_t m_stride() const { return static_cast<size_t>(block_tiles) * block_channels; }
  size_t u_stride() const { return static_cast<size_t>(in_channels) * block_channels; }
  size_t v_floats() const { return kPoints * v_stride(); }
  // Where the transformed inputs and the products start: half a pixel past a 4 KiB boundary. The input
  // transform loads pixels (page-aligned activations) and stores points, all on a grid of one pixel modulo
  // 4 KiB; offset by half a pixel, its stores never share their low 12 address bits with the next vector's
  // loads, which would make those loads wait for them (4K aliasing). The same for the output transform's
  // loads of products and stores of pixels.
  static size_t half_pixel(int channels) { return (static_cast<size_t>(channels) / 2) % 1024 / 16 * 16; }
  static float* placed(float* p, size_t shift) {
    const uintptr_t page = (reinterpret_cast<uintptr_t>(p) + 4095) & ~uintptr_t{4095};
    return reinterpret_cast<float*>(page) + shift;
  }
  static constexpr size_t kPlacementSlack = 2048;  // floats: a page and a half-pixel shift, per buffer
  size_t m_floats() const { return kPoints * m_stride(); }
  size_t u_floats() const { return kPoints * u_stride(); }

  void plan(size_t filter_bytes) {
    tiles_x = ceil_div(width, kTile);
    tiles = ceil_div(height, kTile) * tiles_x;
    if (filter_bytes > kMaxKeptFilterBytes) {
      schedule = Schedule::channel_blocks;
      block_tiles = odd(tiles);  // an extra row when even: its products are never read
      const size_t per_channel = sizeof(float) * kPoints * in_channels;
      block_channels = static_cast<int>(std::max<size_t>(16, kFilterBlockBytes / per_channel / 16 * 16));
      block_channels = std::min(block_channels, out_channels);
      blocks = ceil_div(out_channels, block_channels);
    } else {
      schedule = Schedule::tile_blocks;
      block_channels = out_channels;
      const size_t per_tile = sizeof(float) * kPoints * (in_channels + out_channels);
      const size_t min_tiles = kernels->products != nullptr ? kMinBlockTilesOwnProducts : kMinBlockTiles;
      int target = static_cast<int>(std::clamp<size_t>(kThreadBlockBytes / per_tile, min_tiles, 4096));
      target = std::min(target, tiles);
      blocks = ceil_div(tiles, target);
      block_tiles = odd(ceil_div(tiles, blocks));  // even blocks: the last one is not a sliver
    }
  }

  void create_matmul() {
    const memory::dim batch = kPoints, rows = block_tiles, inner = in_channels, cols = block_channels;
    src_md = memory::desc({batch, rows, inner}, dt::f32, tag::abc);
    dst_md = memory::desc({batch, rows, cols}, dt::f32, tag::abc);
    const bool kept = schedule == Schedule::tile_blocks;
    const memory::desc weights_request({batch, inner, cols}, dt::f32, kept ? tag::any : tag::abc);
    dnnl::primitive_attr attr;
    attr.set_scratchpad_mode(dnnl::scratchpad_mode::user);
    SingleThreadedCreation single;
    dnnl::matmul::primitive_desc pd(dnnl::matmul::desc(src_md, weights_request, dst_md), attr, engine);
    weights_md = pd.weights_desc();
    scratchpad_bytes = pd.scratchpad_desc().get_size();
    matmul = dnnl::matmul(pd);
    matmul_impl = pd.impl_info_str();
    if (own_products())  // ours need only room for packed copies, rounded to a cache line per thread
      scratchpad_bytes = (sizeof(float) * products_scratch_floats(block_tiles, in_channels, block_channels,
                                                                  schedule == Schedule::tile_blocks) + 63) / 64 * 64;
  }
  std::string matmul_impl;
  bool own_products() const { return kernels->products != nullptr && block_channels % 8 == 0; }

  // Tile blocks: U = G g G^T for every filter, once, into the matmul's layout.
  void pack_filters(const std::vector<float>& raw_taps) {
    std::vector<float> plain(static_cast<size_t>(kPoints) * in_channels * out_channels);
    for (int c = 0; c < in_channels; ++c)
      run_filter(*kernels, FilterTaps{raw_taps.data() + static_cast<size_t>(c) * 9 * out_channels,
                                      static_cast<size_t>(out_channels),
                                      plain.data() + static_cast<size_t>(c) * out_channels,
                                      static_cast<size_t>(in_channels) * out_channels, out_channels});
    if (own_products()) {  // each point's U in our kernel's column panels
      plain_filters.resize(plain.size());
      const size_t per_point = static_cast<size_t>(in_channels) * out_channels;
      for (int p = 0; p < kPoints; ++p)
        pack_products_b(plain.data() + p * per_point, in_channels, out_channels, plain_filters.data() + p * per_point);
      return;
    }
    const memory::desc plain_md({kPoints, in_channels, out_channels}, dt::f32, tag::abc);
    memory user(plain_md, engine, plain.data());
    packed_filters = memory(weights_md, engine);
    dnnl::stream stream(engine);
    dnnl::reorder(user, packed_filters).execute(stream, user, packed_filters);
    stream.wait();
  }

  void input_tile(const float* src, int tile, float* dst, size_t point_stride) const {
    const int ty = tile / tiles_x, tx = tile % tiles_x;
    run_input_tile(*kernels, InputTile{src, height, width, static_cast<size_t>(in_channels), ty * kTile - 1,
                                       tx * kTile - 1, dst, point_stride, in_channels});
  }

  void output_tile(const float* m, size_t point_stride, int tile, int first_channel, int n, float* dst) const {
    const int ty = tile / tiles_x, tx = tile % tiles_x;
    run_output_tile(*kernels, OutputTile{m, point_stride, bias.data() + first_channel, dst + first_channel, height,
                                         width, static_cast<size_t>(out_channels), ty * kTile, tx * kTile, pool,
                                         n});
  }

  bool multiply(Thread& t) const {
    if (own_products()) {
      const bool kept = schedule == Schedule::tile_blocks;
      kernels->products(TileProducts{block_tiles, in_channels, block_channels, kept ? t.v : shared_v, v_stride(),
                                     kept ? plain_filters.data() : t.u, u_stride(), kept, t.m, m_stride(), t.scratch});
      return true;
    }
    return dnnl_primitive_execute(matmul.get(), t.stream.get(), 4, t.args) == dnnl_success;
  }

  bool tile_block(Thread& t, int block, const float* src, float* dst) const {
    const int first = block * block_tiles, count = std::min(block_tiles, tiles - first);
    for (int i = 0; i < count; ++i)
      input_tile(src, first + i, t.v + static_cast<size_t>(i) * in_channels, v_stride());
    if (!multiply(t)) return false;
    for (int i = 0; i < count; ++i)
      output_tile(t.m + static_cast<size_t>(i) * out_channels, m_stride(), first + i, 0, out_channels, dst);
    return true;
  }

  bool channel_block(Thread& t, int block, float* dst) const {
    const int first = block * block_channels, n = std::min(block_channels, out_channels - first);
    for (int c = 0; c < in_channels; ++c)
      run_filter(*kernels, FilterTaps{taps.data() + static_cast<size_t>(c) * 9 * out_channels + first,
                                      static_cast<size_t>(out_channels),
                                      t.u + static_cast<size_t>(c) * block_channels, u_stride(), n});
    if (!multiply(t)) return false;
    for (int i = 0; i < tiles; ++i)
      output_tile(t.m + static_cast<size_t>(i) * block_channels, m_stride(), i, first, n, dst);
    return true;
  }
};

Conv::Conv(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Conv::~Conv() = default;

std::unique_ptr<Conv> Conv::create(const VggConv& conv, int height, int width, const Kernels& kernels, int threads,
                                   const dnnl::engine& engine) {
  auto impl = std::make_unique<Impl>();
  impl->kernels = &kernels;
  impl->name = conv.name;
  impl->in_channels = conv.in_channels;
  impl->out_channels = conv.out_channels;
  impl->height = height;
  impl->width = width;
  impl->pool = conv.pool_after;
  impl->threads = std::max(threads, 1);
  impl->bias = conv.bias;
  impl->engine = engine;
  impl->plan(sizeof(float) * kPoints * static_cast<size_t>(conv.in_channels) * conv.out_channels);
  impl->create_matmul();
  std::vector<float> taps = taps_in_tap_out(conv);
  if (impl->schedule == Impl::Schedule::tile_blocks) {
    impl->pack_filters(taps);
  } else {
    impl->taps = std::move(taps);
  }
  impl->team.resize(impl->threads);
  for (Impl::Thread& t : impl->team) t.stream = dnnl::stream(impl->engine);
  return std::unique_ptr<Conv>(new Conv(std::move(impl)));
}

WorkspaceNeeds Conv::needs() const noexcept {
  WorkspaceNeeds n;
  const Impl& m = *impl_;
  if (m.schedule == Impl::Schedule::tile_blocks) {
    n.thread_floats = m.v_floats() + m.m_floats() + 2 * Impl::kPlacementSlack;
  } else {
    n.shared_floats = m.v_floats() + Impl::kPlacementSlack;
    n.thread_floats = m.u_floats() + m.m_floats() + 2 * Impl::kPlacementSlack;
  }
  n.thread_scratchpad_bytes = m.scratchpad_bytes;
  return n;
}

void Conv::bind(const Workspace& w) {
  Impl& m = *impl_;
  const bool kept = m.schedule == Impl::Schedule::tile_blocks;
  m.shared_v = kept ? nullptr : Impl::placed(w.shared, Impl::half_pixel(m.in_channels));
  const memory shared_src = kept ? memory() : memory(m.src_md, m.engine, m.shared_v);
  const memory::desc scratchpad_md({static_cast<memory::dim>(std::max<size_t>(m.scratchpad_bytes, 1))}, dt::u8,
                                   tag::x);
  for (int i = 0; i < m.threads; ++i) {
    Impl::Thread& t = m.team[i];
    float* base = w.thread.at(i);
    if (kept) {
      t.v = Impl::placed(base, Impl::half_pixel(m.in_channels));
      t.m = Impl::placed(t.v + m.v_floats(), Impl::half_pixel(m.out_channels));
    } else {
      t.u = Impl::placed(base, 0);
      t.m = Impl::placed(t.u + m.u_floats(), Impl::half_pixel(m.out_channels));
    }
    if (m.own_products()) {  // no oneDNN call: the pointers are all it needs
      t.scratch = reinterpret_cast<float*>(w.thread_scratchpad.at(i));
      continue;
    }
    t.src = kept ? memory(m.src_md, m.engine, t.v) : shared_src;
    t.weights = kept ? m.packed_filters : memory(m.weights_md, m.engine, t.u);
    t.dst = memory(m.dst_md, m.engine, t.m);
    t.scratchpad = memory(scratchpad_md, m.engine, w.thread_scratchpad.at(i));
    t.args[0] = {DNNL_ARG_SRC, t.src.get()};
    t.args[1] = {DNNL_ARG_WEIGHTS, t.weights.get()};
    t.args[2] = {DNNL_ARG_DST, t.dst.get()};
    t.args[3] = {DNNL_ARG_SCRATCHPAD, t.scratchpad.get()};
  }
}

Status Conv::run(const float* src, float* dst) noexcept {
  Impl& m = *impl_;
  if (m.team.empty() || (m.team[0].m == nullptr))
    return Status::Error(StatusCode::internal, "winograd %s: run before bind", m.name.c_str());
  std::atomic<bool> failed{false};
  const int team = std::min(m.threads, omp_get_max_threads());
#pragma omp parallel num_threads(team)
  {
    Impl::Thread& t = m.team[omp_get_thread_num()];
    if (m.schedule == Impl::Schedule::tile_blocks) {
#pragma omp for schedule(dynamic, 1)
      for (int b = 0; b < m.blocks; ++b)
        if (!m.tile_block(t, b, src, dst)) failed = true;
    } else {
      const size_t v_stride = m.v_stride();
#pragma omp for schedule(static)
      for (int i = 0; i < m.tiles; ++i)
        m.input_tile(src, i, m.shared_v + static_cast<size_t>(i) * m.in_channels, v_stride);
#pragma omp for schedule(dynamic, 1)
      for (int b = 0; b < m.blocks; ++b)
        if (!m.channel_block(t, b, dst)) failed = true;
    }
  }
  if (failed) return Status::Error(StatusCode::internal, "oneDNN matmul failed in winograd %s", m.name.c_str());
  return Status::Ok();
}

int Conv::matmul_calls() const noexcept { return impl_->blocks; }
int Conv::out_height() const noexcept { return impl_->pool ? impl_->height / 2 : impl_->height; }
int Conv::out_width() const noexcept { return impl_->pool ? impl_->width / 2 : impl_->width; }

std::string Conv::describe() const {
  const Impl& m = *impl_;
  std::ostringstream os;
  os << "winograd F(4x4,3x3) " << m.kernels->name << " transforms, ";
  if (m.schedule == Impl::Schedule::tile_blocks)
    os << m.blocks << " blocks of " << m.block_tiles << " tiles, filters kept";
  else
    os << m.blocks << " blocks of " << m.block_channels << " output channels, filters per frame";
  os << (m.pool ? ", ReLU + max pool fused" : ", ReLU fused") << "; products "
     << (m.own_products() ? std::string(m.kernels->name) + " (ours)" : "oneDNN matmul " + m.matmul_impl);
  return os.str();
}

}  // namespace h2rat::onednn::winograd
