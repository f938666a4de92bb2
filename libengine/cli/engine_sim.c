/*
 * engine_sim - command-line front end of libengine.
 *
 *   engine_sim generate --phase takeoff|cruise [--fault F --severity PCT]
 *                       --n N --seed S [--noise default|none] [--onset K]
 *       snapshot CSV (the contract of the root DESIGN.md) on stdout; with
 *       --onset K the first K rows are healthy and the fault is present from
 *       row K on.
 *   engine_sim signatures --phase takeoff|cruise --severity PCT [--n N] [--seed S]
 *       fault signature matrix: mean percent change of every sensor per fault
 *       against the healthy engine at the same operating points, CSV.
 *   engine_sim point --alt M --mach M (--tamb K | --isa-dev K) --wf KGPS
 *                    [--fault F --severity PCT]
 *       one matched operating point, key,value CSV.
 *   engine_sim fleet --engines N --flights F [--first-engine A] [--seed S]
 *                    [--noise default|none] [--fault-share P] [--sensor-fault-share Q]
 *                    [--wash-every K] [--scatter-scale X] [--deterioration-scale X]
 *                    [--first-onset K]
 *       engines [A, A + N) of a fleet flown for F flights each (scatter,
 *       deterioration, washes, single component and sensor faults;
 *       libengine/README.md, "Fleet"): one row per engine, flight and phase,
 *       the snapshot contract's columns and the truth, CSV.
 *   engine_sim design
 *       the design point, key,value CSV.
 *   engine_sim map FILE [--speed S --beta B]
 *       check a component map file (libengine/README.md, "Map files") and
 *       print what it holds, and its values at (S, B) when given, key,value
 *       CSV; a bad file gets one line naming the file and line, exit 2.
 *
 * Every command but map takes --engine NAME (an engine model of libengine;
 * default reference; `engine_sim --help` lists them) or --engine FILE (an
 * engine file: a user's design point and envelopes, libengine/README.md).
 *
 * Exit status: 0 ok, 2 bad arguments, 1 simulation failure.
 */
#define _POSIX_C_SOURCE 200809L /* open, fstat, fdopen */
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "engine.h"

/* Every column name and fault label comes from engine.h's lists
 * (ENGINE_CONDITION_COLUMNS, ENGINE_SENSORS, ENGINE_FAULTS). */
#define COLUMN_NAME(member, column) column,
static const char *const kSensorColumns[ENGINE_SENSOR_COUNT] = {ENGINE_SENSORS(COLUMN_NAME)};
/* ",H_m,Mach,Tamb_K": the header cells of the flight conditions */
#define CSV_CELL(member, column) "," column
/* " none LC_eff ... LT_flow": the fault labels, each after a space */
#define SPACE_LABEL(e, label) " " label
#define FAULT_LABELS ENGINE_FAULTS(SPACE_LABEL)

static void usage(FILE *f) {
    fprintf(f,
            "usage:\n"
            "  engine_sim generate --phase takeoff|cruise [--fault F --severity PCT]\n"
            "                      --n N --seed S [--noise default|none] [--onset K]\n"
            "  engine_sim signatures --phase takeoff|cruise --severity PCT [--n N] [--seed S]\n"
            "  engine_sim point --alt M --mach M (--tamb K | --isa-dev K) --wf KGPS\n"
            "                   [--fault F --severity PCT]\n"
            "  engine_sim fleet --engines N --flights F [--first-engine A] [--seed S]\n"
            "                   [--noise default|none] [--fault-share P] [--sensor-fault-share Q]\n"
            "                   [--wash-every K] [--scatter-scale X] [--deterioration-scale X]\n"
            "                   [--first-onset K]   (engines [A, A+N) flown for F flights each)\n"
            "  engine_sim design\n"
            "  engine_sim map FILE [--speed S --beta B]   (check a component map file; B is the\n"
            "      table's beta: a turbine's runs over its min..max pressure ratio, not the ratio)\n"
            "every command but map: [--engine NAME|FILE] (default %s; FILE: an engine file,\n"
            "  libengine/README.md \"Engine files\")\n"
            "faults:" FAULT_LABELS "\n"
            "severity: percent loss of the component's efficiency or flow capacity, 0-10\n"
            "engines (design point, sea-level static ISA):\n",
            engine_model_at(0));
    for (int m = 0; m < engine_model_count(); ++m) {
        engine eng;
        const char *name = engine_model_at(m);
        if (engine_init_model(&eng, name) != ENGINE_OK) {
            fprintf(f, "  %-10s (does not size)\n", name);
            continue;
        }
        const engine_design *d = &eng.design;
        fprintf(f, "  %-10s %.0f kg/s, BPR %.3g, OPR %.4g, T4 %.0f K, Wf %.3f kg/s, %.1f kN\n",
                name, d->w2_kgps, d->bpr, d->opr, d->t4_K, d->wf_kgps, d->thrust_N / 1000.0);
    }
}

