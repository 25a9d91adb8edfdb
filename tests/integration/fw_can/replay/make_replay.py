#!/usr/bin/env python3
"""Writes session.log (a candump log for the focrt-fw-sim replay test) and console.fdcanusb. Run here."""
T0 = 1700000000_000000  # microseconds
MOTEUS_EXAMPLE = '01000a07206000200150ff140400130d'  # moteus can.md: position mode + two queries
QUERY = '140400130d'
STOP_AND_QUERY = '010000' + QUERY
lines = []
def line(t_us, can_id, payload):
    lines.append('(%d.%06d) can0 %08X##1%s' % ((T0 + t_us) // 1000000, (T0 + t_us) % 1000000, can_id, payload.upper()))
line(0, 0x8001, QUERY)
for k in range(50):  # the documented command every 10 ms for 0.5 s; every 10th without the reply bit
    line(10000 + 10000 * k, 0x0001 if k % 10 == 5 else 0x8001, MOTEUS_EXAMPLE)
line(520000, 0x8001, STOP_AND_QUERY)
line(530000, 0x8001, QUERY)
with open('session.log', 'w') as f:
    f.write('\n'.join(lines) + '\n')

def tunnel(text):
    b = text.encode()
    return '4001%02x' % len(b) + b.hex()
with open('console.fdcanusb', 'w') as f:
    f.write('# conf get over the diagnostic tunnel, then polls for the answer\n')
    f.write('can send 8001 %s\n' % tunnel('conf get servo.pid_position.kp\n'))
    f.write('can send 8001 420130\n')
    f.write('wait 0.01\n')
    f.write('can send 8001 %s\n' % QUERY)
