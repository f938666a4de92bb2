// rng.hpp - internals of the portable generator (rng.cpp), for tests.
#pragma once

#include <cstdint>

namespace eng {
// splitmix64's output function of x (Steele, Lea & Flood 2014): a bijection of
// 64-bit words that mixes every input bit into every output bit; keys streams.
uint64_t mix64(uint64_t x);

// ln(x) for finite x > 0 using only exactly-rounded IEEE operations.
double portable_log(double x);
}  // namespace eng
