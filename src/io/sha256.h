// SHA-256 (FIPS 180-4), for identifying the trunk file an H2R-AT model was trained on and the model file that
// answered. Small and dependency free: the engine needs only this one hash, so it does not pull in a crypto
// library.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

#include "h2rat/h2rat.h"

namespace h2rat {

class Sha256 {
 public:
  Sha256() noexcept;
  void update(const void* data, std::size_t size) noexcept;
  // Finishes the hash; the object must not be updated afterwards (construct a new one).
  std::array<std::uint8_t, 32> digest() noexcept;
  // digest() as 64 lower-case hex characters.
  std::string hex_digest();

 private:
  void compress(const std::uint8_t* block) noexcept;

  std::array<std::uint32_t, 8> state_;
  std::array<std::uint8_t, 64> buffer_{};
  std::size_t buffered_ = 0;
  std::uint64_t total_bytes_ = 0;
};

std::string sha256_hex(const void* data, std::size_t size);
// sha256_file (the public API, h2rat/h2rat.h) hashes a file in 1 MiB chunks.

}  // namespace h2rat
