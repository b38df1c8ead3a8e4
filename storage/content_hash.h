// XXH3-128 (xxHash 0.8) content hashes: the result cache's keys. A
// non-cryptographic 128-bit hash at memory speed (a 1.4 MB request hashes
// in well under a millisecond, where SHA-256 takes about 5 ms on a CPU
// without SHA extensions), so the key no longer dominates a cached call.
// What that trades away is in docs/storage.md ("Cache keys").
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

namespace balance::storage {

/// XXH128_canonical_t order: the high 64 bits first, each big-endian, so
/// the hex is what `xxhsum -H2` prints.
using Xxh3Digest = std::array<uint8_t, 16>;

/// XXH3-128 (seed 0) of bytes.
Xxh3Digest Xxh3_128(std::string_view bytes);

/// Lower-case hex of a digest (32 characters).
std::string ToHex(const Xxh3Digest& digest);

/// Incremental XXH3-128: the digest of the concatenation of every Update,
/// so a message is hashed while it is serialized, never copied first.
class Xxh3Hasher {
 public:
  Xxh3Hasher();
  ~Xxh3Hasher();
  Xxh3Hasher(const Xxh3Hasher&) = delete;
  Xxh3Hasher& operator=(const Xxh3Hasher&) = delete;

  void Update(std::string_view bytes);
  /// The digest of everything passed so far; the hasher is then spent.
  Xxh3Digest Finish();

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace balance::storage
