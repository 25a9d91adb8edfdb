#!/usr/bin/env python3
"""Writes the seed corpus of fuzz_fw_can (records: control byte, length byte, payload). Run from this folder."""
import os
import struct

def rec(payload, reply=True, periods=2, other=False, broadcast=False):
    ctl = (1 if reply else 0) | (2 if other else 0) | (4 if broadcast else 0) | (0x40 if periods else 0)
    return bytes([ctl, len(payload)]) + bytes(payload)

def f32(v):
    return struct.pack('<f', v)

def tunnel(text):
    b = text.encode()
    return bytes([0x40, 0x01, len(b)]) + b

poll = bytes([0x42, 0x01, 0x30])
query = bytes.fromhex('140400130d')  # mode, position, velocity, torque (int16); voltage, temp, fault (int8)
seeds = {
    'moteus_command': rec(bytes.fromhex('01000a07206000200150ff140400130d')),
    'position_float': rec(bytes([0x01, 0x00, 0x0a, 0x0c, 0x06, 0x20]) + f32(0.25) + f32(0.0) + f32(0.1) +
                          f32(0.8) + f32(0.5) + f32(1.5) + query, periods=15),
    'current': rec(bytes([0x01, 0x00, 0x09, 0x0e, 0x1c]) + f32(2.0) + f32(0.0) + query, periods=15),
    'voltage_dq': rec(bytes([0x01, 0x00, 0x08, 0x0e, 0x1a]) + f32(0.0) + f32(0.5) + query, periods=15),
    'stop_brake': rec(bytes([0x01, 0x00, 0x00])) + rec(bytes([0x01, 0x00, 0x0f]) + query),
    'limits': rec(bytes([0x01, 0x00, 0x0a, 0x0c, 0x05, 0x25]) + f32(1e6) + f32(-1.0) + f32(0.0) + f32(-2.0) +
                  f32(float('nan'))),
    'errors': rec(bytes([0x0d, 0x01]) + f32(1.0) + bytes([0x1d, 0xff, 0x0f, 0x1d, 0xb0, 0x02])),
    'conf_set': rec(tunnel('conf set servo.pid_dq.kp 0.1\n')) + rec(poll),
    'conf_enumerate': rec(tunnel('conf enumerate\n')) + rec(poll) * 6,
    'conf_write_load': rec(tunnel('conf write\n')) + rec(tunnel('conf load\n')) + rec(poll),
    'conf_limit': rec(tunnel('conf set servo.peak_current_A 35\n')) +
                  rec(bytes([0x01, 0x00, 0x09, 0x0d, 0x1c]) + f32(100.0)),
    'watchdog': rec(bytes([0x01, 0x00, 0x0a, 0x0d, 0x27]) + f32(0.0002)) + rec(query, periods=15) * 3,
    'broadcast_other': rec(bytes([0x01, 0x00, 0x0a]), broadcast=True) + rec(bytes([0x01, 0x00, 0x09]), other=True),
}
os.makedirs('corpus', exist_ok=True)
for name, data in seeds.items():
    with open(os.path.join('corpus', name + '.bin'), 'wb') as f:
        f.write(data)