static int fail_arg(const char *msg, const char *opt, const char *val) {
    fprintf(stderr, "engine_sim: %s %s%s%s%s\n", opt, msg, val ? " (got '" : "", val ? val : "",
            val ? "')" : "");
    return 2;
}

static int parse_double(const char *s, double *out) {
    char *end = NULL;
    errno = 0;
    double v = strtod(s, &end);
    /* ERANGE on underflow (1e-320) is a tiny number, not an error */
    if ((errno && !(errno == ERANGE && fabs(v) < 1.0)) || end == s || *end != '\0' ||
        !isfinite(v))
        return 0;
    *out = v;
    return 1;
}

static int parse_count(const char *s, long long max, long long *out) {
    char *end = NULL;
    errno = 0;
    long long v = strtoll(s, &end, 10);
    if (errno || end == s || *end != '\0' || v < 0 || v > max) return 0;
    *out = v;
    return 1;
}

typedef struct options {
    const char *model;
    engine_phase phase;
    engine_fault fault;
    double severity;
    long long n, onset;
    unsigned long long seed;
    int noise; /* 1 default, 0 none */
    double alt, mach, tamb, isa_dev, wf;
    int have_phase, have_severity, have_n, have_seed;
    int have_alt, have_mach, have_tamb, have_isa_dev, have_wf;
    /* fleet */
    long long engines, flights, first_engine, wash_every, first_onset;
    double fault_share, sensor_fault_share, scatter_scale, deterioration_scale;
    int have_engines, have_flights, have_wash_every, have_first_onset;
    int have_fault_share, have_sensor_fault_share, have_scatter_scale, have_deterioration_scale;
} options;

/* 1 if opt is one of the space-separated words of allowed. */
static int allowed_option(const char *allowed, const char *opt) {
    const size_t n = strlen(opt);
    for (const char *p = allowed; (p = strstr(p, opt)) != NULL; p += n)
        if ((p == allowed || p[-1] == ' ') && (p[n] == ' ' || p[n] == '\0')) return 1;
    return 0;
}

/* Parses the options after the subcommand, accepting only those in allowed;
 * returns 0 or an exit code. */
