# Freestanding libs on the MCU: every header of libs/{foc,motor,control,protocol} is compiled into
# libs_headers (a generated translation unit), and libs_selftest runs float32 checks under QEMU.
set(all_headers_cpp ${CMAKE_CURRENT_BINARY_DIR}/all_freestanding_headers.cpp)
set(content "// generated: includes every freestanding header so the cross build compiles each one\n")
foreach(lib foc motor control protocol)
  file(GLOB_RECURSE hdrs CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/libs/${lib}/include/*.hpp)
  foreach(h ${hdrs})
    string(APPEND content "#include \"${h}\"\n")
  endforeach()
endforeach()
file(GENERATE OUTPUT ${all_headers_cpp} CONTENT "${content}")
add_library(focrt_freestanding_headers STATIC ${all_headers_cpp})
target_link_libraries(focrt_freestanding_headers PRIVATE focrt::foc focrt::motor focrt::control focrt::protocol)

focrt_add_m4_image(NAME libs_selftest SOURCES libs_selftest.cpp LIBS focrt::foc focrt_freestanding_headers)
