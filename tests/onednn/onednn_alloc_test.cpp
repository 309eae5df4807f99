// What encoding a frame allocates. This executable replaces malloc and its relatives (every allocation of the
// process, from any library or thread, goes through them) and counts what a warmed-up encoder allocates.
//
// Our code allocates nothing per frame: primitives, weights, activations, scratchpad and the Winograd layers'
// workspace are made at open.
// Two libraries below us still do, and the tests pin exactly that, so any buffer we add per frame fails them:
//   - oneDNN 2.6's dnnl_primitive_execute copies its arguments into a std::unordered_map on every call (about
//     six blocks of ~50 bytes per primitive), which its public API gives no way around;
//   - OpenCV's cv::resize (in the shared preprocessing) allocates its interpolation tables per call.
#include <gtest/gtest.h>

#include <atomic>
#include <cerrno>
#include <cstdlib>

#include "h2rat/vision.h"
#include "onednn_test_support.h"
#include "vision/onednn/vgg16_graph.h"
#include "vision/onednn/vgg16_weights.h"

extern "C" {
void* __libc_malloc(size_t size);
void* __libc_calloc(size_t count, size_t size);
void* __libc_realloc(void* ptr, size_t size);
void* __libc_memalign(size_t alignment, size_t size);
}

namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};
std::atomic<long> g_bytes{0};
std::atomic<long> g_largest{0};

void note(size_t size) {
  if (!g_counting.load(std::memory_order_relaxed)) return;
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  g_bytes.fetch_add(static_cast<long>(size), std::memory_order_relaxed);
  long seen = g_largest.load(std::memory_order_relaxed);
  while (static_cast<long>(size) > seen && !g_largest.compare_exchange_weak(seen, static_cast<long>(size))) {
  }
}

struct Counted {
  long allocations = 0, bytes = 0, largest = 0;
};

template <typename F>
Counted count_allocations(F&& f) {
  g_allocations = 0;
  g_bytes = 0;
  g_largest = 0;
  g_counting = true;
  f();
  g_counting = false;
  return {g_allocations.load(), g_bytes.load(), g_largest.load()};
}
}  // namespace

extern "C" void* malloc(size_t size) {
  note(size);
  return __libc_malloc(size);
}
extern "C" void* calloc(size_t count, size_t size) {
  note(count * size);
  return __libc_calloc(count, size);
}
extern "C" void* realloc(void* ptr, size_t size) {
  note(size);
  return __libc_realloc(ptr, size);
}
extern "C" void* memalign(size_t alignment, size_t size) {
  note(size);
  return __libc_memalign(alignment, size);
}
extern "C" void* aligned_alloc(size_t alignment, size_t size) {
  note(size);
  return __libc_memalign(alignment, size);
}
extern "C" int posix_memalign(void** out, size_t alignment, size_t size) {
  note(size);
  *out = __libc_memalign(alignment, size);
  return *out != nullptr ? 0 : ENOMEM;
}

