#!/usr/bin/env bash
# Host half of stack_socketcan_qemu: writes the test's copy of the shipped deployment and the guest's
# parameters, boots the QEMU vcan kernel with the focrt binaries (run_socketcan_qemu.sh --guest-script) and
# checks the guest's verdict lines on the console.
#   run_stack_socketcan.sh --runner RUN_SOCKETCAN_QEMU --cache DIR --deployment YAML --roudi-config TOML
#                          --include BINARY... [--timeout S]
#
# The test-only changes to config/quadruped_socketcan.yaml and to the simulated controllers, and why each
# is needed. The guest is a TCG (emulated, no KVM) x86 machine on a shared 2-core host: one focrt-fw-sim
# serving three SIL controllers at 40 kHz PWM ran at about half real time there, four of them (twelve
# controllers) at 15 kHz at 0.55 x real time with nothing else running. Simulating behind wall time keeps
# both emulated CPUs busy, and then the stack's replies come late, the transport marks motors stale and
# the supervisor (correctly) faults; so:
#   - focrt-fw-sim --pwm-rate PWM_HZ: the firmware's lowest PWM rate, 2.7 x less work than 40 kHz;
#   - focrt-fw-sim --time-scale TIME_SCALE: the controllers run in slow motion (0.25 simulated seconds per
#     wall second) and keep up with that (0.250 x measured in every run, also with a second guest running),
#     so they idle between frames and answer at once (at 1 x they reached 0.67-1.0 x real time from run to
#     run, and in both runs tried a controller faulted and the supervisor went safe); the stack's
#     clock is the guest's wall clock. Consequences the verdicts allow for: the firmware watchdog
#     (command_timeout_s of simulated time) expires after command_timeout_s / TIME_SCALE wall seconds
#     (0.2 s), and the joints move in the controllers' time (see the tolerance below);
#   - the command path at RATE_HZ instead of 400 Hz (rate_hz of transport, supervisor, impedance): the
#     guest sends, answers and collects 12 exchanges well within its 24 ms reply deadline, and the
#     supervisor's 4 missed replies in a row are 160 ms, longer than the stalls this shared host gives the
#     guest (at 50 Hz, 80 ms, one run in a few faulted on a stale motor while other builds ran); the check
#     asserts it (the supervisor stays running: no stale-motor fault in the window);
#   - the knees' position_max_rad -0.3 -> 0.3: the simulated controllers boot at 0 rad, which a real knee
#     never reads in this zero convention (the supervisor would fault on the position limit at once);
#   - telemetry off: no DDS participant in the guest (the DDS path has its own tests), so the guest's two
#     CPUs go to the command path and the simulated controllers;
#   - each joint target gets a sine (amplitude AMPLITUDE_RAD, period PERIOD_S) so tracking means following
#     a moving reference, with the mirrored abduction joints' sign visible, not only holding a pose.
# Everything else is the shipped file: 4 SocketCAN buses, 12 motors, gear 6, the firmware keys pushed and
# read back over the CAN tunnel, SCHED_FIFO (allow_non_rt stays false: the guest runs as root), the
# supervisor's limits and timeouts.
set -euo pipefail

runner= cache= deployment= roudi= timeout_s=300
includes=()
while (($#)); do
  case $1 in
    --runner) runner=$2; shift 2 ;;
    --cache) cache=$2; shift 2 ;;
    --deployment) deployment=$2; shift 2 ;;
    --roudi-config) roudi=$2; shift 2 ;;
    --include) includes+=("$2"); shift 2 ;;
    --timeout) timeout_s=$2; shift 2 ;;
    *) echo "usage: $0 --runner SCRIPT --cache DIR --deployment YAML --roudi-config TOML --include BIN..." >&2; exit 2 ;;
  esac
