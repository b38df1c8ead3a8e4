#include "storage/content_hash.h"

// Header-only use of xxHash: no runtime library to ship in the image.
#define XXH_INLINE_ALL
#include <xxhash.h>

#include <stdexcept>

#include "storage/sha256.h"

namespace balance::storage {
namespace {

Xxh3Digest Canonical(XXH128_hash_t hash) {
  XXH128_canonical_t canonical;
  XXH128_canonicalFromHash(&canonical, hash);
  Xxh3Digest digest{};
  static_assert(sizeof(canonical.digest) == std::tuple_size_v<Xxh3Digest>);
  for (size_t i = 0; i < digest.size(); ++i) digest[i] = canonical.digest[i];
  return digest;
}

}  // namespace

Xxh3Digest Xxh3_128(std::string_view bytes) {
  return Canonical(XXH3_128bits(bytes.data(), bytes.size()));
}

std::string ToHex(const Xxh3Digest& digest) { return HexOf(digest.data(), digest.size()); }

struct Xxh3Hasher::State {
  XXH3_state_t* xxh = nullptr;
  ~State() { XXH3_freeState(xxh); }
};

Xxh3Hasher::Xxh3Hasher() : state_(std::make_unique<State>()) {
  state_->xxh = XXH3_createState();
  if (state_->xxh == nullptr || XXH3_128bits_reset(state_->xxh) != XXH_OK) {
    throw std::runtime_error("Xxh3Hasher: out of memory for the XXH3 state");
  }
}

Xxh3Hasher::~Xxh3Hasher() = default;

void Xxh3Hasher::Update(std::string_view bytes) {
  if (bytes.empty()) return;
  XXH3_128bits_update(state_->xxh, bytes.data(), bytes.size());
}

Xxh3Digest Xxh3Hasher::Finish() { return Canonical(XXH3_128bits_digest(state_->xxh)); }

}  // namespace balance::storage
