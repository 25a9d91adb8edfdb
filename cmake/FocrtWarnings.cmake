# Warnings are errors everywhere. focrt_freestanding(target) adds the MCU rules (no exceptions, no RTTI)
# to a compiled target that must also build for the Cortex-M4F.
add_compile_options(-Wall -Wextra -Wpedantic -Wdouble-promotion -Wshadow -Wcast-align -Wformat=2
                    -Wimplicit-fallthrough -Werror $<$<COMPILE_LANGUAGE:CXX>:-Wnon-virtual-dtor>)

function(focrt_freestanding target)
  # Header-only (INTERFACE) libraries must not push -fno-rtti/-fno-exceptions onto the host programs that
  # use them (iceoryx and yaml-cpp need RTTI and exceptions): for them the rules are enforced by the cross
  # build, whose toolchain compiles everything without exceptions or RTTI (every freestanding header is
  # compiled there, firmware/targets/mps2_an386/libs_selftest), and by the freestanding_rules test.
  get_target_property(type ${target} TYPE)
  if(type STREQUAL "INTERFACE_LIBRARY")
    return()
  endif()
  target_compile_options(${target} PRIVATE $<$<COMPILE_LANGUAGE:CXX>:-fno-exceptions -fno-rtti>)
endfunction()
