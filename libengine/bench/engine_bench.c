/*
 * engine_bench - solver throughput on one core.
 *   warm: consecutive random points of an envelope, each warm-started from
 *         the previous converged point (how engine_sim and the trainer run);
 *   cold: every point started from the design point (warm start reset).
 * Prints converged points per second, Newton iterations and residual
 * evaluations per point, and failures. One point is solved before the
 * clock starts: the first solve of a process solves the model's start
 * table (libengine/src/start_table.hpp), a one-off cost reported apart.
 * Usage: engine_bench [N_warm] [N_cold] [MODEL] (MODEL: an engine model, default
 * reference, or an engine file's path, e.g. libengine/engines/npss_hbtf.engine)
 */
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "engine.h"

static double now_s(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* A built-in model by name, or an engine file by its path. */
static int init_named(engine *eng, const char *model) {
    char err[320];
    if (engine_init_named(eng, model, err, sizeof err) == ENGINE_OK) return 1;
    fprintf(stderr, "engine_bench: %s\n", err);
    return 0;
}

static void run(const char *model, engine_phase phase, int warm, long n) {
    engine eng;
    if (!init_named(&eng, model)) return;
    engine_rng rng;
    engine_rng_seed(&rng, 12345);
    engine_health h;
    memset(&h, 0, sizeof h);
    /* draw the points first so only solves are timed */
    engine_conditions *pts = malloc((size_t)n * sizeof *pts);
    if (!pts) return;
    for (long i = 0; i < n; ++i) engine_envelope_sample(&eng, phase, &rng, &pts[i]);
    long ok = 0, iters = 0, evals = 0;
    {
        engine_point p;
        const double tb = now_s();
        (void)engine_solve(&eng, &pts[0], &h, &p);
        if (warm && phase == 0) printf("# first solve of the process: %.1f ms\n", 1e3 * (now_s() - tb));
        engine_reset_warm_start(&eng);
    }
    const double t0 = now_s();
    for (long i = 0; i < n; ++i) {
        engine_point p;
        if (!warm) engine_reset_warm_start(&eng);
        if (engine_solve(&eng, &pts[i], &h, &p) == ENGINE_OK) {
            ++ok;
            iters += p.iterations;
            evals += p.residual_evals;
        }
    }
    const double dt = now_s() - t0;
    printf("%-10s %-8s %-5s %8ld %10.0f %8.2f %8.2f %8ld\n", model, engine_phase_name(phase),
           warm ? "warm" : "cold", n, (double)ok / dt, (double)iters / (double)(ok ? ok : 1),
           (double)evals / (double)(ok ? ok : 1), n - ok);
    free(pts);
}

int main(int argc, char **argv) {
    const long n_warm = argc > 1 ? atol(argv[1]) : 50000;
    const long n_cold = argc > 2 ? atol(argv[2]) : 5000;
    const char *model = argc > 3 ? argv[3] : engine_model_at(0);
    engine probe;
    if (!init_named(&probe, model)) {
        fprintf(stderr, "engine_bench: not an engine model or engine file: '%s'\n", model);
        return 2;
    }
    printf("%-10s %-8s %-5s %8s %10s %8s %8s %8s\n", "engine", "phase", "start", "points",
           "points/s", "iter/pt", "evals/pt", "failed");
    for (int ph = 0; ph < ENGINE_PHASE_COUNT; ++ph) {
        run(model, (engine_phase)ph, 1, n_warm);
        run(model, (engine_phase)ph, 0, n_cold);
    }
    return 0;
}
