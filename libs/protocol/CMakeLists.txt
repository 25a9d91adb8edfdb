# libs/protocol: freestanding, header-only (no heap, no exceptions, no RTTI, no OS headers).
focrt_library(protocol FREESTANDING)