done
[[ -x $runner && -n $cache && -f $deployment && -f $roudi && ${#includes[@]} -gt 0 ]] ||
  { echo "$0: missing or bad arguments" >&2; exit 2; }
here=$(cd "$(dirname "$0")" && pwd)
log() { printf '[stack-socketcan] %s\n' "$*" >&2; }

RATE_HZ=${FOCRT_STACK_RATE_HZ:-25}
PWM_HZ=${FOCRT_STACK_PWM_HZ-15000}
TIME_SCALE=${FOCRT_STACK_TIME_SCALE:-0.25}
AMPLITUDE_RAD=0.1
PERIOD_S=6.0

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
dep=$work/deployment.yaml
cp "$deployment" "$dep"
# Replaces every line matching the regex `from` (which must match exactly `count` lines) by `to`: a shipped
# file that changed under the test fails here instead of being tested in another shape.
edit() {
  local from=$1 to=$2 count=$3 n
  n=$(grep -c -E -- "$from" "$dep" || true)
  if [[ $n != "$count" ]]; then
    log "test deployment: expected $count line(s) matching '$from' in $deployment, found $n"
    exit 1
  fi
  sed -i -E "s|$from|$to|" "$dep"
}
edit '^    rate_hz: 400\.0$' "    rate_hz: $RATE_HZ" 3
edit '^  enabled: true$' '  enabled: false' 1
edit '^    position_max_rad: -0\.3$' '    position_max_rad: 0.3' 4
edit '^(        position_rad: .*)$' "\\1\\n        amplitude_rad: $AMPLITUDE_RAD\\n        period_s: $PERIOD_S" 12
grep -q '^allow_non_rt: false$' "$dep" || { log "expected allow_non_rt: false in $deployment"; exit 1; }
watchdog_s=$(sed -n -E 's/^  command_timeout_s: ([0-9.]+)$/\1/p' "$dep")
[[ -n $watchdog_s ]] || { log "no supervisor.command_timeout_s in $deployment"; exit 1; }

# Tracking tolerance, from the reference's speed, the command path's delay and the gains (not from a
# run's output). With v_max = AMPLITUDE_RAD * 2 pi / PERIOD_S = 0.105 rad/s:
#   - a MotorStates sample answers the command computed from the previous sample: the reference has moved
#     on by up to v_max / RATE_HZ = 4.2 mrad;
#   - in the controllers' slow-motion time the reference moves 1 / TIME_SCALE = 4 x faster (0.42 rad/s)
#     while the velocity feed-forward they get is in wall-clock units (0.105 rad/s), so the position loop
#     follows with kp e = kd (v_sim - v_ff): e = (1.0 / 40) * 0.31 = 7.9 mrad (controller.joint gains;
#     the inertia term is under 0.1 mrad);
#   - the int16 wire resolution is 0.0001 rev at the motor = 0.1 mrad at the joint.
# About 12 mrad in all; 0.05 rad (2.9 deg) leaves room for 0.35 s more command delay (a guest stall: the
# reference moves on, the controllers hold the last command). A dead command path, a joint left at its
# start position, or commands and states converted with different signs or gears is off by 0.1 rad or
# more.
TOLERANCE_RAD=${FOCRT_STACK_TOLERANCE_RAD:-0.05}
# Controls (not the test): FOCRT_STACK_TOLERANCE_RAD=0.005 must fail the tracking verdict, and
# FOCRT_STACK_KILL_SIGNAL=TERM (the transport then stops every motor itself: mode 0) the watchdog verdict.
KILL_SIGNAL=${FOCRT_STACK_KILL_SIGNAL:-KILL}
cat >"$work/test.env" <<EOF
# SETTLE_S: the start-up slew to the stance at the firmware's trajectory limits (3 rev/s, 30 rev/s^2 at the
# motor: 1.4 rad at the knee = 8.4 rad at the motor) takes 0.55 s simulated = 2.2 s wall.
# MARGIN_S: after the firmware watchdog's 0.2 s wall (above), for the guest's scheduling of the kill,
# sleep and cansend; the verdict is the mode each controller reports, not how fast.
SETTLE_S=4
WINDOW_S=6
TOLERANCE_RAD=$TOLERANCE_RAD
MIN_RATE_HZ=$(awk -v r="$RATE_HZ" 'BEGIN { print r * 0.5 }')
WATCHDOG_S=$(awk -v w="$watchdog_s" -v k="$TIME_SCALE" 'BEGIN { print w / k }')
MARGIN_S=2
KILL_SIGNAL=$KILL_SIGNAL
FW_SIM_ARGS="${PWM_HZ:+--pwm-rate $PWM_HZ} --time-scale $TIME_SCALE"
TIME_SCALE=$TIME_SCALE
EOF
log "test deployment: rate ${RATE_HZ} Hz, telemetry off, targets +- ${AMPLITUDE_RAD} rad / ${PERIOD_S} s; fw-sim PWM ${PWM_HZ} Hz at ${TIME_SCALE} x real time; tolerance ${TOLERANCE_RAD} rad; firmware watchdog ${watchdog_s} s simulated"

args=(--guest-script "$here/guest.sh" --cache "$cache" --memory 1536 --smp 2 --timeout "$timeout_s"
  --tool iox-roudi --file "$dep:/data/deployment.yaml" --file "$roudi:/data/roudi.toml"
  --file "$work/test.env:/data/test.env")
for b in "${includes[@]}"; do args+=(--include "$b"); done
rc=0
"$runner" "${args[@]}" >"$work/console.txt" || rc=$?
cat "$work/console.txt"
track=$(grep -a '^FOCRT-STACK-TRACK ' "$work/console.txt" | tail -1 || true)
watchdog=$(grep -a '^FOCRT-STACK-WATCHDOG ' "$work/console.txt" | tail -1 || true)
log "tracking: ${track:-no verdict}"
log "watchdog: ${watchdog:-no verdict}"
[[ $rc == 0 && $track == "FOCRT-STACK-TRACK ok" && $watchdog == "FOCRT-STACK-WATCHDOG ok"* ]]
