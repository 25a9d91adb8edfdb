#!/usr/bin/env python3
"""focrt-fw-sim --pty driven by a client written here from the published protocols, sharing nothing with
focrt's code (no focrt formatter, parser or register table):

- the fdcanusb USB line protocol (mjbots fdcanusb README, "USB CDC Protocol"): `can send ID HEX FLAGS`, each
  command answered by optional lines and a final `OK` / `ERR ...`; frames reported as
  `rcv ID HEX <flag tokens>` with E/e extended id, B/b bit-rate switch, F/f FD, R/r remote;
- the optional line checksum moteus' clients use: ` *XX` appended, XX the CRC-8 (polynomial 0x97, MSB first,
  initial 0) of everything before the '*' including the space; the device requires checksums once a client
  has sent a valid one, marks its own lines with them, and answers a wrong one `ERR checksum`;
- the moteus register protocol (docs/reference.md of mjbots/moteus): subframes write 0x00/0x04/0x08/0x0c,
  read 0x10/0x14/0x18/0x1c, reply 0x20/0x24/0x28/0x2c (int8/int16/int32/float; the low two bits are the
  register count), NOP 0x50; CAN id 0x8000 | source << 8 | destination; reply id source << 8 | destination.

The device is opened as moteus' python client opens a serial port: O_RDWR | O_NOCTTY, raw mode, lines
ending '\\n' written, '\\r' / '\\n' accepted. Usage: fdcanusb_pty_client.py PATH-TO-focrt-fw-sim
"""

import math
import os
import re
import select
import signal
import struct
import subprocess
import sys
import termios
import time
import tty
import unittest

FW_SIM = None
TIMEOUT_S = 3.0  # generous: the machine may be shared


def crc8(data: bytes) -> int:
    """CRC-8, polynomial x^8+x^7+x^4+x^2+x+1 (0x97), initial 0, MSB first, no reflection, no final xor."""
    crc = 0
    for byte in data:
        crc ^= byte
        for _ in range(8):
            crc = ((crc << 1) ^ 0x97) & 0xFF if crc & 0x80 else (crc << 1) & 0xFF
    return crc


def add_checksum(line: str) -> str:
    body = line + " "
    return body + "*%02X" % crc8(body.encode("latin1"))


def split_checksum(line: str):
    """(content, had_checksum, valid): a ' *XX' suffix is checked over everything before the '*'."""
    m = re.fullmatch(r"(.*)\*([0-9A-Fa-f]{2})", line)
    if not m:
        return line, False, False
    return m.group(1).rstrip(" "), True, crc8(m.group(1).encode("latin1")) == int(m.group(2), 16)


FD_LENGTHS = [0, 1, 2, 3, 4, 5, 6, 7, 8, 12, 16, 20, 24, 32, 48, 64]


def padded_hex(data: bytes) -> str:
    """Hex of data padded with 0x50 up to the next CAN-FD length, as moteus' clients send it."""
    size = next(n for n in FD_LENGTHS if n >= len(data))
    return (data + b"\x50" * (size - len(data))).hex().upper()


# --- the moteus register protocol, from its reference documentation ---

MODE, POSITION, VELOCITY, TORQUE = 0x000, 0x001, 0x002, 0x003
VOLTAGE, TEMPERATURE, FAULT = 0x00D, 0x00E, 0x00F
CMD_POSITION, CMD_VELOCITY, WATCHDOG_TIMEOUT = 0x020, 0x021, 0x027
INT8, INT16, INT32, FLOAT = 0, 1, 2, 3
SIZES = {INT8: 1, INT16: 2, INT32: 4, FLOAT: 4}
FORMATS = {INT8: "<b", INT16: "<h", INT32: "<i", FLOAT: "<f"}
# Physical value of one count of an integer register (moteus reference: position/velocity/torque per type).
SCALE = {
    POSITION: {INT8: 0.01, INT16: 0.0001, INT32: 0.00001},
    VELOCITY: {INT8: 0.1, INT16: 0.00025, INT32: 0.00001},
    TORQUE: {INT8: 0.5, INT16: 0.01, INT32: 0.001},
    VOLTAGE: {INT8: 0.5, INT16: 0.1, INT32: 0.001},
    TEMPERATURE: {INT8: 1.0, INT16: 0.1, INT32: 0.001},
}


