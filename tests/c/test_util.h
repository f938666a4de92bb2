/* test_util.h - helpers shared by the cmocka tests. */
#ifndef JETFDI_TEST_UTIL_H
#define JETFDI_TEST_UTIL_H

#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>

/* |a - b| <= rel * max(|a|, |b|) (+ a tiny absolute floor), with a message. */
#define assert_rel(a, b, rel)                                                              \
    do {                                                                                   \
        const double a_ = (a), b_ = (b);                                                   \
        const double scale_ = fmax(fabs(a_), fabs(b_));                                    \
        if (!(fabs(a_ - b_) <= (rel) * scale_ + 1e-300)) {                                  \
            print_error("%s = %.17g vs %s = %.17g: relative difference %.3g > %.3g\n", #a, \
                        a_, #b, b_, scale_ > 0 ? fabs(a_ - b_) / scale_ : 0.0, (double)(rel)); \
            fail();                                                                        \
        }                                                                                  \
    } while (0)

#define assert_between(x, lo, hi)                                                     \
    do {                                                                              \
        const double x_ = (x);                                                        \
        if (!(x_ >= (lo) && x_ <= (hi))) {                                            \
            print_error("%s = %.17g not in [%.17g, %.17g]\n", #x, x_, (double)(lo),    \
                        (double)(hi));                                                \
            fail();                                                                   \
        }                                                                             \
    } while (0)

/* Integer from the environment (e.g. JETFDI_CONVERGENCE_POINTS), or a default. */
static inline long env_long(const char *name, long fallback) {
    const char *v = getenv(name);
    if (!v || !*v) return fallback;
    char *end = NULL;
    long n = strtol(v, &end, 10);
    return (end && *end == '\0' && n > 0) ? n : fallback;
}

/* A whole text file (at most 1 MiB) in a static buffer, overwritten by the
 * next call; the test fails if it cannot be read. */
static inline char *read_all(const char *path) {
    FILE *f = fopen(path, "rb");
    if (!f) print_error("cannot open %s\n", path);
    assert_non_null(f);
    static char buf[1 << 20];
    const size_t n = fread(buf, 1, sizeof buf - 1, f);
    fclose(f);
    buf[n] = '\0';
    return buf;
}

#ifdef ENGINE_API_VERSION
/* A built-in model by name, or an engine file by its path, as engine_sim
 * --engine takes them (engine_init_named). */
static inline void init_engine_named(engine *eng, const char *model) {
    char err[320];
    const engine_status s = engine_init_named(eng, model, err, sizeof err);
    if (s != ENGINE_OK) print_error("%s\n", err);
    assert_int_equal(s, ENGINE_OK);
}
#endif

#endif
