// burner.cpp - combustor energy balance on fuel flow, then the liner loss.
#include "elements.hpp"
#include "gas.hpp"

namespace eng {

void Burner::run(const Station& in, double Wf, Station& out) const {
    // Fuel enters at the enthalpy reference (298.15 K); LHV is released with
    // combustion efficiency eff. Mass: W4 = W3 + Wf; FAR is fuel / dry air.
    Station hot;
    hot.W = in.W + Wf;
    const double air = in.W / (1.0 + in.far);
    hot.far = (in.far * air + Wf) / air;
    hot.ht = (in.W * in.ht + Wf * kLHV * eff) / hot.W;
    const double guess = in.Tt + Wf * kLHV * eff / (hot.W * 1200.0);
    hot.Tt = gas_T_from_h(hot.ht, hot.far, guess);
    // The liner loss scales with the inlet (cold) corrected flow.
    const double q = corrected_flow(in.W, in) / loss.wc_design;
    hot.Pt = in.Pt * (1.0 - loss.loss_design * q * q);
    out = hot;
}

}  // namespace eng