static int parse_options(int argc, char **argv, const char *allowed, options *o) {
    memset(o, 0, sizeof *o);
    o->model = engine_model_at(0);
    o->fault = ENGINE_FAULT_NONE;
    o->noise = 1;
    for (int i = 0; i < argc; ++i) {
        const char *opt = argv[i];
        if (strcmp(opt, "--help") == 0 || strcmp(opt, "-h") == 0) {
            usage(stdout);
            exit(0);
        }
        if (strncmp(opt, "--", 2) != 0) return fail_arg("is not an option", opt, NULL);
        if (!allowed_option(allowed, opt))
            return fail_arg("is not an option of this command", opt, NULL);
        if (i + 1 >= argc) return fail_arg("needs a value", opt, NULL);
        const char *val = argv[++i];
        if (strcmp(opt, "--engine") == 0) {
            int known = 0;
            for (int m = 0; m < engine_model_count(); ++m)
                if (strcmp(val, engine_model_at(m)) == 0) known = 1;
            if (!known && strchr(val, '/') == NULL && strstr(val, ".engine") == NULL) {
                char msg[256] = "must be an engine file (a path) or one of";
                for (int m = 0; m < engine_model_count(); ++m) {
                    strncat(msg, " ", sizeof msg - strlen(msg) - 1);
                    strncat(msg, engine_model_at(m), sizeof msg - strlen(msg) - 1);
                }
                return fail_arg(msg, opt, val);
            }
            o->model = val;
        } else if (strcmp(opt, "--phase") == 0) {
            o->phase = engine_phase_from_name(val);
            if (o->phase == ENGINE_PHASE_COUNT)
                return fail_arg("must be takeoff or cruise", opt, val);
            o->have_phase = 1;
        } else if (strcmp(opt, "--fault") == 0) {
            o->fault = engine_fault_from_name(val);
            if (o->fault == ENGINE_FAULT_COUNT)
                return fail_arg("must be one of" FAULT_LABELS, opt, val);
        } else if (strcmp(opt, "--severity") == 0) {
            if (!parse_double(val, &o->severity) || o->severity < 0.0 ||
                o->severity > ENGINE_MAX_SEVERITY_PCT)
                return fail_arg("must be a number of percent in [0, 10]", opt, val);
            o->have_severity = 1;
        } else if (strcmp(opt, "--n") == 0) {
            if (!parse_count(val, 100000000LL, &o->n) || o->n < 1)
                return fail_arg("must be an integer in [1, 100000000]", opt, val);
            o->have_n = 1;
        } else if (strcmp(opt, "--seed") == 0) {
            char *end = NULL;
            errno = 0;
            const unsigned long long v = strtoull(val, &end, 10);
            if (errno || end == val || *end != '\0' || val[0] == '-')
                return fail_arg("must be an integer in [0, 2^64 - 1]", opt, val);
            o->seed = v;
            o->have_seed = 1;
        } else if (strcmp(opt, "--onset") == 0) {
            if (!parse_count(val, 100000000LL, &o->onset))
                return fail_arg("must be a non-negative integer", opt, val);
        } else if (strcmp(opt, "--alt") == 0 || strcmp(opt, "--mach") == 0 ||
                   strcmp(opt, "--tamb") == 0 || strcmp(opt, "--isa-dev") == 0 ||
                   strcmp(opt, "--wf") == 0) {
            double v;
            if (!parse_double(val, &v)) return fail_arg("must be a finite number", opt, val);
            /* ranges are the engine's to check: it says which input is invalid */
            if (strcmp(opt, "--alt") == 0) o->alt = v, o->have_alt = 1;
            else if (strcmp(opt, "--mach") == 0) o->mach = v, o->have_mach = 1;
            else if (strcmp(opt, "--tamb") == 0) o->tamb = v, o->have_tamb = 1;
            else if (strcmp(opt, "--isa-dev") == 0) o->isa_dev = v, o->have_isa_dev = 1;
            else o->wf = v, o->have_wf = 1;
        } else if (strcmp(opt, "--engines") == 0) {
            if (!parse_count(val, 1000000000000LL, &o->engines) || o->engines < 1)
                return fail_arg("must be an integer in [1, 10^12]", opt, val);
            o->have_engines = 1;
        } else if (strcmp(opt, "--first-engine") == 0) {
            if (!parse_count(val, 1000000000000000LL, &o->first_engine))
                return fail_arg("must be an integer in [0, 10^15]", opt, val);
        } else if (strcmp(opt, "--flights") == 0 || strcmp(opt, "--wash-every") == 0 ||
                   strcmp(opt, "--first-onset") == 0) {
            long long v;
            if (!parse_count(val, 1000000000000LL, &v))
                return fail_arg("must be a non-negative integer", opt, val);
            /* ranges are the fleet's to check (engine_fleet_config_check) */
            if (strcmp(opt, "--flights") == 0) o->flights = v, o->have_flights = 1;
            else if (strcmp(opt, "--wash-every") == 0) o->wash_every = v, o->have_wash_every = 1;
            else o->first_onset = v, o->have_first_onset = 1;
        } else if (strcmp(opt, "--fault-share") == 0 || strcmp(opt, "--sensor-fault-share") == 0 ||
                   strcmp(opt, "--scatter-scale") == 0 ||
                   strcmp(opt, "--deterioration-scale") == 0) {
            double v;
            if (!parse_double(val, &v)) return fail_arg("must be a finite number", opt, val);
            if (strcmp(opt, "--fault-share") == 0) o->fault_share = v, o->have_fault_share = 1;
            else if (strcmp(opt, "--sensor-fault-share") == 0)
                o->sensor_fault_share = v, o->have_sensor_fault_share = 1;
            else if (strcmp(opt, "--scatter-scale") == 0)
                o->scatter_scale = v, o->have_scatter_scale = 1;
            else o->deterioration_scale = v, o->have_deterioration_scale = 1;
        } else if (strcmp(opt, "--noise") == 0) {
            if (strcmp(val, "default") == 0)
                o->noise = 1;
            else if (strcmp(val, "none") == 0)
                o->noise = 0;
            else
                return fail_arg("must be default or none", opt, val);
        } else {
            return fail_arg("is not a known option", opt, NULL);
        }
    }
    return 0;
}

/* What a file of this mode is, for "not a regular file (...)". */
static const char *file_kind(mode_t mode) {
    if (S_ISDIR(mode)) return "a directory";
    if (S_ISFIFO(mode)) return "a FIFO or pipe";
    if (S_ISCHR(mode)) return "a character device";
    if (S_ISBLK(mode)) return "a block device";
    if (S_ISSOCK(mode)) return "a socket";
    return "not a regular file";
}

