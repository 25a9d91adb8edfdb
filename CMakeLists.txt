cmake_minimum_required(VERSION 3.25)
project(focrt VERSION 0.1.0 LANGUAGES C CXX ASM)

# focrt: one libs/ tree, two halves. The host build (default) builds every library, the SIL firmware,
# the host apps and all tests. The cross build (toolchain cmake/arm-none-eabi.cmake, preset "m4") builds
# only the freestanding libraries and the Cortex-M4F firmware images.

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(FOCRT_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(FOCRT_FUZZ "Build libFuzzer targets (clang only)" OFF)
set(FOCRT_M4_BUILD_DIR "" CACHE PATH "Cross build directory whose firmware images CTest runs under QEMU")

if(CMAKE_CROSSCOMPILING)
  set(FOCRT_HOST OFF)
else()
  set(FOCRT_HOST ON)
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(FocrtWarnings)
include(FocrtLibrary)

if(FOCRT_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

# Freestanding libraries: header-only INTERFACE targets usable on the MCU and on the host.
add_subdirectory(libs/foc)
add_subdirectory(libs/motor)
add_subdirectory(libs/control)
add_subdirectory(libs/protocol)
add_subdirectory(firmware)

if(FOCRT_HOST)
  foreach(dir libs/can libs/ipc libs/config libs/cli libs/telemetry interfaces rt libs/robot libs/stack_tools
              libs/transport libs/sim apps)
    add_subdirectory(${dir})
  endforeach()
  enable_testing()
  add_subdirectory(tests)
endif()
