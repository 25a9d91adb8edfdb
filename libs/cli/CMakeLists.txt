# libs/cli: the one command-line parser of every focrt program (option table, typed values with ranges,
# positionals, messages naming the option and the value, generated --help). Host only; standard library
# only (no Eigen, no iceoryx), so any binary can link it.
focrt_library(cli SOURCES src/option_parser.cpp)
