#!/usr/bin/env bash
# Runs one Cortex-M4F image under qemu-system-arm (mps2-an386, semihosting) and checks its exit status.
#   run_qemu.sh IMAGE.elf [EXPECTED_STATUS] [extra qemu args...]
# Semihosting text (QEMU writes it to stderr) is copied to stdout. A missing image is an error that says
# how to build it; a hung image is killed after FOCRT_QEMU_TIMEOUT seconds (default 120).
set -uo pipefail
image=$1
expected=${2:-0}
shift $(( $# >= 2 ? 2 : 1 ))
if [[ ! -f $image ]]; then
  echo "firmware image not found: $image (build the cross preset first: cmake --preset m4 && cmake --build --preset m4)" >&2
  exit 1
fi
timeout "${FOCRT_QEMU_TIMEOUT:-120}" qemu-system-arm -machine mps2-an386 -nographic -monitor none -serial none \
  -semihosting-config enable=on,target=native "$@" -kernel "$image" 2>&1 </dev/null
status=$?
if [[ $status -eq 124 ]]; then
  echo "qemu timed out running $image" >&2
  exit 1
fi
if [[ $status -ne $expected ]]; then
  echo "image $image exited with status $status, expected $expected" >&2
  exit 1
fi
exit 0
