// Fuzz target: the strict safetensors reader on arbitrary bytes. Any input must give either a parsed file
// whose tensors are consistent with their shapes, or a bad_model_file status with a message.
#include <cstdint>
#include <cstdio>
#include <cstdlib>

#include "io/safetensors.h"

namespace {
void require(bool ok, const char* what) {
  if (!ok) {
    std::fprintf(stderr, "fuzz_safetensors: violated: %s\n", what);
    std::abort();
  }
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  h2rat::io::TensorFile file;
  const h2rat::Status st = h2rat::io::parse_safetensors(data, size, file);
  if (!st.ok()) {
    require(st.code() == h2rat::StatusCode::bad_model_file, "format defects are bad_model_file");
    require(st.message()[0] != '\0', "rejection has a message");
    return 0;
  }
  for (const h2rat::io::Tensor& t : file.tensors) {
    require(t.shape.size() <= static_cast<std::size_t>(h2rat::io::kMaxRank), "rank within the cap");
    std::int64_t count = 1;
    for (std::int64_t d : t.shape) {
      require(d >= 0, "dimensions are non-negative");
      count *= d;
    }
    require(count == t.element_count(), "element_count is the product of the shape");
    require(static_cast<std::int64_t>(t.values.size()) == count, "values match the shape");
    require(file.find(t.name) != nullptr, "every tensor can be found by name");
  }
  return 0;
}
