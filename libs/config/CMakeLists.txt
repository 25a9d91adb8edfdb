# libs/config: YAML deployments (yaml-cpp) loaded through per-struct schema visitors.
find_package(yaml-cpp REQUIRED)
focrt_library(config SOURCES src/deployment.cpp src/firmware_schema.cpp)
target_link_libraries(focrt_config PUBLIC yaml-cpp focrt::rt focrt::interfaces)
# sim_preset accepts the names of libs/motor's preset table (header-only).
target_link_libraries(focrt_config PUBLIC focrt::motor)
# The firmware's config schema (fw/config.hpp, header-only) is the table of firmware keys.
target_link_libraries(focrt_config PUBLIC focrt::fw_app)
