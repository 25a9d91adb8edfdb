// Compile check for the header-only core (float): explicitly instantiates every class template and calls
// every function template of libs/foc with float, so the Cortex-M4F cross build (m4 preset) and the host
// build both prove the whole library compiles under the project's warnings and the freestanding rules
// (-fno-exceptions -fno-rtti, -Wdouble-promotion). Nothing links against this library; it must never grow
// runtime code of its own. Its object must reference no double-precision helper (__aeabi_d*) in the cross
// build: that is how float code is shown never to promote.
#include "exercise_all.hpp"

namespace focrt::foc {

template class Pi<float>;
template class PiVelocity<float>;
template class CurrentLoop<float>;
template class FieldWeakening<float>;
template class ThermalModel<float>;

// External linkage so nothing is discarded before it is compiled.
float foc_instantiate_all_float(float x) {
  return check::exercise_all(x);
}

}  // namespace focrt::foc
