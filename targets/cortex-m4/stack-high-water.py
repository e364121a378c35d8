#!/usr/bin/env python3
"""The firmware's stack high-water mark, read from a running QEMU: dumps the stack region
(__stack_bottom__ .. __stack_top__, from the ELF's symbols) through the human monitor on a Unix
socket and finds the lowest word that lost the reset handler's paint (0xC5C5C5C5).
  stack-high-water.py NM ELF MONITOR_SOCKET      prints: stack_high_water_bytes N"""
import re
import socket
import subprocess
import sys
import time

PAINT = 0xC5C5C5C5


def symbols(nm, elf):
    out = subprocess.run([nm, elf], check=True, capture_output=True, text=True).stdout
    table = {}
    for line in out.splitlines():
        parts = line.split()
        if len(parts) == 3:
            table[parts[2]] = int(parts[0], 16)
    return table["__stack_bottom__"], table["__stack_top__"]


def monitor(path, command):
    s = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    s.connect(path)
    s.settimeout(10)
    data = b""

    def read_prompt():
        nonlocal data
        while not data.endswith(b"(qemu) "):
            chunk = s.recv(65536)
            if not chunk:
                break
            data += chunk

    read_prompt()
    data = b""
    s.sendall(command.encode() + b"\n")
    time.sleep(0.2)
    read_prompt()
    s.close()
    return data.decode(errors="replace")


def main():
    nm, elf, sock = sys.argv[1:4]
    bottom, top = symbols(nm, elf)
    words = (top - bottom) // 4
    text = monitor(sock, f"xp /{words}wx {bottom:#x}")
    values = []
    for line in text.splitlines():
        m = re.match(r"^\s*([0-9a-f]+):((?:\s+0x[0-9a-f]+)+)\s*$", line)
        if m:
            values += [int(v, 16) for v in m.group(2).split()]
    if len(values) != words:
        sys.exit(f"stack-high-water: read {len(values)} of {words} stack words")
    lowest = next((i for i, v in enumerate(values) if v != PAINT), words)
    print(f"stack_high_water_bytes {(words - lowest) * 4}")


if __name__ == "__main__":
    main()
