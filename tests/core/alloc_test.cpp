// Proves that Workspace::encode and Workspace::assess perform no heap allocation once the workspace and frame
// exist. This executable replaces the global operator new/delete and (outside sanitizer builds, whose runtime
// owns malloc) malloc/calloc/realloc/free and the aligned variants, counting every call made while counting is
// on. Eigen allocates through std::malloc and the C++ library through operator new, so both paths are seen.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include <Eigen/Core>

#include "model_builder.h"

#if defined(__SANITIZE_ADDRESS__)
#define H2RAT_COUNT_MALLOC 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define H2RAT_COUNT_MALLOC 0
#endif
#endif
#ifndef H2RAT_COUNT_MALLOC
#define H2RAT_COUNT_MALLOC 1
#endif

namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};
inline void note() {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace

#if H2RAT_COUNT_MALLOC
// glibc's own entry points, so the replacements can forward without recursion.
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void __libc_free(void*);

void* malloc(std::size_t n) {
  note();
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t size) {
  note();
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t n) {
  note();
  return __libc_realloc(p, n);
}
void free(void* p) { __libc_free(p); }
void* memalign(std::size_t alignment, std::size_t n) {
  note();
  return __libc_memalign(alignment, n);
}
void* aligned_alloc(std::size_t alignment, std::size_t n) {
  note();
  return __libc_memalign(alignment, n);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t n) {
  note();
  *out = __libc_memalign(alignment, n);
  return *out ? 0 : ENOMEM;
}
}
#endif

void* operator new(std::size_t n) {
  note();
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  note();
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  note();
  return std::malloc(n ? n : 1);
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  note();
  return std::malloc(n ? n : 1);
}
void* operator new(std::size_t n, std::align_val_t a) {
  note();
  void* p = nullptr;
  if (posix_memalign(&p, static_cast<std::size_t>(a), n ? n : 1) != 0) throw std::bad_alloc();
  return p;
}
void* operator new[](std::size_t n, std::align_val_t a) { return operator new(n, a); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }

namespace h2rat {
namespace {

// Counts allocations made by f().
template <typename F>
long allocations_during(F&& f) {
  g_allocations = 0;
  g_counting = true;
  f();
  g_counting = false;
  return g_allocations.load();
}

TEST(Allocations, TheCounterSeesAllocations) {
  // Guards against a counter that cannot fail.
  EXPECT_GE(allocations_during([] {
              int* volatile p = new int(3);
              delete p;
            }),
            1);
#if H2RAT_COUNT_MALLOC
  EXPECT_GE(allocations_during([] {
              void* volatile p = std::malloc(64);
              std::free(p);
            }),
            1);
  EXPECT_GE(allocations_during([] { Eigen::MatrixXf m(300, 300); m.setZero(); }), 1);
#endif
}

// A model of realistic size, so that encode's products are big enough for Eigen's blocked GEMM (whose
// packing buffers go to the heap when they exceed EIGEN_STACK_ALLOCATION_LIMIT).
void check_no_allocation(const ModelDims& dims, Recurrent recurrent);

// Every form of W_hh (and auto's choice) runs its own kernels: each is checked.
void check_no_allocation(const ModelDims& dims) {
  for (Recurrent r : {Recurrent::fp32, Recurrent::fp16, Recurrent::bf16, Recurrent::int8, Recurrent::automatic}) {
    SCOPED_TRACE(recurrent_name(r));
    check_no_allocation(dims, r);
  }
}

void check_no_allocation(const ModelDims& dims, Recurrent recurrent) {
  const std::vector<std::uint8_t> bytes = testing::random_model(dims, 3).bytes();
  std::shared_ptr<const Model> model;
  LoadOptions options;
  options.recurrent = recurrent;
  ASSERT_TRUE(Model::load_from_memory(bytes.data(), bytes.size(), model, options));
  Workspace ws(model);
  EncodedFrame frame(model);
  const std::vector<float> f1 = testing::random_features(1), f2 = testing::random_features(2);
  std::string longest;
  for (int i = 0; i < 40; ++i) longest += "qa qb, don't ";
  Assessment a;
  Status s;
  bool all_ok = true;
  // The very first calls on the fresh workspace count too.
  const long n = allocations_during([&] {
    all_ok &= static_cast<bool>(ws.encode(f1.data(), f1.size(), frame));
    all_ok &= static_cast<bool>(ws.assess(frame, "qa qb qc unknownword", a));
    AssessOptions border;
    border.border = 2;
    all_ok &= static_cast<bool>(ws.assess(frame, longest, a, border));
    frame.region_entity.fill(-1);
    all_ok &= static_cast<bool>(ws.encode(f2.data(), f2.size(), frame));
    for (int i = 0; i < 20; ++i) all_ok &= static_cast<bool>(ws.assess(frame, "qd qe", a));
    // Errors are reported without allocating too.
    s = ws.assess(frame, "", a);
    s = ws.encode(f1.data(), 7, frame);
  });
  EXPECT_TRUE(all_ok);
  EXPECT_FALSE(s);
  EXPECT_EQ(n, 0) << "heap allocations during encode/assess";
}

TEST(Allocations, NoneInEncodeOrAssessSmallModel) { check_no_allocation(testing::small_dims()); }

TEST(Allocations, NoneInEncodeOrAssessRealisticModel) {
  ModelDims dims;
  dims.vocab_size = 400;
  dims.embed_dim = 300;
  dims.hidden_dim = 512;
  dims.attention_dim = 512;
  check_no_allocation(dims);
}

// The optional context window keeps every region's h and multiplies it by C: still no allocation.
TEST(Allocations, NoneInEncodeOrAssessWithContextAndPosition) {
  ModelDims dims;
  dims.vocab_size = 400;
  dims.embed_dim = 64;
  dims.hidden_dim = 256;
  dims.attention_dim = 128;
  dims.context_kernel = 5;
  dims.position = 1;
  check_no_allocation(dims);
}

}  // namespace
}  // namespace h2rat
