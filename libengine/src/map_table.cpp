// map_table.cpp - see map_table.hpp.
#include "map_table.hpp"

namespace eng {
namespace {

// The three-point (Bessel) slope at node k of (x, f), one-sided at the ends.
double node_slope(const double* x, const double* f, int n, int k) {
    if (n < 2) return 0.0;
    if (k == 0) return (f[1] - f[0]) / (x[1] - x[0]);
    if (k == n - 1) return (f[n - 1] - f[n - 2]) / (x[n - 1] - x[n - 2]);
    const double h0 = x[k] - x[k - 1], h1 = x[k + 1] - x[k];
    const double s0 = (f[k] - f[k - 1]) / h0, s1 = (f[k + 1] - f[k]) / h1;
    return (s0 * h1 + s1 * h0) / (h0 + h1);
}

// The cell of t: the i with x[i] <= t < x[i+1], clamped to 0 .. n-2.
int cell(const double* x, int n, double t) {
    int i = 0;
    while (i < n - 2 && t >= x[i + 1]) ++i;  // bounded: n <= ENGINE_MAP_MAX_*
    return i;
}

// The C1 curve through (x, f) at t: cubic Hermite inside, linear beyond.
double curve(const double* x, const double* f, int n, double t) {
    if (n == 1) return f[0];
    if (t <= x[0]) return f[0] + node_slope(x, f, n, 0) * (t - x[0]);
    if (t >= x[n - 1]) return f[n - 1] + node_slope(x, f, n, n - 1) * (t - x[n - 1]);
    const int i = cell(x, n, t);
    const double h = x[i + 1] - x[i], u = (t - x[i]) / h, u2 = u * u, u3 = u2 * u;
    return (2 * u3 - 3 * u2 + 1) * f[i] + (u3 - 2 * u2 + u) * h * node_slope(x, f, n, i) +
           (-2 * u3 + 3 * u2) * f[i + 1] + (u3 - u2) * h * node_slope(x, f, n, i + 1);
}

// One quantity of the map: along beta on the (at most four) speed lines the
// speed cell's two nodes' slopes need, then along speed through them.
double surface(const engine_map& m, const double (*table)[ENGINE_MAP_MAX_BETAS], double speed,
               double beta) {
    const int n = m.n_speeds;
    if (n == 1) return curve(m.beta, table[0], m.n_betas, beta);
    const int i = cell(m.speed, n, speed);
    const int lo = i > 0 ? i - 1 : 0, hi = i + 2 < n ? i + 2 : n - 1;
    double g[4];
    for (int k = lo; k <= hi; ++k) g[k - lo] = curve(m.beta, table[k], m.n_betas, beta);
    return curve(m.speed + lo, g, hi - lo + 1, speed);
}

}  // namespace

MapValue map_table_eval(const engine_map& m, double speed, double beta) {
    MapValue v;
    v.off = !(speed >= m.speed[0] && speed <= m.speed[m.n_speeds - 1] && beta >= m.beta[0] &&
              beta <= m.beta[m.n_betas - 1]);
    v.wc = surface(m, m.wc, speed, beta);
    v.eff = surface(m, m.eff, speed, beta);
    if (m.kind == ENGINE_MAP_COMPRESSOR) {
        v.pr = surface(m, m.pr, speed, beta);
    } else {  // pressure ratio = min + beta' (max - min), beta' = beta on 0 .. 1
        const double b = (beta - m.beta[0]) / (m.beta[m.n_betas - 1] - m.beta[0]);
        const double lo = curve(m.speed, m.pr_min, m.n_speeds, speed);
        const double hi = curve(m.speed, m.pr_max, m.n_speeds, speed);
        v.pr = lo + b * (hi - lo);
    }
    return v;
}

double map_table_surge_pr(const engine_map& m, double speed) {
    return surface(m, m.pr, speed, m.beta[0]);
}

double map_table_turbine_beta(const engine_map& m, double speed, double pr) {
    const double lo = curve(m.speed, m.pr_min, m.n_speeds, speed);
    const double hi = curve(m.speed, m.pr_max, m.n_speeds, speed);
    const double b = (pr - lo) / (hi - lo);
    return m.beta[0] + b * (m.beta[m.n_betas - 1] - m.beta[0]);
}

}  // namespace eng
