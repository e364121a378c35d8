#!/usr/bin/env python3
"""Compares the commanded trajectories of two candump -l logs of the same episode (e.g. the
firmware in QEMU against btdmp armsim --loopback, the host build): the k-th SetpointFd frame of
each, decoded as targets/can/btdmp.dbc lays it out (position 1 um, quaternion 1/32767).
  compare-setpoints.py LOG_A LOG_B [--max-position M] [--max-angle RAD]
Prints the setpoint counts, the largest position difference (m) and the largest rotation angle
between the two commands (rad); exits 1 when the counts differ by more than one or a bound is exceeded. The
wire quantises: 0.5 um per axis and about 3e-5 rad are the smallest differences it can show."""
import argparse
import math
import sys


def signed(raw, bits):
    return raw - (1 << bits) if raw >> (bits - 1) else raw


def setpoints(path, can_id="1C1"):
    out = []
    for line in open(path):
        parts = line.split()
        if len(parts) < 3 or not parts[2].startswith(can_id + "##"):
            continue
        data = bytes.fromhex(parts[2].split("##", 1)[1][1:])  # after the FD flags digit
        v = int.from_bytes(data, "little")
        field = lambda start, bits: signed((v >> start) & ((1 << bits) - 1), bits)
        pos = [field(24 + 24 * i, 24) * 1e-6 for i in range(3)]
        quat = [field(96 + 16 * i, 16) / 32767 for i in range(4)]
        out.append((pos, quat))
    return out


def angle(a, b):
    dot = abs(sum(x * y for x, y in zip(a, b)))
    na = math.sqrt(sum(x * x for x in a)) * math.sqrt(sum(x * x for x in b))
    return 2 * math.acos(min(1.0, dot / na))


def main():
    parser = argparse.ArgumentParser(description="compare two logs' commanded trajectories")
    parser.add_argument("log_a")
    parser.add_argument("log_b")
    parser.add_argument("--max-position", type=float, default=math.inf)
    parser.add_argument("--max-angle", type=float, default=math.inf)
    parser.add_argument("--max-count-difference", type=int, default=0)
    args = parser.parse_args()
    a, b = setpoints(args.log_a), setpoints(args.log_b)
    n = min(len(a), len(b))
    dp = max((abs(x - y) for k in range(n) for x, y in zip(a[k][0], b[k][0])), default=0.0)
    da = max((angle(a[k][1], b[k][1]) for k in range(n)), default=0.0)
    print(f"setpoints {len(a)} {len(b)}")
    print(f"max_position_difference_m {dp:.3g}")
    print(f"max_angle_difference_rad {da:.3g}")
    ok = abs(len(a) - len(b)) <= args.max_count_difference and n > 0 and dp <= args.max_position and da <= args.max_angle
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