/* The whole of a text file of at most `cap` bytes, NUL-terminated (free it);
 * NULL, with one line saying why, when it is not a regular file (checked
 * before it is opened, so a FIFO is never waited on, and on what was opened),
 * cannot be read, is larger, or holds a NUL byte (not text). */
static char *read_text_file(const char *path, size_t cap) {
    struct stat st;
    if (stat(path, &st) == 0 && !S_ISREG(st.st_mode)) {
        fprintf(stderr, "engine_sim: %s: not a regular file (%s)\n", path, file_kind(st.st_mode));
        return NULL;
    }
    const int fd = open(path, O_RDONLY | O_NONBLOCK);
    if (fd < 0) {
        fprintf(stderr, "engine_sim: %s: cannot open: %s\n", path, strerror(errno));
        return NULL;
    }
    if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
        fprintf(stderr, "engine_sim: %s: not a regular file (%s)\n", path, file_kind(st.st_mode));
        close(fd);
        return NULL;
    }
    FILE *f = fdopen(fd, "rb");
    if (!f) {
        fprintf(stderr, "engine_sim: %s: cannot open: %s\n", path, strerror(errno));
        close(fd);
        return NULL;
    }
    char *text = malloc(cap + 1);
    const size_t n = text ? fread(text, 1, cap + 1, f) : 0;
    const int read_error = ferror(f);
    fclose(f);
    char why[64] = "";
    if (!text || read_error)
        snprintf(why, sizeof why, "%s", !text ? "out of memory" : "cannot read");
    else if (n > cap)
        snprintf(why, sizeof why, "larger than %zu KiB", cap >> 10);
    else if ((text[n] = '\0', memchr(text, '\0', n)))
        snprintf(why, sizeof why, "not a text file (a NUL byte)");
    if (why[0]) {
        fprintf(stderr, "engine_sim: %s: %s\n", path, why);
        free(text);
        return NULL;
    }
    return text;
}

/* A built-in model by name, or an engine file (a path: libengine/README.md,
 * "Engine files"). 0, or the exit status: 2 for a bad engine file (bad input),
 * 1 for a built-in model that does not size. */
static int init_engine(engine *eng, const char *model) {
    char err[320];
    if (engine_init_named(eng, model, err, sizeof err) == ENGINE_OK) return 0;
    fprintf(stderr, "engine_sim: %s\n", err);
    for (int m = 0; m < engine_model_count(); ++m)
        if (strcmp(model, engine_model_at(m)) == 0) return 1;
    return 2;
}

/* The end of a command's output: a write error (stdout closed, a full disk)
 * is an error, not a success. */
static int finish_output(void) {
    if (fflush(stdout) != 0 || ferror(stdout)) {
        fprintf(stderr, "engine_sim: write error on stdout\n");
        return 1;
    }
    return 0;
}

static int cmd_generate(int argc, char **argv) {
    options o;
    int rc = parse_options(argc, argv, "--engine --phase --fault --severity --n --seed --noise --onset", &o);
    if (rc) return rc;
    if (!o.have_phase) return fail_arg("is required", "--phase", NULL);
    if (!o.have_n) return fail_arg("is required", "--n", NULL);
    if (!o.have_seed) return fail_arg("is required", "--seed", NULL);
    if (o.fault != ENGINE_FAULT_NONE && !o.have_severity)
        return fail_arg("is required with a fault", "--severity", NULL);
    if (o.fault == ENGINE_FAULT_NONE && o.severity != 0.0)
        return fail_arg("must be 0 with --fault none", "--severity", NULL);
    if (o.fault != ENGINE_FAULT_NONE && o.onset >= o.n) {
        fprintf(stderr, "engine_sim: --onset %lld: the fault would start after the last of "
                        "--n %lld rows (the file would be healthy)\n", o.onset, o.n);
        return 2;
    }

    engine eng;
    rc = init_engine(&eng, o.model);
    if (rc) return rc;
    engine_sampler sampler;
    engine_status s = engine_sampler_init(&sampler, o.phase, o.fault, o.severity, o.onset,
                                          o.noise, (uint64_t)o.seed);
    if (s != ENGINE_OK) {
        fprintf(stderr, "engine_sim: %s\n", engine_status_str(s));
        return 2;
    }
    printf("phase" ENGINE_CONDITION_COLUMNS(CSV_CELL));
    for (int i = 0; i < ENGINE_SENSOR_COUNT; ++i) printf(",%s", kSensorColumns[i]);
    printf(",fault,severity_pct,flight\n");
    const char *phase = engine_phase_name(o.phase);
    for (long long row = 0; row < o.n; ++row) {
        engine_sample r;
        s = engine_sampler_fill(&eng, &sampler, &r, 1, NULL);
        if (s != ENGINE_OK) {
            fprintf(stderr, "engine_sim: row %lld: %s after %d draws\n", row + 1,
                    engine_status_str(s), ENGINE_SAMPLER_MAX_REDRAWS);
            return 1;
        }
        const double *v = &r.measured.wf_kgps;
#define ROW_FORMAT(member, column) ",%.10g"
#define ROW_VALUE(member, column) , r.cond.member
        printf("%s" ENGINE_CONDITION_COLUMNS(ROW_FORMAT), phase ENGINE_CONDITION_COLUMNS(ROW_VALUE));
        for (int i = 0; i < ENGINE_SENSOR_COUNT; ++i) printf(",%.10g", v[i]);
        printf(",%s,%.10g,%lld\n", engine_fault_name((engine_fault)r.fault), r.severity_pct,
               row + 1);
        if (ferror(stdout)) break; /* /dev/full, a closed pipe: stop, do not compute on */
    }
    if (sampler.redraws)
        fprintf(stderr, "engine_sim: note: %lld operating point%s redrawn after failed solves\n",
                sampler.redraws, sampler.redraws == 1 ? "" : "s");
    return finish_output();
}

