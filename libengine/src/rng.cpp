// rng.cpp - portable random numbers: xoshiro256** (Blackman & Vigna 2018)
// seeded through splitmix64, normals by Marsaglia's polar method with an own
// natural logarithm, so the stream is bit-identical on every IEEE-754 target
// (the C library's log may differ in the last bit between platforms). The
// library is built with -ffp-contract=off so no FMA changes the rounding.
#include <cmath>
#include <cstdint>

#include "engine.h"
#include "rng.hpp"

namespace {

inline uint64_t rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }

inline uint64_t splitmix64(uint64_t& x) {
    uint64_t z = (x += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

}  // namespace

namespace eng {
uint64_t mix64(uint64_t x) { return splitmix64(x); }

// ln(x) for x > 0 with only exact IEEE operations: x = m * 2^e with m in
// [sqrt(1/2), sqrt(2)), ln m = 2 atanh(s), s = (m-1)/(m+1), |s| < 0.1716;
// the series to s^31 is below 1e-17 relative.
double portable_log(double x) {
    int e = 0;
    double m = std::frexp(x, &e);  // exact: x = m 2^e, m in [0.5, 1)
    if (m < 0.7071067811865476) {
        m *= 2.0;
        --e;
    }
    const double s = (m - 1.0) / (m + 1.0), s2 = s * s;
    double term = s, sum = 0.0;
    for (int k = 1; k <= 31; k += 2) {
        sum += term / k;
        term *= s2;
    }
    return 2.0 * sum + e * 0.6931471805599453;
}

}  // namespace eng

extern "C" {

void engine_rng_seed(engine_rng* rng, uint64_t seed) {
    if (!rng) return;
    uint64_t x = seed;
    for (auto& w : rng->s) w = splitmix64(x);
}

uint64_t engine_rng_next(engine_rng* rng) {
    uint64_t* s = rng->s;
    const uint64_t result = rotl(s[1] * 5, 7) * 9;
    const uint64_t t = s[1] << 17;
    s[2] ^= s[0];
    s[3] ^= s[1];
    s[1] ^= s[2];
    s[0] ^= s[3];
    s[2] ^= t;
    s[3] = rotl(s[3], 45);
    return result;
}

double engine_rng_uniform(engine_rng* rng) {
    return static_cast<double>(engine_rng_next(rng) >> 11) * 0x1.0p-53;
}

double engine_rng_normal(engine_rng* rng) {
    // Polar method; uses one of the two deviates it makes (no hidden state,
    // so the generator struct alone determines the stream). Acceptance
    // probability pi/4, so the expected number of rounds is 1.27; the bound
    // of 1000 rounds is never reached in practice (probability 0.215^1000).
    for (int round = 0; round < 1000; ++round) {
        const double u = 2.0 * engine_rng_uniform(rng) - 1.0;
        const double v = 2.0 * engine_rng_uniform(rng) - 1.0;
        const double q = u * u + v * v;
        if (q > 0.0 && q < 1.0) {
            double r = -2.0 * eng::portable_log(q) / q;
            // sqrt is correctly rounded by IEEE-754, so portable.
            return u * __builtin_sqrt(r);
        }
    }
    return 0.0;
}

}  // extern "C"
