// The portable Winograd transforms (one channel at a time) and the choice of kernel for this CPU.
#include "vision/onednn/winograd_kernels.h"

#include <cstdlib>
#include <cstring>

namespace h2rat::onednn::winograd {

#if defined(__x86_64__)
// Defined in winograd_kernels_avx2.cpp / winograd_kernels_avx512.cpp, compiled for those ISAs.
extern const Kernels avx2_table;
extern const Kernels avx512_table;
#endif

namespace {

using V = float;
constexpr int kLanes = 1;
inline V load(const float* p) { return *p; }
inline void store(float* p, V v) { *p = v; }
inline V zero() { return 0.f; }
inline V add(V a, V b) { return a + b; }
inline V sub(V a, V b) { return a - b; }
inline V scale(V a, float s) { return a * s; }
inline V madd(V a, float s, V c) { return a * s + c; }
inline V vmax(V a, V b) { return a > b ? a : b; }

#include "vision/onednn/winograd_transforms.inl"

const Kernels generic_table{"generic", kLanes, input_tile, output_tile, filter, nullptr};

bool cpu_has_avx2_fma() noexcept {
#if defined(__x86_64__)
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
#else
  return false;
#endif
}

bool cpu_has_avx512f() noexcept {
#if defined(__x86_64__)
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx512f") && cpu_has_avx2_fma();
#else
  return false;
#endif
}

}  // namespace

const Kernels& generic_kernels() noexcept { return generic_table; }

const Kernels* avx2_kernels() noexcept {
#if defined(__x86_64__)
  return cpu_has_avx2_fma() ? &avx2_table : nullptr;
#else
  return nullptr;
#endif
}

const Kernels* avx512_kernels() noexcept {
#if defined(__x86_64__)
  return cpu_has_avx512f() ? &avx512_table : nullptr;
#else
  return nullptr;
#endif
}

const Kernels* winograd_kernels(KernelChoice choice) noexcept {
  if (choice == KernelChoice::automatic) {
    const char* forced = std::getenv("H2RAT_WINOGRAD_KERNEL");
    if (forced != nullptr && std::strcmp(forced, "generic") == 0) return &generic_table;
    if (forced != nullptr && std::strcmp(forced, "avx2") == 0 && avx2_kernels()) return avx2_kernels();
    if (const Kernels* k = avx512_kernels()) return k;
    if (const Kernels* k = avx2_kernels()) return k;
    return &generic_table;
  }
  switch (choice) {
    case KernelChoice::generic: return &generic_table;
    case KernelChoice::avx2: return avx2_kernels();
    case KernelChoice::avx512: return avx512_kernels();
    case KernelChoice::automatic: break;
  }
  return nullptr;
}

void pack_products_b(const float* b, int inner, int cols, float* out) noexcept {
  for (int j0 = 0; j0 < cols; j0 += 16) {
    const int width = cols - j0 >= 16 ? 16 : cols - j0;
    float* panel = out + static_cast<size_t>(j0) * inner;
    for (int k = 0; k < inner; ++k)
      for (int j = 0; j < width; ++j) panel[static_cast<size_t>(k) * width + j] = b[static_cast<size_t>(k) * cols + j0 + j];
  }
}

size_t products_scratch_floats(int rows, int inner, int cols, bool b_packed) noexcept {
  return static_cast<size_t>(rows) * inner + (b_packed ? 0 : static_cast<size_t>(inner) * cols) + 32;
}

void run_input_tile(const Kernels& k, InputTile a) noexcept {
  const int whole = a.n / k.lanes * k.lanes;
  if (whole > 0) {
    InputTile v = a;
    v.n = whole;
    k.input_tile(v);
  }
  if (whole < a.n) {
    a.src += whole;
    a.dst += whole;
    a.n -= whole;
    generic_table.input_tile(a);
  }
}

void run_output_tile(const Kernels& k, OutputTile a) noexcept {
  const int whole = a.n / k.lanes * k.lanes;
  if (whole > 0) {
    OutputTile v = a;
    v.n = whole;
    k.output_tile(v);
  }
  if (whole < a.n) {
    a.src += whole;
    a.bias += whole;
    a.dst += whole;
    a.n -= whole;
    generic_table.output_tile(a);
  }
}

void run_filter(const Kernels& k, FilterTaps a) noexcept {
  const int whole = a.n / k.lanes * k.lanes;
  if (whole > 0) {
    FilterTaps v = a;
    v.n = whole;
    k.filter(v);
  }
  if (whole < a.n) {
    a.src += whole;
    a.dst += whole;
    a.n -= whole;
    generic_table.filter(a);
  }
}

}  // namespace h2rat::onednn::winograd
