#include "server/app/allocator_tuning.h"

#include <malloc.h>

namespace balance::server {

bool TuneAllocatorForLargeRequests() {
  static const bool applied = [] {
    // Setting either threshold also turns off glibc's dynamic adjustment
    // of both, which is what lets them grow to a request's block size and
    // then trim the heap after every request.
    const bool mmap_ok = mallopt(M_MMAP_THRESHOLD, static_cast<int>(kMmapThresholdBytes)) == 1;
    const bool trim_ok = mallopt(M_TRIM_THRESHOLD, static_cast<int>(kTrimThresholdBytes)) == 1;
    return mmap_ok && trim_ok;
  }();
  return applied;
}

}  // namespace balance::server
