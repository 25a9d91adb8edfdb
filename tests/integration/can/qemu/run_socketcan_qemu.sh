#!/usr/bin/env bash
# Runs the static SocketCAN test program against a real kernel CAN stack with vcan.
#   run_socketcan_qemu.sh --binary PATH --cache DIR [--timeout SECONDS]
# Where this kernel has PF_CAN and vcan can be created, the program runs natively. Otherwise a Debian
# kernel (linux-image-<abi>-amd64-unsigned, fetched once with apt-get download into DIR) boots under
# qemu-system-x86_64 with an initramfs of busybox-static, the can-dev/vcan/can/can-raw modules, can-utils'
# candump with its libraries, and the test program; /init creates vcan0 (MTU 72), runs the tests and prints
# a result marker on the serial console, which this script checks.
set -euo pipefail

binary= cache= timeout_s=240
while (($#)); do
  case $1 in
    --binary) binary=$2; shift 2 ;;
    --cache) cache=$2; shift 2 ;;
    --timeout) timeout_s=$2; shift 2 ;;
    *) echo "usage: $0 --binary PATH --cache DIR [--timeout S]" >&2; exit 2 ;;
  esac
done
[[ -x $binary && -n $cache ]] || { echo "usage: $0 --binary PATH --cache DIR" >&2; exit 2; }
here=$(cd "$(dirname "$0")" && pwd)
start_ns=$(date +%s%N)
log() { printf '[socketcan-qemu] %s\n' "$*" >&2; }

if "$binary" --probe 2>/dev/null; then
  log "this kernel has PF_CAN and vcan: running natively"
  exec "$binary"
fi

for tool in qemu-system-x86_64 dpkg-deb xz apt-get; do
  command -v "$tool" >/dev/null || { log "missing $tool (Debian packages qemu-system-x86, dpkg, xz-utils)"; exit 1; }
done
busybox=/bin/busybox  # busybox-static: the initramfs has no libc
[[ -x $busybox ]] && ! ldd "$busybox" >/dev/null 2>&1 ||
  { log "need a static /bin/busybox (Debian package busybox-static)"; exit 1; }