/* A fleet setting engine_fleet_config_check refused, "FIELD: why": named as
 * its option where it has one (flights -> --flights). */
static int fail_fleet_config(const char *err) {
    static const char *const fields[] = {"flights",     "fault_share",         "sensor_fault_share",
                                         "wash_every",  "scatter_scale",       "deterioration_scale",
                                         "first_onset", NULL};
    const size_t n = strcspn(err, ":");
    for (int i = 0; fields[i]; ++i)
        if (strlen(fields[i]) == n && strncmp(err, fields[i], n) == 0) {
            fputs("engine_sim: --", stderr);
            for (size_t k = 0; k < n; ++k) fputc(err[k] == '_' ? '-' : err[k], stderr);
            fprintf(stderr, "%s\n", err + n);
            return 2;
        }
    fprintf(stderr, "engine_sim: fleet: %s\n", err);
    return 2;
}

static int cmd_fleet(int argc, char **argv) {
    options o;
    int rc = parse_options(argc, argv,
                           "--engine --engines --flights --first-engine --seed --noise "
                           "--fault-share --sensor-fault-share --wash-every --scatter-scale "
                           "--deterioration-scale --first-onset",
                           &o);
    if (rc) return rc;
    if (!o.have_engines) return fail_arg("is required", "--engines", NULL);
    if (!o.have_flights) return fail_arg("is required", "--flights", NULL);
    engine_fleet_config cfg;
    engine_fleet_config_default(&cfg);
    cfg.flights = o.flights;
    cfg.noise = o.noise;
    if (o.have_seed) cfg.seed = (uint64_t)o.seed;
    if (o.have_fault_share) cfg.fault_share = o.fault_share;
    if (o.have_sensor_fault_share) cfg.sensor_fault_share = o.sensor_fault_share;
    if (o.have_wash_every) cfg.wash_every = o.wash_every;
    if (o.have_scatter_scale) cfg.scatter_scale = o.scatter_scale;
    if (o.have_deterioration_scale) cfg.deterioration_scale = o.deterioration_scale;
    if (o.have_first_onset) cfg.first_onset = o.first_onset;
    char err[320];
    if (engine_fleet_config_check(&cfg, err, sizeof err) != ENGINE_OK) return fail_fleet_config(err);

    engine eng;
    rc = init_engine(&eng, o.model);
    if (rc) return rc;
    printf("engine,flight,phase" ENGINE_CONDITION_COLUMNS(CSV_CELL));
    for (int i = 0; i < ENGINE_SENSOR_COUNT; ++i) printf(",%s", kSensorColumns[i]);
    printf(",fault,severity_pct,fault_kind,sensor_sigmas,onset_flight,wash");
    for (int f = 1; f < ENGINE_FAULT_COUNT; ++f) printf(",scatter_%s_pct", engine_fault_name((engine_fault)f));
    for (int f = 1; f < ENGINE_FAULT_COUNT; ++f) printf(",deter_%s_pct", engine_fault_name((engine_fault)f));
    printf("\n");
    long long redraws = 0;
    for (long long e = o.first_engine; e < o.first_engine + o.engines && !ferror(stdout); ++e) {
        engine_fleet_life life;
        engine_status s = engine_fleet_engine_draw(&cfg, e, &life);
        for (long long f = 0; s == ENGINE_OK && f < cfg.flights && !ferror(stdout); ++f)
            for (int ph = 0; ph < ENGINE_PHASE_COUNT; ++ph) {
                engine_fleet_sample r;
                s = engine_fleet_row(&eng, &cfg, &life, f, (engine_phase)ph, &r);
                if (s != ENGINE_OK) {
                    fprintf(stderr, "engine_sim: engine %lld flight %lld %s: %s after %d draws\n",
                            e, f, engine_phase_name((engine_phase)ph), engine_status_str(s),
                            ENGINE_SAMPLER_MAX_REDRAWS);
                    return 1;
                }
                redraws += r.redraws;
                printf("%lld,%lld,%s" ENGINE_CONDITION_COLUMNS(ROW_FORMAT), r.engine, r.flight,
                       engine_phase_name((engine_phase)r.phase) ENGINE_CONDITION_COLUMNS(ROW_VALUE));
                const double *v = &r.measured.wf_kgps;
                for (int i = 0; i < ENGINE_SENSOR_COUNT; ++i) printf(",%.10g", v[i]);
                printf(",%s,%.10g,%s,%.10g,%lld,%d", engine_fleet_fault_label(&r), r.severity_pct,
                       engine_fleet_fault_kind_name((engine_fleet_fault_kind)r.fault_kind),
                       r.sensor_sigmas, r.onset_flight, r.wash);
                for (int k = 1; k < ENGINE_FAULT_COUNT; ++k) printf(",%.10g", r.scatter_pct[k]);
                for (int k = 1; k < ENGINE_FAULT_COUNT; ++k) printf(",%.10g", r.deterioration_pct[k]);
                printf("\n");
            }
        if (s != ENGINE_OK) {
            fprintf(stderr, "engine_sim: engine %lld: %s\n", e, engine_status_str(s));
            return 1;
        }
    }
    if (redraws)
        fprintf(stderr, "engine_sim: note: %lld operating point%s redrawn after failed solves\n",
                redraws, redraws == 1 ? "" : "s");
    return finish_output();
}

