// Process-wide glibc malloc settings for a server whose requests carry
// megabytes of samples. With glibc's defaults every N x 3 matrix of a
// recording (216 KB for 9000 samples) is either mmap'ed and unmapped, or
// taken from a heap top that is trimmed back to the kernel after each
// request, so each analysis pays a page fault and a zeroed page for every
// 4 KB it touches: ~30 % of the IMU derivation's time (bench/imu,
// BM_DeriveSwayStates). Fixed thresholds keep that memory in the process
// for the next request instead. The retained memory is bounded: freed
// memory at a heap top is returned once it exceeds kTrimThresholdBytes,
// and single blocks of kMmapThresholdBytes or more are still mmap'ed.
#pragma once

#include <cstddef>

namespace balance::server {

inline constexpr std::size_t kMmapThresholdBytes = std::size_t{32} << 20;  // glibc's maximum
inline constexpr std::size_t kTrimThresholdBytes = std::size_t{128} << 20;

/// Applies the thresholds once per process (later calls do nothing);
/// returns false if glibc refused them (the defaults then stay).
bool TuneAllocatorForLargeRequests();

}  // namespace balance::server
