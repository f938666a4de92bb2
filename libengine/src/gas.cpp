// gas.cpp - see gas.hpp for the model and its source.
#include "gas.hpp"

#include <cmath>

namespace eng {
namespace {

// Walsh & Fletcher cp coefficients, kJ/(kg K) against TZ = T/1000.
constexpr double A[9] = {0.992313, 0.236688, -1.852148, 6.083152, -8.893933,
                         7.097112, -3.234725, 0.794571, -0.081873};
constexpr double B[8] = {-0.718874, 8.747481, -15.863157, 17.254096,
                         -10.233795, 3.081778, -0.361112, -0.003919};

struct Poly {
    double cp, h, phi;  // kJ/(kg K), kJ/kg (from 0 K), kJ/(kg K) (ln term included)
};

// cp, its antiderivative and int cp/T for one coefficient set, Horner form.
template <int N>
inline Poly eval(const double (&c)[N], double tz) {
    double cp = c[N - 1], h = c[N - 1] / N, phi = c[N - 1] / (N - 1);
    for (int i = N - 2; i >= 1; --i) {
        cp = cp * tz + c[i];
        h = h * tz + c[i] / (i + 1);
        phi = phi * tz + c[i] / i;
    }
    cp = cp * tz + c[0];
    h = (h * tz + c[0]) * tz;          // sum c_i tz^(i+1)/(i+1)
    phi = phi * tz + c[0] * std::log(tz);  // c0 ln tz + sum_{i>=1} c_i tz^i / i
    return {cp, h * 1000.0, phi};
}

inline double mix(double far) { return far / (1.0 + far); }

const double kHrefA = eval(A, kTref / 1000.0).h;
const double kHrefB = eval(B, kTref / 1000.0).h;

}  // namespace

double gas_cp(double T, double far) {
    const double tz = T / 1000.0;
    return 1000.0 * (eval(A, tz).cp + mix(far) * eval(B, tz).cp);
}

double gas_h(double T, double far) {
    const double tz = T / 1000.0;
    return 1000.0 * ((eval(A, tz).h - kHrefA) + mix(far) * (eval(B, tz).h - kHrefB));
}

double gas_phi(double T, double far) {
    const double tz = T / 1000.0;
    return 1000.0 * (eval(A, tz).phi + mix(far) * eval(B, tz).phi);
}

double gas_gamma(double T, double far) {
    const double cp = gas_cp(T, far);
    return cp / (cp - kR);
}

namespace {
// Newton on a monotone function f(T) with derivative df(T) > 0, clamped to
// [kTmin, kTmax]. Converges in 2-4 steps from a nearby guess.
template <class F>
inline double invert(double target, double guess, F f) {
    double T = (guess > kTmin && guess < kTmax) ? guess : 800.0;
    for (int it = 0; it < 30; ++it) {
        double val, dval;
        f(T, val, dval);
        const double step = (target - val) / dval;
        double Tn = T + step;
        if (Tn < kTmin) Tn = 0.5 * (T + kTmin);
        if (Tn > kTmax) Tn = 0.5 * (T + kTmax);
        if (std::fabs(Tn - T) < 1e-11 * T) return Tn;
        T = Tn;
    }
    return T;
}
}  // namespace

double gas_T_from_h(double h, double far, double guess) {
    const double m = mix(far);
    return invert(h, guess, [m](double T, double& v, double& d) {
        const double tz = T / 1000.0;
        const Poly a = eval(A, tz), b = eval(B, tz);
        v = 1000.0 * ((a.h - kHrefA) + m * (b.h - kHrefB));
        d = 1000.0 * (a.cp + m * b.cp);
    });
}

double gas_T_from_phi(double phi, double far, double guess) {
    const double m = mix(far);
    return invert(phi, guess, [m](double T, double& v, double& d) {
        const double tz = T / 1000.0;
        const Poly a = eval(A, tz), b = eval(B, tz);
        v = 1000.0 * (a.phi + m * b.phi);
        d = 1000.0 * (a.cp + m * b.cp) / T;
    });
}

}  // namespace eng