static int cmd_signatures(int argc, char **argv) {
    options o;
    int rc = parse_options(argc, argv, "--engine --phase --severity --n --seed", &o);
    if (rc) return rc;
    if (!o.have_phase) return fail_arg("is required", "--phase", NULL);
    if (!o.have_severity) return fail_arg("is required", "--severity", NULL);
    if (!o.have_n) o.n = 100;
    if (!o.have_seed) o.seed = 1;

    engine eng;
    rc = init_engine(&eng, o.model);
    if (rc) return rc;
    double sig[ENGINE_FAULT_COUNT - 1][ENGINE_SENSOR_COUNT];
    engine_status s = engine_signatures(&eng, o.phase, o.severity, o.n, (uint64_t)o.seed, sig);
    if (s != ENGINE_OK) {
        fprintf(stderr, "engine_sim: signatures: %s%s\n", engine_status_str(s),
                s == ENGINE_ERR_OFF_MAP
                    ? " (a fault at this --severity takes the engine off its maps at every point "
                      "drawn; a lower one may fly)"
                    : "");
        return 1;
    }
    printf("fault");
    for (int i = 0; i < ENGINE_SENSOR_COUNT; ++i) printf(",%s", kSensorColumns[i]);
    printf("\n");
    for (int f = 1; f < ENGINE_FAULT_COUNT; ++f) {
        printf("%s", engine_fault_name((engine_fault)f));
        for (int i = 0; i < ENGINE_SENSOR_COUNT; ++i) printf(",%.6f", sig[f - 1][i]);
        printf("\n");
    }
    return finish_output();
}

