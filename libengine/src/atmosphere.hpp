// atmosphere.hpp - ISA (ICAO 1993) to 32 km: troposphere (-6.5 K/km) to
// 11 km, isothermal tropopause layer to 20 km, +1 K/km to 32 km.
// Geopotential altitude. Non-standard days keep the ISA pressure and shift
// the temperature by the ISA deviation (the usual convention).
#pragma once

namespace eng {

constexpr double kAltMin = -1000.0, kAltMax = 32000.0;

// Returns false outside [kAltMin, kAltMax].
bool isa(double alt_m, double& T, double& P);

}  // namespace eng