mkdir -p "$cache"
kernel="$cache/vmlinux"
moddir="$cache/modules"
modules=(can-dev vcan can can-raw sja1000 kvaser_pci)
have_modules=1
for m in "${modules[@]}"; do [[ -f $moddir/$m.ko ]] || have_modules=0; done
if [[ ! -s $kernel ]] || ((!have_modules)); then
  # The generic flavour: the cloud flavour is built without CAN.
  find_kernel_package() {
    local p
    p=$(apt-cache depends linux-image-amd64 2>/dev/null | awk '/Depends: linux-image-[0-9]/{print $2; exit}')
    if [[ -z $p ]]; then
      p=$(apt-cache search --names-only '^linux-image-[0-9.]+-[0-9]+-amd64-unsigned$' 2>/dev/null |
        awk '{print $1}' | sort -V | tail -1)
      p=${p%-unsigned}
    fi
    [[ -n $p ]] && echo "$p-unsigned"
  }
  fetch_kernel_package() {
    local p
    p=$(find_kernel_package) || return 1
    log "fetching $p"
    rm -rf "$cache/deb" "$cache/root" && mkdir -p "$cache/deb"
    (cd "$cache/deb" && apt-get download -q "$p" 2>&1 | grep -v '^W: Download is performed unsandboxed' >&2)
    ls "$cache"/deb/*.deb >/dev/null 2>&1
  }
  if ! fetch_kernel_package; then
    # Package lists missing or stale (the archive replaced that kernel): refresh them once, as root.
    if [[ $(id -u) -eq 0 ]]; then
      log "refreshing the package lists (apt-get update)"
      apt-get update -qq >/dev/null 2>&1 || true
    fi
    fetch_kernel_package || { log "cannot download a Debian linux-image-*-amd64-unsigned package"; exit 1; }
  fi
  dpkg-deb -x "$cache"/deb/*.deb "$cache/root"
  vmlinuz=$(ls "$cache"/root/boot/vmlinuz-* | head -1)
  # The bzImage carries the kernel as an XZ stream; the uncompressed ELF boots twice as fast (PVH entry).
  offset=$(LC_ALL=C grep -obUaP '\xfd7zXZ\x00' "$vmlinuz" | head -1 | cut -d: -f1 || true)
  # xz stops at the end of the first stream and tail then dies of SIGPIPE: not an error here.
  if [[ -n $offset ]]; then
    (set +o pipefail; tail -c +$((offset + 1)) "$vmlinuz" | xz -dc --single-stream >"$kernel.tmp" 2>/dev/null) || true
  fi
  if [[ -s $kernel.tmp && $(head -c 4 "$kernel.tmp" | od -An -c | tr -d ' \n') == 177ELF ]]; then
    mv "$kernel.tmp" "$kernel"
  else
    log "no XZ payload found: booting the compressed bzImage"
    rm -f "$kernel.tmp"
    cp "$vmlinuz" "$kernel"
  fi
  mkdir -p "$moddir.tmp"
  for m in "${modules[@]}"; do
    f=$(find "$cache/root/lib/modules" -name "$m.ko*" | head -1)
    [[ -n $f ]] || { log "module $m missing from $pkg"; exit 1; }
    case $f in
      *.ko.xz) xz -dc "$f" >"$moddir.tmp/$m.ko" ;;
      *.ko.zst) zstd -dqc "$f" >"$moddir.tmp/$m.ko" ;;
      *.ko.gz) gzip -dc "$f" >"$moddir.tmp/$m.ko" ;;
      *) cp "$f" "$moddir.tmp/$m.ko" ;;
    esac
  done
  rm -rf "$moddir" && mv "$moddir.tmp" "$moddir"
  rm -rf "$cache/deb" "$cache/root"
fi

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
root="$work/root"
mkdir -p "$root"/{bin,dev,proc,sys,tmp,lib/modules}
cp "$busybox" "$root/bin/busybox"
cp "$moddir"/*.ko "$root/lib/modules/"
cp "$binary" "$root/bin/can_socketcan_static"
# can-utils' candump is dynamically linked: bring it with its libraries.
if command -v candump >/dev/null; then
  cd_bin=$(command -v candump)
  cp "$cd_bin" "$root/bin/candump"
  for lib in $(ldd "$cd_bin" | grep -o '/[^ ]*'); do
    mkdir -p "$root$(dirname "$lib")"
    cp -L "$lib" "$root$lib"
  done
fi
cp "$here/init" "$root/init"
chmod +x "$root/init"
if command -v cpio >/dev/null; then
  (cd "$root" && find . | cpio -o -H newc --quiet) >"$work/initrd.cpio"
else
  (cd "$root" && find . | "$busybox" cpio -o -H newc 2>/dev/null) >"$work/initrd.cpio"
fi

log "booting $(basename "$kernel") under qemu-system-x86_64"
rc=0
# Two emulated SJA1000 controllers (kvaser_pci) on one QEMU CAN bus become can0 and can1.
timeout "$timeout_s" qemu-system-x86_64 -m 512 -nographic -no-reboot -no-user-config -nodefaults -serial stdio \
  -object can-bus,id=canbus0 -device kvaser_pci,canbus=canbus0 -device kvaser_pci,canbus=canbus0 \
  -kernel "$kernel" -initrd "$work/initrd.cpio" -append "console=ttyS0 quiet panic=-1" \
  </dev/null >"$work/console.raw" 2>&1 || rc=$?
tr -d '\r' <"$work/console.raw" >"$work/console.log"
cat "$work/console.log"
elapsed_ms=$((($(date +%s%N) - start_ns) / 1000000))
if ((rc == 124)); then
  log "qemu timed out after ${timeout_s}s"
  exit 1
fi
marker=$(grep -a '^FOCRT-SOCKETCAN-RESULT ' "$work/console.log" | tail -1 || true)
log "marker: ${marker:-none}; wall time ${elapsed_ms} ms"
[[ $marker == "FOCRT-SOCKETCAN-RESULT rc=0" ]]