namespace h2rat {
namespace {

// Per primitive, oneDNN's argument map: a bucket array and one node per argument (src, dst, weights, bias,
// scratchpad), each well under a cache page.
constexpr long kMaxAllocationsPerPrimitive = 8;
constexpr long kLargestOnednnAllocation = 1024;
// Far below the smallest tensor of the trunk (pool5 alone is 401 KB): no activation or feature buffer.
constexpr long kLargestEncodeAllocation = 64 * 1024;
// A whole encode: oneDNN's maps (~6 per primitive, 19-20 primitives) plus cv::resize's tables and whatever
// OpenCV's thread pool does for them (its count varies by a few blocks with scheduling).
constexpr long kMaxEncodeAllocations = 200;
constexpr long kMaxEncodeBytes = 128 * 1024;

std::unique_ptr<onednn::Vgg16Graph> build_graph(onednn::GraphPrecision precision,
                                                onednn::ConvAlgorithm algorithm = onednn::ConvAlgorithm::direct) {
  const std::string trunk = onednn_test::trunk_or_empty();
  if (trunk.empty()) return nullptr;
  std::vector<onednn::VggConv> convs;
  EXPECT_TRUE(onednn::read_vgg16_convs(trunk, convs).ok());
  onednn::Int8Ranges ranges;  // any positive clips: this test is about memory, not accuracy
  ranges.conv_output_max.fill(100.f);
  std::unique_ptr<onednn::Vgg16Graph> graph;
  const Status st = onednn::Vgg16Graph::build(convs, precision, &ranges, 2, graph, algorithm);
  EXPECT_TRUE(st.ok()) << st.message();
  return graph;
}

void expect_graph_creates_no_buffers(onednn::GraphPrecision precision,
                                     onednn::ConvAlgorithm algorithm = onednn::ConvAlgorithm::direct) {
  std::unique_ptr<onednn::Vgg16Graph> graph = build_graph(precision, algorithm);
  if (!graph) GTEST_SKIP() << onednn_test::kNoTrunk;
  std::fill(graph->input(), graph->input() + 3 * kFrameSize * kFrameSize, 10.f);
  std::vector<float> features(kFeatureCount);
  ASSERT_TRUE(graph->run(features.data()).ok());  // warm-up: OpenMP starts its threads
  Counted runs[3];
  for (Counted& c : runs) c = count_allocations([&] { EXPECT_TRUE(graph->run(features.data()).ok()); });
  std::printf("  %s %s graph run: %ld allocations, %ld bytes, largest %ld (%d primitives, %d executions)\n",
              onednn::graph_precision_name(precision), onednn::conv_algorithm_name(algorithm), runs[0].allocations,
              runs[0].bytes, runs[0].largest, graph->primitive_count(), graph->executions_per_run());
  for (const Counted& c : runs) {
    EXPECT_EQ(c.allocations, runs[0].allocations) << "allocations per run must not change";
    EXPECT_LE(c.allocations, kMaxAllocationsPerPrimitive * graph->executions_per_run());
    EXPECT_LE(c.largest, kLargestOnednnAllocation) << "a buffer is allocated per run";
  }
}

TEST(OnednnAllocations, Fp32GraphRunCreatesNoBuffers) { expect_graph_creates_no_buffers(onednn::GraphPrecision::fp32); }
TEST(OnednnAllocations, Int8GraphRunCreatesNoBuffers) { expect_graph_creates_no_buffers(onednn::GraphPrecision::int8); }
// Our Winograd layers take every buffer from the workspace planned at build; oneDNN's argument maps remain,
// one set per matmul call.
TEST(OnednnAllocations, WinogradGraphRunCreatesNoBuffers) {
  expect_graph_creates_no_buffers(onednn::GraphPrecision::fp32, onednn::ConvAlgorithm::winograd);
}

// An encode of each fp32 algorithm. Winograd adds oneDNN's argument maps of its matmul calls (as many as the
// same graph built here says), each set well under a cache page: the bound grows by that, never by a buffer.
void expect_encode_allocates_only_small_bookkeeping(Algorithm algorithm) {
  const std::string trunk = onednn_test::trunk_or_empty();
  if (trunk.empty()) GTEST_SKIP() << onednn_test::kNoTrunk;
  long extra_executions = 0;
  if (algorithm == Algorithm::winograd) {
    std::unique_ptr<onednn::Vgg16Graph> graph = build_graph(onednn::GraphPrecision::fp32, onednn::ConvAlgorithm::winograd);
    ASSERT_TRUE(graph);
    extra_executions = graph->executions_per_run();
  }
  EncoderOptions options;
  options.trunk_path = trunk;
  options.backend = Backend::onednn;
  options.precision = Precision::fp32;
  options.algorithm = algorithm;
  options.threads = 2;
  std::unique_ptr<FrameEncoder> encoder;
  const Status st = FrameEncoder::open(options, encoder);
  ASSERT_TRUE(st.ok()) << st.message();
  ASSERT_EQ(encoder->info().algorithm, algorithm);
  // A frame of the camera's size and type; the first encode sizes the preprocessing's scratch images.
  cv::Mat image(480, 640, CV_8UC3);
  cv::randu(image, 0, 256);
  std::vector<float> features(kFeatureCount);
  ASSERT_TRUE(encoder->encode(image, features.data()).ok());
  Counted runs[4];
  for (Counted& c : runs)
    c = count_allocations([&] { EXPECT_TRUE(encoder->encode(image, features.data()).ok()); });
  for (const Counted& c : runs) {
    std::printf("  %s encode: %ld allocations, %ld bytes, largest %ld\n", algorithm_name(algorithm), c.allocations,
                c.bytes, c.largest);
    EXPECT_LE(c.allocations, kMaxEncodeAllocations + kMaxAllocationsPerPrimitive * extra_executions);
    EXPECT_LE(c.bytes, kMaxEncodeBytes + kLargestOnednnAllocation * extra_executions);
    EXPECT_LE(c.largest, kLargestEncodeAllocation) << "a tensor-sized buffer is allocated per frame";
  }
}

TEST(OnednnAllocations, EncodeAllocatesOnlySmallBookkeeping) {
  expect_encode_allocates_only_small_bookkeeping(Algorithm::direct);
}
TEST(OnednnAllocations, WinogradEncodeAllocatesOnlySmallBookkeeping) {
  expect_encode_allocates_only_small_bookkeeping(Algorithm::winograd);
}

}  // namespace
}  // namespace h2rat
