# firmware/hal: the hardware-layer interface the servo is written against (a concept, header-only).
focrt_library(fw_hal FREESTANDING)
