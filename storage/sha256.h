// Raw SHA-256 digests (OpenSSL libcrypto); Sha256Hex is in result_cache.h.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

namespace balance::storage {

using Sha256Digest = std::array<uint8_t, 32>;

/// SHA-256 of bytes via OpenSSL's one-shot EVP_Digest (FIPS 180-4).
Sha256Digest Sha256(std::string_view bytes);

/// Lower-case hex of a digest (64 characters).
std::string ToHex(const Sha256Digest& digest);

/// Lower-case hex of `size` bytes (two characters each).
std::string HexOf(const uint8_t* bytes, size_t size);

/// Incremental SHA-256 (OpenSSL EVP_DigestUpdate): the digest of the
/// concatenation of every Update, so a message can be hashed while it is
/// serialized instead of being copied into one buffer first.
class Sha256Hasher {
 public:
  Sha256Hasher();
  ~Sha256Hasher();
  Sha256Hasher(const Sha256Hasher&) = delete;
  Sha256Hasher& operator=(const Sha256Hasher&) = delete;

  void Update(std::string_view bytes);
  /// The digest of everything passed so far; the hasher is then spent.
  Sha256Digest Finish();

 private:
  struct Context;
  std::unique_ptr<Context> context_;
};

}  // namespace balance::storage