static int cmd_point(int argc, char **argv) {
    options o;
    int rc = parse_options(argc, argv, "--engine --alt --mach --tamb --isa-dev --wf --fault --severity", &o);
    if (rc) return rc;
    if (!o.have_alt) return fail_arg("is required", "--alt", NULL);
    if (!o.have_mach) return fail_arg("is required", "--mach", NULL);
    if (!o.have_wf) return fail_arg("is required", "--wf", NULL);
    if (o.have_tamb == o.have_isa_dev) return fail_arg("or --isa-dev: give exactly one", "--tamb", NULL);
    if (o.fault != ENGINE_FAULT_NONE && !o.have_severity)
        return fail_arg("is required with a fault", "--severity", NULL);
    engine_conditions c = {o.alt, o.mach, o.tamb, o.wf};
    if (o.have_isa_dev && engine_conditions_isa(o.alt, o.mach, o.isa_dev, o.wf, &c) != ENGINE_OK)
        return fail_arg("is outside the ISA range -1000..32000 m", "--alt", NULL);
    engine eng;
    rc = init_engine(&eng, o.model);
    if (rc) return rc;
    engine_health h;
    memset(&h, 0, sizeof h);
    if (o.fault != ENGINE_FAULT_NONE) h.severity_pct[o.fault] = o.severity;
    {
        const struct { const char *opt; double v, lo, hi; } lim[] = {
            {"--alt", c.alt_m, ENGINE_ALT_MIN_M, ENGINE_ALT_MAX_M},
            {"--mach", c.mach, ENGINE_MACH_MIN, ENGINE_MACH_MAX},
            {o.have_tamb ? "--tamb" : "--isa-dev", c.tamb_K, ENGINE_TAMB_MIN_K, ENGINE_TAMB_MAX_K},
        };
        for (size_t i = 0; i < sizeof lim / sizeof lim[0]; ++i)
            if (!(lim[i].v >= lim[i].lo && lim[i].v <= lim[i].hi)) {
                fprintf(stderr, "engine_sim: %s: %g%s is outside the engine's range %g..%g%s\n",
                        lim[i].opt, lim[i].v, i == 2 ? " K (ambient)" : "", lim[i].lo, lim[i].hi,
                        i == 2 ? " K" : "");
                return 2;
            }
        if (!(c.wf_kgps > 0.0 && c.wf_kgps <= ENGINE_WF_MAX_KGPS)) {
            fprintf(stderr, "engine_sim: --wf: %g is outside the engine's range (0, %g] kg/s\n",
                    c.wf_kgps, ENGINE_WF_MAX_KGPS);
            return 2;
        }
    }
    engine_point p;
    engine_status s = engine_solve(&eng, &c, &h, &p);
    if (s != ENGINE_OK) {
        fprintf(stderr, "engine_sim: point H=%g M=%g Tamb=%g Wf=%g: %s\n", c.alt_m, c.mach,
                c.tamb_K, c.wf_kgps, engine_status_str(s));
        return s == ENGINE_ERR_INVALID_INPUT ? 2 : 1;
    }
    printf("key,value\n");
#define KEY_FORMAT(member, column) column ",%.10g\n"
#define KEY_VALUE(member, column) , c.member
    printf(ENGINE_CONDITION_COLUMNS(KEY_FORMAT) ENGINE_CONDITION_COLUMNS(KEY_VALUE));
    const double *v = &p.sensors.wf_kgps;
    for (int i = 0; i < ENGINE_SENSOR_COUNT; ++i) printf("%s,%.10g\n", kSensorColumns[i], v[i]);
#define ROW(name, x) printf("%s,%.10g\n", name, x)
    ROW("T4_K", p.st[ENGINE_ST_4].tt_K);
    ROW("airflow_kgps", p.st[ENGINE_ST_2].w_kgps);
    ROW("bypass_ratio", p.bpr);
    ROW("thrust_N", p.thrust_N);
    ROW("fan_beta", p.fan.beta);
    ROW("fan_nc_rel", p.fan.nc_rel);
    ROW("fan_surge_margin", p.fan.surge_margin);
    ROW("lpc_beta", p.lpc.beta);
    ROW("lpc_nc_rel", p.lpc.nc_rel);
    ROW("lpc_surge_margin", p.lpc.surge_margin);
    ROW("hpc_beta", p.hpc.beta);
    ROW("hpc_nc_rel", p.hpc.nc_rel);
    ROW("hpc_surge_margin", p.hpc.surge_margin);
    ROW("hpt_pr", p.hpt.pr);
    ROW("lpt_pr", p.lpt.pr);
    ROW("core_nozzle_choked", p.core_nozzle_choked);
    ROW("bypass_nozzle_choked", p.bypass_nozzle_choked);
#undef ROW
    printf("iterations,%d\nresidual_norm,%.3g\n", p.iterations, p.residual_norm);
    return finish_output();
}

