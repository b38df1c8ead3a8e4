// The lag count the service fills in when a request leaves max_lag unset:
// m = 10, the CR(m) of Lee et al. 2021 Figs. 4-5 (eq. 9).
#pragma once

#include <cstdint>

namespace balance::server {

inline constexpr uint32_t kDefaultCrLags = 10;

}  // namespace balance::server
