# Cortex-M4F target (mps2-an386 under qemu-system-arm): startup, linker script, semihosting, SysTick.
# focrt_add_m4_image(NAME n SOURCES ... [LIBS ...]) builds images/n.elf and prints its section sizes.
add_library(focrt_m4_runtime STATIC startup.cpp call_main.c semihosting.cpp systick.cpp)
target_include_directories(focrt_m4_runtime PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(focrt_m4_runtime PUBLIC cxx_std_20)

set(FOCRT_M4_LINKER_SCRIPT ${CMAKE_CURRENT_SOURCE_DIR}/mps2_an386.ld CACHE INTERNAL "")

function(focrt_add_m4_image)
  cmake_parse_arguments(I "" "NAME" "SOURCES;LIBS" ${ARGN})
  add_executable(${I_NAME} ${I_SOURCES})
  set_target_properties(${I_NAME} PROPERTIES SUFFIX ".elf" RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/images
                                             LINK_DEPENDS ${FOCRT_M4_LINKER_SCRIPT})
  # The runtime library is linked whole so the vector table and handlers are always present.
  target_link_libraries(${I_NAME} PRIVATE -Wl,--whole-archive focrt_m4_runtime -Wl,--no-whole-archive
                                          ${I_LIBS} m)
  target_include_directories(${I_NAME} PRIVATE $<TARGET_PROPERTY:focrt_m4_runtime,INTERFACE_INCLUDE_DIRECTORIES>)
  target_link_options(${I_NAME} PRIVATE -T${FOCRT_M4_LINKER_SCRIPT} -Wl,-Map=${CMAKE_BINARY_DIR}/images/${I_NAME}.map)
  add_custom_command(TARGET ${I_NAME} POST_BUILD COMMAND ${CMAKE_SIZE} -A $<TARGET_FILE:${I_NAME}>
                     > ${CMAKE_BINARY_DIR}/images/${I_NAME}.size VERBATIM)
endfunction()

file(GLOB image_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${image_dirs})
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