def write(kind, reg, values):
    assert 1 <= len(values) <= 3
    out = bytes([0x00 | (kind << 2) | len(values), reg])
    for v in values:
        out += struct.pack(FORMATS[kind], v)
    return out


def read(kind, reg, count):
    assert 1 <= count <= 3
    return bytes([0x10 | (kind << 2) | count, reg])


QUERY = read(INT8, MODE, 1) + read(FLOAT, POSITION, 3) + read(INT8, VOLTAGE, 3)


def varuint(data, i):
    value, shift = 0, 0
    while True:
        b = data[i]
        i += 1
        value |= (b & 0x7F) << shift
        shift += 7
        if not b & 0x80:
            return value, i


def parse_registers(data: bytes):
    """{register: physical value} of a reply frame's 0x2X subframes (NOP padding skipped)."""
    regs, i = {}, 0
    while i < len(data):
        t = data[i]
        i += 1
        if t == 0x50:
            continue
        if not 0x20 <= t <= 0x2F:
            raise AssertionError("unexpected subframe 0x%02x in reply %s" % (t, data.hex()))
        kind, count = (t >> 2) & 3, t & 3
        if count == 0:
            count, i = varuint(data, i)
        reg, i = varuint(data, i)
        for k in range(count):
            (raw,) = struct.unpack_from(FORMATS[kind], data, i)
            i += SIZES[kind]
            r = reg + k
            regs[r] = raw if kind == FLOAT or r not in SCALE else raw * SCALE[r][kind]
    return regs


class Frame:
    def __init__(self, line):
        # As moteus' _parse_frame: fields split on spaces, id and data hex, flags after.
        fields = line.split(" ")
        assert fields[0] == "rcv", line
        self.arbitration_id = int(fields[1], 16)
        self.data = bytes.fromhex(fields[2])
        self.flags = fields[3:]
        self.is_extended_id = "E" in self.flags
        self.bitrate_switch = "B" in self.flags
        self.is_fd = "F" in self.flags


# --- the two processes ---


class Sim:
    """focrt-fw-sim --pty; its pseudo-terminal path is read from the line it prints."""

    def __init__(self, *args):
        self.proc = subprocess.Popen(
            [FW_SIM, "--pty", *args],
            stdin=subprocess.DEVNULL,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.PIPE,
        )
        first = self.proc.stderr.readline().decode()
        m = re.search(r"fdcanusb on (/dev/\S+)", first)
        if not m:
            self.proc.kill()
            raise AssertionError("no pty path in %r" % first)
        self.path = m.group(1)
        self.start = time.monotonic()

    def stop(self):
        """SIGTERM, then (exit status, wall seconds, the rest of stderr)."""
        self.proc.send_signal(signal.SIGTERM)
        err = self.proc.stderr.read().decode()
        self.proc.stderr.close()
        rc = self.proc.wait(timeout=10)
        return rc, time.monotonic() - self.start, err


