// Helpers of the control adapter shared with the identification adapter
// (controller gains need the DIP plant).
#pragma once

#include <string>

#include "balance/v1/control.pb.h"
#include "server/service/validation.h"

namespace balance::server {

/// body_mass_kg/body_height_m both 0 (Table 1) or both given; their ranges
/// are the core's check (DipParameters::FromBodyMassAndHeight names
/// "mass_kg" / "height_m", which each method maps to its field).
void CheckPendulumParameters(const balance::v1::DoublePendulumParameters& p,
                             const std::string& field, Violations* v);

}  // namespace balance::server
