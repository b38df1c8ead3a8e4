#include "storage/sha256.h"

#include <openssl/evp.h>

#include <stdexcept>
#include <string>

#include "storage/result_cache.h"

namespace balance::storage {

Sha256Digest Sha256(std::string_view bytes) {
  Sha256Digest digest{};
  unsigned int length = 0;
  // EVP_Digest only fails on allocation failure inside OpenSSL.
  if (EVP_Digest(bytes.data(), bytes.size(), digest.data(), &length,
                 EVP_sha256(), nullptr) != 1 ||
      length != digest.size()) {
    throw std::runtime_error("Sha256: OpenSSL EVP_Digest failed");
  }
  return digest;
}

std::string HexOf(const uint8_t* bytes, size_t size) {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string hex(2 * size, '0');
  for (size_t i = 0; i < size; ++i) {
    hex[2 * i] = kHex[bytes[i] >> 4];
    hex[2 * i + 1] = kHex[bytes[i] & 0xF];
  }
  return hex;
}

std::string ToHex(const Sha256Digest& digest) { return HexOf(digest.data(), digest.size()); }

std::string Sha256Hex(std::string_view bytes) { return ToHex(Sha256(bytes)); }

struct Sha256Hasher::Context {
  EVP_MD_CTX* md = nullptr;
  ~Context() { EVP_MD_CTX_free(md); }
};

Sha256Hasher::Sha256Hasher() : context_(std::make_unique<Context>()) {
  context_->md = EVP_MD_CTX_new();
  if (context_->md == nullptr ||
      EVP_DigestInit_ex(context_->md, EVP_sha256(), nullptr) != 1) {
    throw std::runtime_error("Sha256Hasher: OpenSSL EVP_DigestInit_ex failed");
  }
}

Sha256Hasher::~Sha256Hasher() = default;

void Sha256Hasher::Update(std::string_view bytes) {
  if (bytes.empty()) return;
  if (EVP_DigestUpdate(context_->md, bytes.data(), bytes.size()) != 1) {
    throw std::runtime_error("Sha256Hasher: OpenSSL EVP_DigestUpdate failed");
  }
}

Sha256Digest Sha256Hasher::Finish() {
  Sha256Digest digest{};
  unsigned int length = 0;
  if (EVP_DigestFinal_ex(context_->md, digest.data(), &length) != 1 ||
      length != digest.size()) {
    throw std::runtime_error("Sha256Hasher: OpenSSL EVP_DigestFinal_ex failed");
  }
  return digest;
}

}  // namespace balance::storage