class Client:
    def __init__(self, path, checksums=False):
        self.fd = os.open(path, os.O_RDWR | os.O_NOCTTY | os.O_NONBLOCK)
        tty.setraw(self.fd)
        attrs = termios.tcgetattr(self.fd)
        attrs[3] &= ~termios.ECHO
        termios.tcsetattr(self.fd, termios.TCSANOW, attrs)
        self.checksums = checksums
        self.buffer = b""

    def close(self):
        os.close(self.fd)

    def write_line(self, text, checksum=None):
        use = self.checksums if checksum is None else checksum
        line = add_checksum(text) if use else text
        os.write(self.fd, (line + "\n").encode("latin1"))

    def read_line(self, timeout=TIMEOUT_S):
        """The next non-empty line as sent (checksum included), or None at the timeout."""
        deadline = time.monotonic() + timeout
        while True:
            m = re.search(rb"[\r\n]", self.buffer)
            while m and m.start() == 0:
                self.buffer = self.buffer[1:]
                m = re.search(rb"[\r\n]", self.buffer)
            if m:
                line, self.buffer = self.buffer[: m.start()], self.buffer[m.start() + 1 :]
                return line.decode("latin1")
            left = deadline - time.monotonic()
            if left <= 0:
                return None
            r, _, _ = select.select([self.fd], [], [], left)
            if r:
                try:
                    self.buffer += os.read(self.fd, 4096)
                except BlockingIOError:
                    pass

    def command(self, text, checksum=None, expect_rcv=0):
        """Writes one line; returns (final OK/ERR line, response lines, rcv frames), all checksums checked
        when checksum mode is on for this client."""
        self.write_line(text, checksum)
        responses, frames, final = [], [], None
        deadline = time.monotonic() + TIMEOUT_S
        while final is None or len(frames) < expect_rcv:
            raw = self.read_line(max(0.0, deadline - time.monotonic()))
            if raw is None:
                raise AssertionError("no answer to %r (got %r %r %r)" % (text, final, responses, frames))
            content, had, valid = split_checksum(raw)
            if had and not valid:
                raise AssertionError("bad checksum on %r" % raw)
            if self.checksums and not had:
                raise AssertionError("checksums are on but %r has none" % raw)
            if content.startswith("rcv"):
                frames.append(Frame(content))
            elif content == "OK" or content.startswith("ERR"):
                final = content
                if "checksum" in content:
                    self.checksums = True  # as moteus' client does
                if content.startswith("ERR"):
                    break
            else:
                responses.append(content)
        return final, responses, frames

    def transaction(self, dest, payload, flags="BF"):
        """One moteus request with the reply bit; returns the reply frame."""
        final, _, frames = self.command(
            "can send %04x %s %s" % (0x8000 | dest, padded_hex(payload), flags), expect_rcv=1
        )
        if final != "OK":
            raise AssertionError("%r for a valid frame" % final)
        return frames[0]


