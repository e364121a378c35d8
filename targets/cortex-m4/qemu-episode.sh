#!/usr/bin/env bash
# One armsim episode against firmware in QEMU: starts qemu-system-arm (mps2-an386) with UART0 on a
# Unix socket (QEMU the server), runs `btdmp armsim --slcan SOCKET ARGS...` (the client, the
# simulated arm; it judges the trial), stops QEMU, then runs the same trial with the controller
# node in armsim's process (--loopback: the host build) and compares the two commanded
# trajectories (compare-setpoints.py: position within 1e-5 m; orientation within 1e-4 rad, the
# wire's quaternion steps being 3e-5; the same number of setpoints within one status period, 10
# cycles: armsim ends a trial on a status frame, whose phase depends on when the firmware's
# first status reached it, i.e. on wall time). Fails when either trial fails or they differ more.
# Paced by the SYNC frames armsim sends: one control cycle per SYNC, whatever the wall time.
# Both trials run at the mps2 firmware's 500 Hz (kBoardCycleHz, src/board_mps2.cpp): armsim gets
# --period-us 2000 ahead of the caller's arguments.
# Prints the firmware's stack high-water mark after the trial (stack-high-water.py, through
# QEMU's monitor).
#   qemu-episode.sh QEMU FIRMWARE.elf BTDMP [armsim args: --scenario O1 --model m.json ...]
set -euo pipefail
qemu=$1 elf=$2 btdmp=$3
shift 3
set -- --period-us 2000 "$@"
dir=$(mktemp -d)
qemu_pid=""
cleanup() {
  [ -n "$qemu_pid" ] && kill "$qemu_pid" 2>/dev/null && wait "$qemu_pid" 2>/dev/null
  rm -rf "$dir"
}
trap cleanup EXIT
"$qemu" -M mps2-an386 -nographic -monitor unix:"$dir/monitor.sock",server=on,wait=off \
  -chardev socket,id=s0,path="$dir/uart0.sock",server=on,wait=off -serial chardev:s0 \
  -kernel "$elf" >"$dir/qemu.log" 2>&1 &
qemu_pid=$!
for _ in $(seq 100); do  # QEMU creates the socket before the CPU starts
  [ -S "$dir/uart0.sock" ] && break
  sleep 0.1
done
[ -S "$dir/uart0.sock" ] || { cat "$dir/qemu.log" >&2; echo "qemu-episode: no socket" >&2; exit 1; }
set +e
"$btdmp" armsim --slcan "$dir/uart0.sock" --log "$dir/firmware.log" "$@"
status=$?
set -e
# The painted stack after the episode (the node's frame handling and the control cycle).
python3 "$(dirname "$0")/stack-high-water.py" arm-none-eabi-nm "$elf" "$dir/monitor.sock" ||
  echo "qemu-episode: could not read the stack high-water mark" >&2
kill "$qemu_pid" 2>/dev/null || true
wait "$qemu_pid" 2>/dev/null || true
qemu_pid=""
[ "$status" = 0 ] || { echo "qemu-episode: the firmware's trial failed (armsim exit $status)" >&2; exit 1; }
"$btdmp" armsim --loopback --log "$dir/host.log" "$@" >"$dir/host.out" ||
  { cat "$dir/host.out" >&2; echo "qemu-episode: the host trial failed" >&2; exit 1; }
python3 "$(dirname "$0")/compare-setpoints.py" "$dir/firmware.log" "$dir/host.log" \
  --max-position 1e-5 --max-angle 1e-4 --max-count-difference 10
