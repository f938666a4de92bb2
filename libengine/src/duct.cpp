// duct.cpp - pressure loss scaling with corrected flow squared; adiabatic.
#include "elements.hpp"

namespace eng {

void Duct::run(const Station& in, Station& out) const {
    const double q = corrected_flow(in.W, in) / wc_design;
    out = in;
    out.Pt = in.Pt * (1.0 - loss_design * q * q);
}

}  // namespace eng
