// Sha256Hex against the FIPS 180-2 appendix B test vectors (published
// digests, independent of OpenSSL) and the empty-string digest.
#include <string>

#include <gtest/gtest.h>

#include "storage/result_cache.h"
#include "storage/sha256.h"

namespace balance::storage {
namespace {

TEST(Sha256HexTest, MatchesFips180OneBlockVector) {
  EXPECT_EQ(Sha256Hex("abc"),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
}

TEST(Sha256HexTest, MatchesFips180TwoBlockVector) {
  EXPECT_EQ(
      Sha256Hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
      "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
}

TEST(Sha256HexTest, MatchesFips180MillionAVector) {
  EXPECT_EQ(Sha256Hex(std::string(1000000, 'a')),
            "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST(Sha256HexTest, EmptyInputAndEmbeddedNul) {
  EXPECT_EQ(Sha256Hex(""),
            "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  // Bytes after a NUL must count: std::string_view, not a C string.
  EXPECT_NE(Sha256Hex(std::string("a\0b", 3)), Sha256Hex("a"));
  EXPECT_EQ(Sha256Hex(std::string("a\0b", 3)).size(), 64u);
}

}  // namespace
}  // namespace balance::storage

// The incremental hasher fed in uneven pieces (splitting blocks and the
// padding boundary) must give the FIPS 180-2 one-million-'a' digest.
TEST(Sha256HasherTest, PiecewiseUpdatesMatchFips180MillionAVector) {
  const std::string a(1000000, 'a');
  balance::storage::Sha256Hasher hasher;
  size_t offset = 0;
  for (size_t piece : {size_t{1}, size_t{63}, size_t{64}, size_t{65}, size_t{4096}}) {
    hasher.Update(std::string_view(a).substr(offset, piece));
    offset += piece;
  }
  hasher.Update(std::string_view(a).substr(offset));
  EXPECT_EQ(balance::storage::ToHex(hasher.Finish()),
            "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST(Sha256HasherTest, EmptyMatchesOneShot) {
  balance::storage::Sha256Hasher hasher;
  hasher.Update("");
  EXPECT_EQ(balance::storage::ToHex(hasher.Finish()), balance::storage::Sha256Hex(""));
}
