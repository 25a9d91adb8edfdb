focrt_add_m4_image(NAME m4_exit_status SOURCES exit_status.cpp)
