#!/usr/bin/env bash
# Runs programs against a real kernel CAN stack with vcan.
#   run_socketcan_qemu.sh --binary PATH --cache DIR [--timeout SECONDS]
#   run_socketcan_qemu.sh --guest-script FILE --cache DIR [--include PATH]... [--tool NAME]...
#                         [--file SRC[:DEST]]... [--memory MB] [--smp N] [--timeout SECONDS]
# --binary: the static SocketCAN test program (gtest). Where this kernel has PF_CAN and vcan can be
# created, it runs natively. Otherwise, and always with --guest-script, a Debian kernel
# (linux-image-<abi>-amd64-unsigned, fetched once with apt-get download into DIR) boots under
# qemu-system-x86_64 with an initramfs of busybox-static, the can-dev/vcan/can/can-raw modules, can-utils'
# candump and cansend with their libraries, and the programs; /init creates vcan0 (MTU 72), runs the test
# program (--binary) or /guest.sh (--guest-script, a busybox sh script that may create more interfaces)
# and prints its exit status as the result marker on the serial console, which this script checks.
#   --include PATH     an executable for /bin/<its name>; a dynamic one comes with its ldd libraries
#   --tool NAME        a program from this host's PATH, the same way (candump and cansend always come)
#   --file SRC[:DEST]  a data file, at DEST in the guest (default /data/<its name>)
#   --memory MB, --smp N   guest memory (default 512) and CPUs (default 1)
set -euo pipefail

usage() {
  echo "usage: $0 --binary PATH --cache DIR [--timeout S]" >&2
  echo "       $0 --guest-script FILE --cache DIR [--include PATH]... [--tool NAME]... [--file SRC[:DEST]]..." >&2
  echo "          [--memory MB] [--smp N] [--timeout S]" >&2
  exit 2
}
binary= cache= timeout_s=240 guest_script= memory_mb=512 smp=1
includes=() tools=(candump cansend) files=()
while (($#)); do
  (($# >= 2)) || usage
  case $1 in
    --binary) binary=$2; shift 2 ;;
    --cache) cache=$2; shift 2 ;;
    --timeout) timeout_s=$2; shift 2 ;;
    --guest-script) guest_script=$2; shift 2 ;;
    --include) includes+=("$2"); shift 2 ;;
    --tool) tools+=("$2"); shift 2 ;;
    --file) files+=("$2"); shift 2 ;;
    --memory) memory_mb=$2; shift 2 ;;
    --smp) smp=$2; shift 2 ;;
    *) usage ;;
  esac
done
[[ -n $cache ]] || usage
[[ -n $binary || -n $guest_script ]] || usage
[[ -z $binary || -x $binary ]] || { echo "$0: --binary $binary is not an executable" >&2; exit 2; }
[[ -z $guest_script || -f $guest_script ]] || { echo "$0: --guest-script $guest_script not found" >&2; exit 2; }
for f in "${includes[@]}"; do
  [[ -x $f ]] || { echo "$0: --include $f is not an executable" >&2; exit 2; }
done
here=$(cd "$(dirname "$0")" && pwd)
start_ns=$(date +%s%N)
log() { printf '[socketcan-qemu] %s\n' "$*" >&2; }

if [[ -n $binary && -z $guest_script ]] && "$binary" --probe 2>/dev/null; then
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
    [[ -n $f ]] || { log "module $m missing from the kernel package"; exit 1; }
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
# An executable at /bin/<name>; a dynamically linked one brings its libraries (ldd) at their host paths.
install_program() {
  local src=$1 name=$2 lib
  cp -L "$src" "$root/bin/$name"
  if ldd "$src" >/dev/null 2>&1; then
    for lib in $(ldd "$src" | grep -o '/[^ ]*'); do
      [[ -e $root$lib ]] && continue
      mkdir -p "$root$(dirname "$lib")"
      cp -L "$lib" "$root$lib"
    done
  fi
}
[[ -z $binary ]] || install_program "$binary" can_socketcan_static
for f in "${includes[@]}"; do install_program "$f" "$(basename "$f")"; done
for t in "${tools[@]}"; do
  # can-utils is optional for the gtest program; everything else named must exist.
  if p=$(command -v "$t"); then
    install_program "$p" "$t"
  elif [[ -n $guest_script ]]; then
    log "missing $t on this host"
    exit 1
  fi
done
for spec in "${files[@]}"; do
  src=${spec%%:*}
  dest=/data/$(basename "$src")
  [[ $spec == *:* ]] && dest=${spec#*:}
  [[ -f $src ]] || { log "--file $src not found"; exit 1; }
  mkdir -p "$root$(dirname "$dest")"
  cp -L "$src" "$root$dest"
done
[[ -z $guest_script ]] || { cp "$guest_script" "$root/guest.sh" && chmod +x "$root/guest.sh"; }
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
timeout "$timeout_s" qemu-system-x86_64 -m "$memory_mb" -smp "$smp" -nographic -no-reboot -no-user-config -nodefaults -serial stdio \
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
