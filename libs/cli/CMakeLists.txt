# libs/cli: the one command-line parser of every focrt program (option table, typed values with ranges,
# positionals, messages naming the option and the value, generated --help). Host only; standard library
# only (no Eigen, no iceoryx), so any binary can link it.
add_library(focrt_cli STATIC src/option_parser.cpp)
add_library(focrt::cli ALIAS focrt_cli)
target_include_directories(focrt_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(focrt_cli PUBLIC cxx_std_20)
