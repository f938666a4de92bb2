// map_table.hpp - evaluation of a component map held as a table (engine_map,
// engine.h): per speed line a cubic Hermite curve along beta, then a cubic
// Hermite curve along speed through those values. Every node's slope is the
// three-point (Bessel) slope of its neighbours, the same from either side,
// so the surface is C1: value and first derivatives are continuous across
// cell edges (the second derivative jumps there), which Newton and its
// difference Jacobian need. Beyond the first or last node the curve goes on
// as the straight line of the end slope, so a Newton iterate that steps off
// the table still sees a smooth, monotone map; the caller is told it is off.
#pragma once

#include "engine.h"

namespace eng {

struct MapValue {
    double wc, pr, eff;
    bool off;  // speed or beta outside the table
};

MapValue map_table_eval(const engine_map& m, double speed, double beta);

// A compressor table's pressure ratio on its first beta line (the surge side).
double map_table_surge_pr(const engine_map& m, double speed);

// A turbine table's beta (table units) where its pressure ratio is pr at this
// speed: the inverse of min + beta' (max - min); beta' outside 0 .. 1 is off.
double map_table_turbine_beta(const engine_map& m, double speed, double pr);

}  // namespace eng
