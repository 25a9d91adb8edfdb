#!/bin/busybox sh
# Guest script of fw_sim_socketcan_qemu (run by /init inside the QEMU kernel, vcan0 up with MTU 72):
# focrt-fw-sim serves controllers 1 and 2 on vcan0, and only can-utils drive it. Every request below is
# written by hand from the moteus register protocol (moteus docs/protocol/can.md):
#   CAN ID: bit 15 = reply requested, bits 8-14 source, bits 0-7 destination; 0x8001 = "0 to 1, reply";
#     above 0x7ff, so an extended (29-bit) frame: cansend's 8-digit id. The reply comes from
#     (own id << 8) | source = 0x100 for id 1, 0x200 for id 2.
#   subframes: 0x01 = write 1 x int8, 0x05 = write 1 x int16, 0x11 = read 1 x int8, 0x15 = read 1 x int16
#     (type | count in the 2 low bits), then the start register; 0x21/0x25 = the replies; 0x50 = NOP.
#   registers: 0x000 mode (0 stopped, 10 position), 0x001 position (int16: 0.0001 rev), 0x00d voltage
#     (int16: 0.1 V), 0x020 command position, 0x027 watchdog timeout (int16: 0.001 s).
# Exit status 0 when every check holds.
VBUS_DV=225 # --vbus 22.5, in the int16 voltage unit (0.1 V)
fail=0
check() { # check DESCRIPTION CONDITION...
  what=$1
  shift
  if "$@"; then echo "PASS $what"; else echo "FAIL $what"; fail=1; fi
}

# Reply decoder for candump -L lines ("(time) vcan0 ID##<flags><hex>"): prints "ID REG RAW" for every
# register in the reply subframes 0x20-0x2f (int8/int16/int32 signed raw values; float as its bits in hex).
decode() {
  awk '
    function hv(c) { return index("0123456789abcdef", tolower(c)) - 1 }
    function byte(i) { return hv(substr(d, 2 * i + 1, 1)) * 16 + hv(substr(d, 2 * i + 2, 1)) }
    function varuint(   v, m, b) { v = 0; m = 1; do { b = byte(p++); v += (b % 128) * m; m *= 128 } while (b >= 128); return v }
    {
      split($3, f, "##"); id = f[1]; d = substr(f[2], 2); n = length(d) / 2; p = 0
      while (p < n) {
        t = varuint()
        if (t == 80) continue                      # 0x50 NOP
        if (t < 32 || t >= 48) { print id, "other", t; exit }
        size = int((t % 16) / 4); count = t % 4
        if (count == 0) count = varuint()
        reg = varuint()
        bytes = size == 0 ? 1 : (size == 1 ? 2 : 4)
        for (k = 0; k < count; k++) {
          v = 0; m = 1
          for (j = 0; j < bytes; j++) { v += byte(p++) * m; m *= 256 }
          if (size == 3) { printf "%s %d %08x\n", id, reg + k, v; continue }
          if (v >= m / 2) v -= m
          printf "%s %d %d\n", id, reg + k, v
        }
      }
    }'
}

# catch ID_HEX DATA_HEX REPLY_ID: sends one CAN-FD frame (BRS) and leaves in /tmp/reply the candump -L line
# of the first frame from REPLY_ID (a standard id, e.g. 100: moteus firmware answers from an 11-bit id when
# source << 8 | destination fits), or nothing if none comes within 2 s.
catch() {
  candump -L -n 1 -T 2000 "vcan0,$3:7FF" >/tmp/reply &
  cd_pid=$!
  usleep 300000
  cansend vcan0 "$1##1$2"
  wait $cd_pid
}
# ask ID_HEX DATA_HEX REPLY_ID: catch, then print the decoded reply registers.
ask() {
  catch "$@"
  cat /tmp/reply >>/tmp/all_replies
  decode </tmp/reply
}
# ask_raw ID_HEX DATA_HEX REPLY_ID: catch, then print the reply's payload as lower-case hex.
ask_raw() {
  catch "$@"
  awk '{ split($3, f, "##"); print tolower(substr(f[2], 2)) }' /tmp/reply
}
value() { # value DECODED REG
  echo "$1" | awk -v r="$2" '$2 == r { print $3 }'
}
within() { [ -n "$1" ] && [ "$1" -ge "$2" ] && [ "$1" -le "$3" ]; }

/bin/focrt-fw-sim --can vcan0 --id 1 --id 2 --vbus 22.5 --duration 120 2>/tmp/fw_sim.err &
sim=$!
for i in 1 2 3 4 5 6 7 8 9 10; do
  grep -q serving /tmp/fw_sim.err && break
  usleep 500000
done
cat /tmp/fw_sim.err

# 1. stop + query to each controller: 01 00 00 (mode := 0), 11 00 (read mode), 15 01 (read position),
# 15 0d (read voltage), NOP padding to the CAN-FD length 12.
STOP_QUERY=01000011001501150d505050
for id in 1 2; do
  r=$(ask 0000800$id "$STOP_QUERY" ${id}00)
  echo "id $id stop+query reply: $(tr '\n' ' ' </tmp/reply)"
  echo "$r"
  check "id $id answers from 0x${id}00" [ -n "$r" ]
  check "id $id mode 0 (stopped)" within "$(value "$r" 0)" 0 0
  check "id $id position at rest, |p| <= 0.005 rev" within "$(value "$r" 1)" -50 50
  check "id $id voltage 22.5 V +- 0.5 V" within "$(value "$r" 13)" $((VBUS_DV - 5)) $((VBUS_DV + 5))