class FdcanusbPty(unittest.TestCase):
    def test_crc8_known_answer(self):
        # Published in moteus' C++ client tests (lib/cpp/mjbots/moteus/test/moteus_test.cc).
        self.assertEqual(crc8(b"can send 0001 20 "), 0xAE)
        self.assertEqual(add_checksum("can send 0001 20"), "can send 0001 20 *AE")

    def test_moteus_session_stop_query_position(self):
        self.moteus_session(checksums=False)

    def test_moteus_session_with_checksums_from_the_first_line(self):
        # moteus' python client on a serial port that is not a USB fdcanusb (a pty) checksums every line.
        self.moteus_session(checksums=True)

    def moteus_session(self, checksums):
        sim = Sim()
        c = Client(sim.path, checksums=checksums)
        try:
            # Stop, with the default query: mode, position/velocity/torque (float), voltage/temperature/fault.
            f = c.transaction(1, write(INT8, MODE, [0]) + QUERY)
            self.assertEqual(f.arbitration_id, 0x0100)  # from servo 1 to host 0
            # As moteus firmware answers: 0x100 fits 11 bits, so a standard id ('e'); FD and BRS as asked.
            self.assertTrue(not f.is_extended_id and f.bitrate_switch and f.is_fd, f.flags)
            self.assertIn("r", f.flags)
            r = parse_registers(f.data)
            self.assertEqual(r[MODE], 0)
            self.assertEqual(r[FAULT], 0)
            self.assertAlmostEqual(r[VOLTAGE], 24.0, delta=1.0)  # the simulator's default bus
            self.assertTrue(0.0 <= r[TEMPERATURE] <= 60.0, r)
            start = r[POSITION]
            self.assertLess(abs(start), 0.01)

            # Position 0.1 rev, velocity 0, commanded every 20 ms for 0.6 s as a client loop does (watchdog
            # off, NaN, so a stall of this shared machine cannot time the command out); flags given the C++
            # client's way (separate tokens).
            cmd = (
                write(INT8, MODE, [10])
                + write(FLOAT, CMD_POSITION, [0.1, 0.0])
                + write(FLOAT, WATCHDOG_TIMEOUT, [math.nan])
                + QUERY
            )
            t0 = time.monotonic()
            while time.monotonic() - t0 < 0.6:
                f = c.transaction(1, cmd, flags="B F")
                time.sleep(0.02)
            r = parse_registers(f.data)
            self.assertEqual(r[MODE], 10)
            self.assertEqual(r[FAULT], 0)
            self.assertAlmostEqual(r[POSITION], 0.1, delta=0.01)  # reached and holding
            self.assertLess(abs(r[VELOCITY]), 0.05)  # settled
            self.assertLess(abs(r[TORQUE]), 0.02)  # no load: the spring needs (almost) no torque at the target

            # The same state read as int16 registers (scaled 0.0001 rev, 0.00025 rev/s, 0.01 N·m).
            f = c.transaction(1, read(INT16, POSITION, 3) + read(INT8, MODE, 1))
            r16 = parse_registers(f.data)
            self.assertAlmostEqual(r16[POSITION], r[POSITION], delta=0.002)
            self.assertLess(abs(r16[TORQUE]), 0.1)

            # Stop again, without the reply bit (a write-only frame: OK, no reply); a later query shows mode 0.
            final, _, frames = c.command("can send 0001 %s BF" % padded_hex(write(INT8, MODE, [0])))
            self.assertEqual((final, frames), ("OK", []))
            time.sleep(0.05)
            r = parse_registers(c.transaction(1, QUERY).data)
            self.assertEqual(r[MODE], 0)
        finally:
            c.close()
            rc, wall_s, err = sim.stop()
        self.assertEqual(rc, 0, err)
        m = re.search(
            r"(\d+) lines, (\d+) answered ERR or refused, (\d+) frames, (\d+) not applied, simulated ([0-9.e+-]+) s",
            err)
        self.assertIsNotNone(m, err)
        self.assertEqual(int(m.group(2)), 0, err)
        self.assertEqual(int(m.group(4)), 0, err)  # every frame of the session was well formed
        # Simulated time followed wall time (not one step per line).
        self.assertGreater(float(m.group(5)), 0.6)
        self.assertLess(float(m.group(5)), wall_s + 0.1)

    def test_checksums_switch_on_with_a_valid_one(self):
        sim = Sim()
        c = Client(sim.path)
        try:
            stop = "can send 8001 %s BF" % padded_hex(write(INT8, MODE, [0]) + QUERY)
            final, _, frames = c.command(stop, expect_rcv=1)  # no checksums yet: none expected back
            self.assertEqual(final, "OK")
            c.checksums = True
            c.write_line(stop)  # with a valid checksum: from now on every line carries one
            lines = [c.read_line(), c.read_line()]
            for raw in lines:
                content, had, valid = split_checksum(raw)
                self.assertTrue(had and valid, raw)
            self.assertEqual(split_checksum(lines[0])[0], "OK")
            self.assertTrue(split_checksum(lines[1])[0].startswith("rcv 0100 "), lines[1])
            self.assertEqual(parse_registers(Frame(split_checksum(lines[1])[0]).data)[MODE], 0)
            # A line without one is now refused, and the refusal is checksummed.
            final, _, _ = c.command(stop, checksum=False)
            self.assertEqual(final, "ERR checksum")
            # A wrong checksum is refused.
            body = add_checksum(stop)
            wrong = body[:-2] + "%02X" % (int(body[-2:], 16) ^ 0x01)
            os.write(c.fd, (wrong + "\n").encode())
            content, had, valid = split_checksum(c.read_line())
            self.assertEqual((content, had, valid), ("ERR checksum", True, True))
            # The session goes on.
            self.assertEqual(c.command(stop, expect_rcv=1)[0], "OK")
        finally:
            c.close()
            rc, _, err = sim.stop()
        self.assertEqual(rc, 0, err)
        self.assertIn(" 2 answered ERR", err)

    def test_wrong_checksum_first_is_refused_and_does_not_switch_checksums_on(self):
        sim = Sim()
        c = Client(sim.path)
        try:
            line = "can send 8001 %s BF" % padded_hex(QUERY)
            body = add_checksum(line)
            os.write(c.fd, (body[:-2] + "%02X\n" % (int(body[-2:], 16) ^ 0x80)).encode())
            self.assertEqual(c.read_line(), "ERR checksum")  # checksums not on: none on the answer
            c.write_line(line, checksum=False)  # a plain line is still served, answered without checksums
            self.assertEqual(c.read_line(), "OK")
            answer = c.read_line()
            self.assertTrue(answer.startswith("rcv 0100 ") and answer.endswith(" e B F r"), answer)
        finally:
            c.close()
            sim.stop()

    def test_malformed_lines_are_answered_err_counted_and_do_not_end_the_session(self):
        sim = Sim()
        c = Client(sim.path)
        good = "can send 8001 %s BF" % padded_hex(QUERY)
        bad = [
            ("can send 8001 11zz BF", "ERR invalid data"),  # not hex
            ("can send 8001 110 BF", "ERR data invalid length"),  # odd number of digits
            ("can send 8001 %s BF" % ("00" * 65), "ERR data invalid length"),  # more than 64 bytes
            ("can send 8001 1100 BX", "ERR unknown flag"),
            ("can send 8001 1100 R", None),  # a remote frame: refused (no remote frames in the protocol)
            ("can send 8001 1100 e", "ERR bad id"),  # a 16-bit id as a standard (11-bit) id
            ("can std 8001 1100", "ERR bad id"),
            ("can send 2000000a 1100", "ERR bad id"),  # beyond 29 bits
            ("can send 8001", "ERR insufficient options"),
            ("can send 8001 %s f" % ("00" * 12), "ERR data invalid length"),  # classic frame of 12 bytes
            ("hello", "ERR unknown command"),
            ("can fly", None),
            ("conf get no.such.key", None),
        ]
        try:
            for line, expected in bad:
                final, _, frames = c.command(line)
                self.assertTrue(final.startswith("ERR"), (line, final))
                if expected:
                    self.assertEqual(final, expected, line)
                self.assertEqual(frames, [], line)
                # Still served after each.
                f = c.transaction(1, QUERY)
                self.assertEqual(f.arbitration_id, 0x100)
            # Flag letters in any combination and spacing, padding accepted.
            for flags in ["BF", "B F", "FB", "bF", "B  F r", "E B F", ""]:
                final, _, frames = c.command(good[: -len(" BF")] + (" " + flags if flags else ""), expect_rcv=1)
                self.assertEqual(final, "OK", flags)
                self.assertEqual(frames[0].is_fd, True)
                self.assertEqual(frames[0].bitrate_switch, "b" not in flags, flags)
            final, _, frames = c.command("can ext 8001 %s BF" % padded_hex(QUERY), expect_rcv=1)
            self.assertEqual(final, "OK")
            # A frame the adapter accepts but whose register payload is malformed (a write subframe cut
            # short): the controller ignores it as on the wire, and the session counts it.
            final, _, frames = c.command("can send 8001 01 BF")
            self.assertEqual((final, frames), ("OK", []))
        finally:
            c.close()
            rc, _, err = sim.stop()
        self.assertEqual(rc, 0, err)
        m = re.search(r"(\d+) answered ERR or refused", err)
        self.assertIsNotNone(m, err)
        self.assertEqual(int(m.group(1)), len(bad), err)
        self.assertIn("data: odd number of hex digits", err)  # the operator's log names the field
        self.assertIn("frame not applied: truncated_varuint at byte 1", err)
        self.assertIn(" 1 not applied,", err)

    def test_adapter_commands(self):
        sim = Sim()
        c = Client(sim.path)
        try:
            self.assertEqual(c.command("can on")[0], "ERR already in BusOn")  # autostart: on at power-up
            final, lines, _ = c.command("can status")
            self.assertEqual(final, "OK")
            self.assertEqual(len(lines), 1)
            final, lines, _ = c.command("conf get can.bitrate")
            self.assertEqual((final, lines), ("OK", ["1000000"]))
            self.assertEqual(c.command("conf set can.fd_bitrate 2000000")[0], "OK")
            self.assertEqual(c.command("conf get can.fd_bitrate")[1], ["2000000"])
            final, lines, _ = c.command("conf enumerate")
            self.assertEqual(final, "OK")
            self.assertIn("can.fd_bitrate 2000000", lines)
            self.assertEqual(c.command("conf default")[0], "OK")
            self.assertEqual(c.command("conf get can.fd_bitrate")[1], ["5000000"])
            self.assertEqual(c.command("can off")[0], "OK")
            self.assertEqual(c.command("can send 8001 %s BF" % padded_hex(QUERY))[0], "ERR not in BusOn state")
            self.assertEqual(c.command("can on")[0], "OK")
            self.assertEqual(c.transaction(1, QUERY).arbitration_id, 0x100)
        finally:
            c.close()
        # The client closed; a second one opens the same device and is served.
        c = Client(sim.path)
        try:
            self.assertEqual(parse_registers(c.transaction(1, QUERY).data)[FAULT], 0)
        finally:
            c.close()
            rc, _, err = sim.stop()
        self.assertEqual(rc, 0, err)

    def test_a_terminal_on_stdin_is_served_in_real_time_until_ctrl_d(self):
        master, slave = os.openpty()
        attrs = termios.tcgetattr(slave)
        attrs[3] &= ~termios.ECHO  # a canonical terminal (Ctrl-D is end of file) that does not echo
        termios.tcsetattr(slave, termios.TCSANOW, attrs)
        proc = subprocess.Popen([FW_SIM], stdin=slave, stdout=slave, stderr=subprocess.PIPE)
        os.close(slave)
        c = Client.__new__(Client)
        c.fd, c.checksums, c.buffer = master, False, b""
        try:
            self.assertEqual(c.command("can send 8001 11zz BF")[0], "ERR invalid data")
            self.assertEqual(c.command("wait 1")[0], "ERR unknown command")  # real time: no waits
            f = c.transaction(1, write(INT8, MODE, [0]) + QUERY)
            self.assertEqual(parse_registers(f.data)[MODE], 0)
            self.assertAlmostEqual(parse_registers(f.data)[VOLTAGE], 24.0, delta=1.0)
            os.write(master, b"\x04")  # Ctrl-D
            rc = proc.wait(timeout=10)
            err = proc.stderr.read().decode()
        finally:
            proc.stderr.close()
            if proc.poll() is None:
                proc.kill()
                proc.wait()
            os.close(master)
        self.assertEqual(rc, 0, err)
        self.assertIn("3 lines, 2 answered ERR or refused, 1 frames", err)

    def test_duration_ends_the_session(self):
        sim = Sim("--duration", "0.5")
        rc = sim.proc.wait(timeout=10)
        err = sim.proc.stderr.read().decode()
        sim.proc.stderr.close()
        self.assertEqual(rc, 0, err)
        self.assertIn("0 lines", err)


if __name__ == "__main__":
    FW_SIM = sys.argv.pop(1)
    unittest.main(verbosity=2)
