# Warnings are errors everywhere. focrt_freestanding(target) adds the MCU rules (no exceptions, no RTTI)
# to a target that must also build for the Cortex-M4F.
add_compile_options(-Wall -Wextra -Wpedantic -Wdouble-promotion -Wshadow -Wcast-align -Wformat=2
                    -Wimplicit-fallthrough -Werror $<$<COMPILE_LANGUAGE:CXX>:-Wnon-virtual-dtor>)

function(focrt_freestanding target)
  get_target_property(type ${target} TYPE)
  if(type STREQUAL "INTERFACE_LIBRARY")
    set(scope INTERFACE)
  else()
    set(scope PRIVATE)
  endif()
  target_compile_options(${target} ${scope} $<$<COMPILE_LANGUAGE:CXX>:-fno-exceptions -fno-rtti>)
endfunction()
