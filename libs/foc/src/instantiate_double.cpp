// Compile check for the header-only core (double): explicitly instantiates every class template and calls
// every function template of libs/foc with double, so the Cortex-M4F cross build (m4 preset) and the host
// build both prove the whole library compiles under the project's warnings and the freestanding rules
// (-fno-exceptions -fno-rtti, -Wdouble-promotion). Nothing links against this library; it must never grow
// runtime code of its own.
#include "exercise_all.hpp"

namespace focrt::foc {

template class Pi<double>;
template class PiVelocity<double>;
template class CurrentLoop<double>;
template class FieldWeakening<double>;
template class ThermalModel<double>;

// External linkage so nothing is discarded before it is compiled.
double foc_instantiate_all_double(double x) {
  return check::exercise_all(x);
}

}  // namespace focrt::foc
