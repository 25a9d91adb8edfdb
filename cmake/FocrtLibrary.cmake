# focrt_library(<name> [FREESTANDING] [SOURCES <file>...]) declares one focrt library the way every focrt
# library is laid out: target focrt_<name> with the alias focrt::<name>, its headers in ./include (public to
# its users), C++20. With SOURCES it is a STATIC library, without them a header-only INTERFACE library.
# FREESTANDING adds the MCU rules (focrt_freestanding). Dependencies and any further include directories
# are the caller's own target_link_libraries / target_include_directories.
function(focrt_library name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "FREESTANDING" "" "SOURCES")
  if(arg_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "focrt_library(${name}): unexpected arguments ${arg_UNPARSED_ARGUMENTS}")
  endif()
  set(target focrt_${name})
  if(arg_SOURCES)
    add_library(${target} STATIC ${arg_SOURCES})
    set(scope PUBLIC)
  else()
    add_library(${target} INTERFACE)
    set(scope INTERFACE)
  endif()
  add_library(focrt::${name} ALIAS ${target})
  target_include_directories(${target} ${scope} ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_compile_features(${target} ${scope} cxx_std_20)
  if(arg_FREESTANDING)
    focrt_freestanding(${target})
  endif()
endfunction()
