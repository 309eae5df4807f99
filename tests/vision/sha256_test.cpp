// SHA-256 against the FIPS 180-4 / NIST example vectors, chunking, and files.
#include <gtest/gtest.h>

#include <random>
#include <string>

#include "io/sha256.h"
#include "vision_test_support.h"

namespace h2rat {
namespace {

TEST(Sha256, KnownVectors) {
  EXPECT_EQ(sha256_hex("", 0), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(sha256_hex("abc", 3), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  const std::string two_blocks = "abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq";
  EXPECT_EQ(sha256_hex(two_blocks.data(), two_blocks.size()),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  const std::string long_one =
      "abcdefghbcdefghicdefghijdefghijkefghijklfghijklmghijklmnhijklmnoijklmnopjklmnopqklmnopqrlmnopqrs"
      "mnopqrstnopqrstu";
  EXPECT_EQ(sha256_hex(long_one.data(), long_one.size()),
            "cf5b16a778af8380036ce59e7b0492370b249b11e8f07a51afac45037afee9d1");
  const std::string million(1000000, 'a');
  EXPECT_EQ(sha256_hex(million.data(), million.size()),
            "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

// Lengths around the 55/56/64-byte padding boundaries, hashed in one piece and in random pieces.
TEST(Sha256, ChunkingDoesNotMatter) {
  std::mt19937 rng(1234);
  for (std::size_t length : {0u, 1u, 55u, 56u, 57u, 63u, 64u, 65u, 119u, 120u, 128u, 1000u, 4097u}) {
    std::string data(length, '\0');
    for (char& c : data) c = static_cast<char>(rng() & 0xff);
    const std::string whole = sha256_hex(data.data(), data.size());
    Sha256 pieces;
    std::size_t pos = 0;
    while (pos < length) {
      const std::size_t n = std::min<std::size_t>(length - pos, 1 + rng() % 70);
      pieces.update(data.data() + pos, n);
      pos += n;
    }
    EXPECT_EQ(pieces.hex_digest(), whole) << "length " << length;
  }
}

TEST(Sha256, FileMatchesMemoryAndReportsMissingFiles) {
  vision_testing::TempDir dir;
  std::string data(3 * (1 << 20) + 17, '\0');  // several read chunks plus a tail
  std::mt19937 rng(99);
  for (char& c : data) c = static_cast<char>(rng() & 0xff);
  vision_testing::write_file(dir.file("blob"), data);
  std::string hex;
  ASSERT_TRUE(sha256_file(dir.file("blob"), hex));
  EXPECT_EQ(hex, sha256_hex(data.data(), data.size()));

  const Status missing = sha256_file(dir.file("nothing"), hex);
  EXPECT_EQ(missing.code(), StatusCode::not_found);
  EXPECT_NE(std::string(missing.message()).find("nothing"), std::string::npos);
  EXPECT_FALSE(sha256_file(dir.path(), hex));  // a directory is not a file
}

}  // namespace
}  // namespace h2rat
