// XXH3-128 against published reference values of the xxHash 0.8 format
// (the empty input and "abc", as `xxhsum -H2` prints them) and against the
// one-shot function for every way of feeding the incremental hasher.
#include <gtest/gtest.h>

#include <random>
#include <string>

#include "storage/content_hash.h"

namespace {

using balance::storage::ToHex;
using balance::storage::Xxh3_128;
using balance::storage::Xxh3Hasher;

TEST(Xxh3Test, MatchesPublishedVectors) {
  EXPECT_EQ(ToHex(Xxh3_128("")), "99aa06d3014798d86001c324468d497f");
  EXPECT_EQ(ToHex(Xxh3_128("abc")), "06b05ab6733a618578af5f94892f3950");
  // `printf 'a%.0s' {1..1000000} | xxhsum -H2` (xxHash 0.8.1's own CLI).
  EXPECT_EQ(ToHex(Xxh3_128(std::string(1000000, 'a'))), "a545df8e384a9579b1fd6fae5285c4eb");
}

TEST(Xxh3Test, IncrementalEqualsOneShotAtEverySplit) {
  // Lengths across XXH3's internal regimes (<=16, <=128, <=240, one and
  // several 1 KiB blocks, the 256-byte internal buffer boundaries).
  std::mt19937_64 rng(7);
  std::string bytes(5000, '\0');
  for (char& c : bytes) c = static_cast<char>(rng());
  for (size_t length : {0, 1, 16, 17, 128, 129, 240, 241, 255, 256, 257, 1024, 1025, 5000}) {
    const std::string_view message(bytes.data(), length);
    const std::string expected = ToHex(Xxh3_128(message));
    for (size_t split = 0; split <= length; split += (length < 300 ? 1 : 37)) {
      Xxh3Hasher hasher;
      hasher.Update(message.substr(0, split));
      hasher.Update(message.substr(split));
      ASSERT_EQ(ToHex(hasher.Finish()), expected) << "length " << length << " split " << split;
    }
  }
}

TEST(Xxh3Test, ManySmallUpdatesAndEveryByteMatters) {
  std::string bytes(70000, 'x');
  Xxh3Hasher hasher;
  for (size_t i = 0; i < bytes.size(); i += 7) hasher.Update(std::string_view(bytes).substr(i, 7));
  EXPECT_EQ(ToHex(hasher.Finish()), ToHex(Xxh3_128(bytes)));
  const std::string base = ToHex(Xxh3_128(bytes));
  for (size_t i : {size_t{0}, size_t{1}, size_t{34999}, bytes.size() - 1}) {
    std::string changed = bytes;
    changed[i] ^= 1;
    EXPECT_NE(ToHex(Xxh3_128(changed)), base) << "byte " << i;
  }
  EXPECT_EQ(base.size(), 32u);
}

}  // namespace