done

# 2. A frame for an id nobody serves gets no reply.
r=$(ask 00008003 "$STOP_QUERY" 300)
check "id 3 (not served): no reply" [ -z "$r" ]

# 3. Position mode on id 2: target 0.1 rev (int16 1000 = e8 03), watchdog 5 s (5000 = 88 13); then queries
# until the position settles (simulated time may run slower than wall time in this TCG guest).
MOVE=01000a0520e8030527881311001501150d505050 # mode := 10, 0x020 := 1000, 0x027 := 5000, the query, NOPs
QUERY=11001501150d                                 # read mode, position, voltage (6 bytes)
r=$(ask 00008002 "$MOVE" 200)
echo "id 2 position command reply: $(tr '\n' ' ' </tmp/reply)"
# The query in the command frame reports the state before the command took effect (as on moteus): mode 0.
check "id 2 command frame answered with the state before it: mode 0" within "$(value "$r" 0)" 0 0
settled=0
for i in $(seq 1 40); do
  r=$(ask 00008002 "$QUERY" 200)
  p=$(value "$r" 1)
  echo "id 2 query $i: mode $(value "$r" 0) position ${p:-?} (x 0.0001 rev)"
  if within "$p" 970 1030; then settled=1; break; fi
done
check "id 2 reaches 0.1 rev +- 0.003 rev in position mode" [ $settled -eq 1 ]
check "id 2 in mode 10 (position)" within "$(value "$r" 0)" 10 10
check "id 2 voltage 22.5 V +- 0.5 V while holding" within "$(value "$r" 13)" $((VBUS_DV - 5)) $((VBUS_DV + 5))
r=$(ask 00008001 "$QUERY" 100)
check "id 1 unaffected: mode 0, |p| <= 0.005 rev" within "$(value "$r" 0)" 0 0
check "id 1 unaffected: position" within "$(value "$r" 1)" -50 50

# 4. The console over the diagnostic tunnel, read back with the flow-controlled poll (as current moteus
# clients' Stream does). 0x40 = client data: [0x40, channel 1, length 0x1d, "conf get servo.max_current_A\n"]
# to id 1 without the reply bit (id 0x001, a standard frame), so the answer waits in the console. Then
# 0x44 = poll: [0x44, channel 1, packet number of the last 0x43 received (0 before any), max length 48];
# 0x43 = the answer: [0x43, channel 1, packet number, size, bytes].
CONF_GET=40011d636f6e662067657420736572766f2e6d61785f63757272656e745f410a
cansend vcan0 "001##1$CONF_GET"
usleep 300000
r1=$(ask_raw 00008001 44010030 100)
r2=$(ask_raw 00008001 44010030 100)
r3=$(ask_raw 00008001 44010130 100)
echo "0x44 poll, ack 0: $r1"
echo "0x44 poll, ack 0 again: $r2"
echo "0x44 poll, ack 1: $r3"
# x4114_class preset: servo.max_current_A is its continuous current, 31 A: "31\r\n" = 33 31 0d 0a.
check "flow poll: packet 1 carries the answer '31 CR LF'" [ "$r1" = 4301010433310d0a ]
check "flow poll: the same ack again retransmits packet 1 unchanged" [ "$r2" = "$r1" ]
check "flow poll: acknowledging 1 with nothing new gives packet 1 with 0 bytes" [ "$r3" = 43010100 ]

# 4b. A classic CAN request (one '#': not FD) whose reply fits 8 bytes gets a classic reply, from the
# standard id 0x100, as moteus firmware answers: a CAN 2.0 client can read it. 11 00 = read mode (int8).
candump -L -n 1 -T 2000 "vcan0,100:7FF" >/tmp/reply &
cd_pid=$!
usleep 300000
cansend vcan0 "00008001#1100"
wait $cd_pid
classic=$(awk '{ print $3 }' /tmp/reply)
echo "classic query reply: $classic"
check "a classic request gets a classic reply from standard id 0x100: 21 00 00 (mode 0)" [ "$classic" = "100#210000" ]

# 5. Clear errors: an interface that does not exist, and a duplicate id.
/bin/focrt-fw-sim --can nosuch0 --duration 1 2>/tmp/err_iface
rc_iface=$?
cat /tmp/err_iface
check "missing interface: exit status 1" [ $rc_iface -eq 1 ]
check "missing interface: the message names it" grep -q "interface 'nosuch0' not found" /tmp/err_iface
/bin/focrt-fw-sim --can vcan0 --id 1 --id 1 --duration 1 2>/tmp/err_dup
rc_dup=$?
head -1 /tmp/err_dup
check "duplicate id: usage error (exit status 2) naming the id" \
  grep -q -- "--id 1: given twice" /tmp/err_dup
check "duplicate id: exit status 2" [ $rc_dup -eq 2 ]

kill -TERM $sim
wait $sim
echo "focrt-fw-sim exit status $?"
cat /tmp/fw_sim.err
exit $fail
