// The delayed-PD plant the delay tests share: a = 0.7 1/s^2 and tau = 0.2 s
// (Zelei et al. 2021 eqs. 3-4), stabilizable since a tau^2 < 2.
#pragma once

#include "core/delay/plant.h"

namespace balance::delay {

inline const DelayedPdPlant kTestPlant{0.7, 0.2};

}  // namespace balance::delay