static int cmd_design(int argc, char **argv) {
    options o;
    int rc = parse_options(argc, argv, "--engine", &o);
    if (rc) return rc;
    engine eng;
    rc = init_engine(&eng, o.model);
    if (rc) return rc;
    const engine_design *d = &eng.design;
    printf("key,value\n");
#define ROW(name, v) printf("%s,%.10g\n", name, v)
    ROW("airflow_kgps", d->w2_kgps);
    ROW("bypass_ratio", d->bpr);
    ROW("fan_pressure_ratio", d->fan_pr);
    ROW("lpc_pressure_ratio", d->lpc_pr);
    ROW("hpc_pressure_ratio", d->hpc_pr);
    ROW("overall_pressure_ratio", d->opr);
    ROW("turbine_entry_temperature_K", d->t4_K);
    ROW("fuel_flow_kgps", d->wf_kgps);
    ROW("n1_rpm", d->n1_rpm);
    ROW("n2_rpm", d->n2_rpm);
    ROW("hpt_pressure_ratio", d->hpt_pr);
    ROW("lpt_pressure_ratio", d->lpt_pr);
    ROW("t3_K", d->t3_K);
    ROW("t45_K", d->t45_K);
    ROW("egt_K", d->t5_K);
    ROW("thrust_N", d->thrust_N);
    ROW("core_nozzle_area_m2", d->a_core_m2);
    ROW("bypass_nozzle_area_m2", d->a_bypass_m2);
    ROW("inertia_lp_kgm2", d->inertia_lp_kgm2);
    ROW("inertia_hp_kgm2", d->inertia_hp_kgm2);
#undef ROW
    return finish_output();
}

/* engine_sim map FILE [--speed S --beta B] */
static int cmd_map(int argc, char **argv) {
    if (argc < 1 || strncmp(argv[0], "--", 2) == 0) {
        fprintf(stderr, "engine_sim: map: give the map file (engine_sim map FILE)\n");
        return 2;
    }
    const char *path = argv[0];
    double speed = 0.0, beta = 0.0;
    int have_speed = 0, have_beta = 0;
    for (int i = 1; i < argc; ++i) {
        const int is_speed = strcmp(argv[i], "--speed") == 0;
        if (!is_speed && strcmp(argv[i], "--beta") != 0)
            return fail_arg("is not an option of map (--speed, --beta)", argv[i], NULL);
        if (i + 1 >= argc) return fail_arg("needs a value", argv[i], NULL);
        if (!parse_double(argv[i + 1], is_speed ? &speed : &beta))
            return fail_arg("must be a number", argv[i], argv[i + 1]);
        if (is_speed) have_speed = 1; else have_beta = 1;
        ++i;
    }
    if (have_speed != have_beta) {
        fprintf(stderr, "engine_sim: map: give --speed and --beta together\n");
        return 2;
    }
    char *text = read_text_file(path, 4 << 20);
    if (!text) return 2;
    static engine_map m;
    char err[320];
    const engine_status s = engine_map_parse(text, path, &m, err, sizeof err);
    free(text);
    if (s != ENGINE_OK) {
        fprintf(stderr, "engine_sim: %s\n", err);
        return 2;
    }
    printf("key,value\nkind,%s\ntitle,\"%s\"\n",
           m.kind == ENGINE_MAP_COMPRESSOR ? "compressor" : "turbine", m.title);
    printf("speed_lines,%d\nbeta_lines,%d\n", m.n_speeds, m.n_betas);
    printf("speed_min,%.10g\nspeed_max,%.10g\nbeta_min,%.10g\nbeta_max,%.10g\n", m.speed[0],
           m.speed[m.n_speeds - 1], m.beta[0], m.beta[m.n_betas - 1]);
    if (have_speed) {
        double wc, pr, eff;
        const engine_status e = engine_map_eval(&m, speed, beta, &wc, &pr, &eff);
        if (e != ENGINE_OK && e != ENGINE_ERR_OFF_MAP) {
            fprintf(stderr, "engine_sim: %s: speed %g, beta %g: %s\n", path, speed, beta,
                    engine_status_str(e));
            return 2;
        }
        printf("corrected_flow,%.10g\npressure_ratio,%.10g\nefficiency,%.10g\non_map,%d\n", wc,
               pr, eff, e == ENGINE_OK);
    }
    return finish_output();
}

int main(int argc, char **argv) {
    if (argc < 2) {
        usage(stderr);
        return 2;
    }
    const char *cmd = argv[1];
    if (strcmp(cmd, "generate") == 0) return cmd_generate(argc - 2, argv + 2);
    if (strcmp(cmd, "signatures") == 0) return cmd_signatures(argc - 2, argv + 2);
    if (strcmp(cmd, "fleet") == 0) return cmd_fleet(argc - 2, argv + 2);
    if (strcmp(cmd, "design") == 0) return cmd_design(argc - 2, argv + 2);
    if (strcmp(cmd, "point") == 0) return cmd_point(argc - 2, argv + 2);
    if (strcmp(cmd, "map") == 0) return cmd_map(argc - 2, argv + 2);
    if (strcmp(cmd, "--help") == 0 || strcmp(cmd, "-h") == 0) {
        usage(stdout);
        return 0;
    }
    fprintf(stderr, "engine_sim: unknown command '%s'\n", cmd);
    usage(stderr);
    return 2;
}
