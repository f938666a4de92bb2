// rng.hpp - internals of the portable generator (rng.cpp), for tests.
#pragma once

namespace eng {
// ln(x) for finite x > 0 using only exactly-rounded IEEE operations.
double portable_log(double x);
}  // namespace eng
