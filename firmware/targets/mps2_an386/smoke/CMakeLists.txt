focrt_add_m4_image(NAME m4_smoke SOURCES smoke.cpp)
