// sensors.cpp - Gaussian sensor noise on the measured variables.
//
// Default standard deviations (relative to the reading), from the NASA
// gas-path diagnostics literature (Kobayashi & Simon, "Evaluation of an
// enhanced bank of Kalman filters for in-flight aircraft engine sensor fault
// diagnostics", ASME J. Eng. Gas Turbines Power 127, 2005, sensor table,
// given there as % of the take-off value): spool speeds 0.25 %, pressures
// 0.5 %, temperatures 0.75 %; fuel flow 0.5 %. See libengine/README.md.
#include "engine.h"

namespace {
#define ENGINE_SENSOR_COLUMN_(member, column) column,
const char* const kSensorNames[ENGINE_SENSOR_COUNT] = {ENGINE_SENSORS(ENGINE_SENSOR_COLUMN_)};
#undef ENGINE_SENSOR_COLUMN_
}  // namespace

extern "C" {

const char* engine_sensor_name(int i) {
    return (i >= 0 && i < ENGINE_SENSOR_COUNT) ? kSensorNames[i] : nullptr;
}

void engine_noise_default(engine_noise* n) {
    if (!n) return;
    n->wf = 0.005;
    n->n1 = 0.0025;
    n->n2 = 0.0025;
    n->t_lpc = n->t_hpc = n->t_hpt = n->t_lpt = 0.0075;
    n->p_lpc = n->p_hpc = n->p_hpt = n->p_lpt = 0.005;
}

void engine_add_noise(const engine_snapshot* clean, const engine_noise* noise, engine_rng* rng,
                      engine_snapshot* noisy) {
    if (!clean || !noise || !rng || !noisy) return;
    // Struct order fixes the draw order, so a seed gives one stream.
    const double* c = &clean->wf_kgps;
    const double* sd = &noise->wf;
    double v[ENGINE_SENSOR_COUNT];
    for (int i = 0; i < ENGINE_SENSOR_COUNT; ++i)
        v[i] = c[i] * (1.0 + sd[i] * engine_rng_normal(rng));
    double* o = &noisy->wf_kgps;
    for (int i = 0; i < ENGINE_SENSOR_COUNT; ++i) o[i] = v[i];
}

}  // extern "C"

static_assert(sizeof(engine_snapshot) == ENGINE_SENSOR_COUNT * sizeof(double),
              "engine_snapshot must be ENGINE_SENSOR_COUNT packed doubles");
static_assert(sizeof(engine_noise) == ENGINE_SENSOR_COUNT * sizeof(double),
              "engine_noise must match engine_snapshot");
