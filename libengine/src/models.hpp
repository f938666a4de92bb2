// models.hpp - the engine models libengine simulates. A model is data: a
// name, a design-point specification (Turbofan::size turns it into the map
// scalars, areas and design results) and its flight envelopes. All models
// share the elements and the fixed losses of turbofan.cpp; the built-in models
// fly the analytic component maps (normalised, so each model's sizing scales
// them), an engine file's model may name map tables instead.
#pragma once

#include <cstdint>

#include "engine.h"
#include "maps.hpp"

namespace eng {

constexpr uint32_t kMagic = 0x6a657466u;  // "jetf": set by engine_init_model

// The inputs of the design-point sizing (sea-level static ISA, take-off rating).
struct DesignSpec {
    double w2_kgps, bpr, fan_pr, lpc_pr, hpc_pr, t4_K;
    double eff_fan, eff_lpc, eff_hpc, eff_hpt, eff_lpt;
    double n1_rpm, n2_rpm;
    double inertia_lp_kgm2, inertia_hp_kgm2;
};

struct EngineModel {
    const char* name;
    DesignSpec spec;
    engine_envelope envelope[ENGINE_PHASE_COUNT];  // take-off, cruise
    const MapSet* maps;                            // nullptr: the analytic maps
};

extern const EngineModel kModels[];
extern const int kModelCount;

// Index of a model by name; -1 if unknown (or name is NULL).
int model_index(const char* name);

// The model of an initialised engine; nullptr if eng is NULL or not initialised.
const EngineModel* model_of(const engine* eng);

// A model read from an engine file (engine_file.cpp), by its registry index;
// nullptr if none. An engine's `model` is kModelCount + that index.
const EngineModel* file_model(int index);

// The maps an initialised engine flies (the analytic maps if eng is not
// initialised).
const MapSet& maps_of(const engine* eng);

// A zeroed design with the specification filled in (the sizing does the rest).
void design_from_spec(const DesignSpec& s, engine_design& d);

}  // namespace eng
