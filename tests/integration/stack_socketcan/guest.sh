#!/bin/busybox sh
# Guest half of stack_socketcan_qemu (run by the QEMU initramfs' /init as /guest.sh, as root, after the CAN
# modules are loaded): the whole host stack on four vcan interfaces against simulated controllers on the
# same interfaces.
#   1. /dev/shm, lo, can0..can3 (vcan, CAN-FD MTU 72);
#   2. one focrt-fw-sim per interface serving its three controller ids (realtime pace, in the slow motion
#      FW_SIM_ARGS asks for);
#   3. `focrt launch` of the test deployment (/data/deployment.yaml): iox-roudi, focrt-can-transport,
#      focrt-supervisor, focrt-impedance;
#   4. stack_socketcan_check: every joint tracks its target for the window (observer rings);
#   5. SIGKILL of focrt-can-transport; after the firmware watchdog (supervisor.command_timeout_s) plus a
#      margin, every controller is asked its mode with can-utils' cansend (a moteus register read written
#      here from the protocol, nothing of focrt's) and candump: every one must answer 11 (position timeout:
#      its own watchdog stopped it; nothing else can have, the transport that could send a stop frame is
#      gone);
#   6. the controllers' clocks kept their pace (each fw-sim's summary); the logs on the console; exit 0
#      only if steps 4, 5 and 6 passed.
# Parameters come from /data/test.env (written by run_stack_socketcan.sh): WINDOW_S, SETTLE_S, TOLERANCE_RAD,
# MIN_RATE_HZ, WATCHDOG_S (the firmware watchdog in wall seconds), MARGIN_S, FW_SIM_ARGS, TIME_SCALE (the
# --time-scale in FW_SIM_ARGS), KILL_SIGNAL (KILL;
# TERM only as a control, which must fail step 5).
set -u
. /data/test.env
export PATH=/bin
log() { echo "[guest] $*"; }
now_ms() { awk '{ printf "%d", $1 * 1000 }' /proc/uptime; }

mkdir -p /dev/shm /tmp/logs /etc
mount -t tmpfs -o mode=1777 shm /dev/shm
# iceoryx names its shared-memory segments after the user's group (getgrnam/getpwuid).
echo 'root:x:0:0:root:/root:/bin/sh' >/etc/passwd
echo 'root:x:0:' >/etc/group
ip link set lo up
# The initramfs' emulated SJA1000 controllers (classic CAN, kvaser_pci) took the names can0/can1: rename them
# so the deployment's can0..can3 are the CAN-FD vcan interfaces.
for n in $(ls /sys/class/net | grep '^can'); do
  ip link set "$n" down && ip link set "$n" name "sja${n#can}"
done
for i in 0 1 2 3; do
  ip link add dev can$i type vcan && ip link set can$i mtu 72 up || { log "cannot create can$i"; exit 1; }
done
log "$(nproc) CPUs, $(awk '/MemTotal/ { print $2 / 1024 " MiB" }' /proc/meminfo); can0..can3 up (vcan, MTU 72)"

# Simulated controllers: ids 1-3 on can0, 4-6 on can1, 7-9 on can2, 10-12 on can3 (the deployment's wiring).
sims=""
for i in 0 1 2 3; do
  a=$((i * 3 + 1))
  # shellcheck disable=SC2086
  focrt-fw-sim --can can$i --id $a --id $((a + 1)) --id $((a + 2)) $FW_SIM_ARGS \
    >/tmp/logs/fw-sim-can$i.log 2>&1 &
  sims="$sims $!"
  # At nice 19 until RouDi is up: it must come up within the launcher's 5 s on the emulated CPUs.
  renice 19 -p $! >/dev/null
done
sleep 1

focrt launch /data/deployment.yaml --log-dir /tmp/logs --roudi-config /data/roudi.toml --bin-dir /bin \
  >/tmp/logs/launch.stdout 2>/tmp/logs/launch.stderr &
launcher=$!
rc=0
t=0
# RouDi is up once the launcher starts its first process; the controllers then serve the supervisor's
# configuration push (the launcher starts focrt-impedance only after the supervisor reported ready, i.e.
# after the push) at normal priority.
until grep -qs ' started focrt-' /tmp/logs/launch.stderr || ! kill -0 $launcher 2>/dev/null; do sleep 0.2; done
for p in $sims; do renice 0 -p "$p" >/dev/null; done
until grep -qs ' processes started' /tmp/logs/launch.stderr; do
  if ! kill -0 $launcher 2>/dev/null || [ $t -ge 120 ]; then
    log "focrt launch did not start the stack"
    rc=1
    break
  fi
  sleep 1
  t=$((t + 1))
done
[ $rc = 0 ] && log "focrt launch started the stack after ${t} s"
# Where the emulated CPUs go (for the log): a snapshot a few seconds into the run.
(sleep 8 && top -b -n 1 | head -20 >/tmp/logs/top.txt) &

