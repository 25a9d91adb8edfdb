# libs/motor: freestanding, header-only (no heap, no exceptions, no RTTI, no OS headers).
focrt_library(motor FREESTANDING)
# The motor constants (Kt, KV, flux linkage) are libs/foc's.
target_link_libraries(focrt_motor INTERFACE focrt::foc)