[ $rc = 0 ] && { stack_socketcan_check /data/deployment.yaml --settle "$SETTLE_S" --window "$WINDOW_S" \
  --tolerance "$TOLERANCE_RAD" --min-rate "$MIN_RATE_HZ" --wait 120 || rc=1; }

transport=$(sed -n 's/.*started focrt-can-transport (pid \([0-9]*\)).*/\1/p' /tmp/logs/launch.stderr | head -1)
if [ -z "$transport" ]; then
  log "no focrt-can-transport pid in the launcher's output"
  rc=1
else
  kill -"${KILL_SIGNAL:-KILL}" "$transport"
  killed_ms=$(now_ms)
  log "SIG${KILL_SIGNAL:-KILL} focrt-can-transport (pid $transport); querying every controller's mode after the firmware watchdog (${WATCHDOG_S} s) + ${MARGIN_S} s"
  sleep "$(awk -v w="$WATCHDOG_S" -v m="$MARGIN_S" 'BEGIN { print w + m }')"
  # Raw CAN-FD frames, from the moteus register protocol: arbitration id 0x8000 | destination (bit 15: reply
  # wanted; source 0), data 0x11 0x00 = read one int8 register starting at register 0x000 (mode). The reply
  # comes from id (controller << 8) | 0 with 0x21 0x00 <mode>. `##1`: CAN-FD with bit-rate switch.
  candump -L can0 can1 can2 can3 >/tmp/logs/query.candump 2>&1 &
  dump=$!
  sleep 0.2
  asked_ms=$(now_ms)
  for id in 1 2 3 4 5 6 7 8 9 10 11 12; do
    bus=$(((id - 1) / 3))
    cansend can$bus "$(printf '%08X' $((0x8000 | id)))##11100"
  done
  sleep 1
  kill "$dump"
  wait "$dump" 2>/dev/null
  log "queries sent $((asked_ms - killed_ms)) ms after the kill; frames seen:"
  cat /tmp/logs/query.candump
  # candump -L: "(time) canN 100##<flags><hex data>". The replies come from ids 0x100..0xC00: as moteus
  # firmware sends them, a standard frame while the id fits 11 bits (0x100..0x700, printed with 3 digits),
  # an extended one from 0x800 up (printed with 8).
  modes_ok=1
  for id in 1 2 3 4 5 6 7 8 9 10 11 12; do
    bus=$(((id - 1) / 3))
    if [ $((id << 8)) -lt 2048 ]; then reply_id=$(printf '%03X' $((id << 8))); else reply_id=$(printf '%08X' $((id << 8))); fi
    data=$(awk -v b="can$bus" -v r="$reply_id" '$2 == b && index($3, r "##") == 1 { print substr($3, length(r) + 4) }' \
      /tmp/logs/query.candump | tail -1)
    case $data in
      2100*) mode=$((0x$(echo "$data" | cut -c5-6))) ;;
      *) mode=none ;;
    esac
    if [ "$mode" = 11 ]; then
      log "id $id on can$bus: mode 11 (position timeout: stopped by its watchdog)"
    else
      log "id $id on can$bus: mode $mode, expected 11"
      modes_ok=0
    fi
  done
  if [ $modes_ok = 1 ]; then
    echo "FOCRT-STACK-WATCHDOG ok: all 12 controllers in mode 11 $((asked_ms - killed_ms)) ms after the kill"
  else
    echo "FOCRT-STACK-WATCHDOG FAILED"
    rc=1
  fi
fi

kill -TERM "$launcher"
wait "$launcher"
log "focrt launch exited with status $?"
for p in $sims; do kill -TERM "$p"; done
for p in $sims; do wait "$p"; done
# The premise of the watchdog wait and of the tolerance: the controllers kept their clock at TIME_SCALE x
# wall time (they did not fall behind). Each summary ends "simulated X s in Y s".
for i in 0 1 2 3; do
  if ! awk -v k="$TIME_SCALE" '/simulated .* s in .* s$/ { sim = $(NF - 4); wall = $(NF - 1) }
        END { printf "[guest] can%s controllers: simulated %.2f s in %.2f s wall (%.3f x)\n", i, sim, wall, sim / wall;
              exit !(wall > 0 && sim >= 0.95 * k * wall) }' i=$i /tmp/logs/fw-sim-can$i.log; then
    log "the controllers on can$i fell behind ${TIME_SCALE} x real time"
    rc=1
  fi
done
for f in top.txt launch.stderr iox-roudi.log focrt-can-transport.log focrt-supervisor.log focrt-impedance.log fw-sim-can0.log \
  fw-sim-can1.log fw-sim-can2.log fw-sim-can3.log; do
  echo "----- $f"
  cat "/tmp/logs/$f" 2>/dev/null
done
echo "FOCRT-STACK-RESULT rc=$rc"
exit $rc
