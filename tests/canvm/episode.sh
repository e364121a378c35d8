# One episode over SocketCAN: btdmp-controller and btdmp armsim as two processes, the bus logged
# with candump. With FAULT set, the two sit on either side of can_bridge (or a flood, or an
# interface going down). What needs the kernel runs here; the judgement does not: the exit codes
# go to codes.txt and tests/canvm/episode_check.sh judges them and the log on the host after the
# VM has stopped (can-check and replay of the log there take milliseconds, under TCG seconds).
#
# Environment (tests/canvm/canvm.cmake sets it per test):
#   SCENARIO   O1|O2|O3                 MODEL   the model in the guest (default /data/model.json)
#   BUS        fd|classic (default fd)  PACE    sync|free (default sync)
#   CTRL_IF    the controller's interface (default vcan0)
#   ARM_IF     armsim's (default: CTRL_IF; vcan1 when BRIDGE is set)
#   DISTURB    armsim --disturb values, space-separated (e.g. "S1-occupied@1.0")
#   BRIDGE     can_bridge arguments between CTRL_IF and ARM_IF (e.g. "--rule drop:any:0.1")
#   FLOOD      cangen arguments run on ARM_IF during the episode (e.g. "-g 0 -I r -L r")
#   UPDOWN     "N D": take UPDOWN_IF (default CTRL_IF) down after armsim's Nth SYNC (N ms of bus
#              time at 1 kHz, however slowly TCG runs), for D s of wall time
#   LOG_IF     the interface candump logs (default CTRL_IF)
#   ARMSIM_ARGS more armsim arguments (e.g. "--reset-faults": the arm's supervisor sends
#              ResetFault 50 cycles after a reported fault)
#   WATCHDOG_CYCLES the controller's watchdog in periods (btdmp-controller's default, 10)
#   FAULT      set: a fault test (below); EXPECT_SUCCESS 1 (default), 0 or any; EXPECT_EMCY 1
#              (default) or any
# Checks (made by episode_check.sh), clean episode: armsim exits 0 printing "success 1" last;
# the controller exits 0 on SIGTERM; can-check of the log exits 0 and reports 0 E2E errors, 0 invalid frames, 0 missing
# setpoints, and as many setpoints as SYNCs (one setpoint per SYNC); btdmp replay of the log
# reproduces every setpoint frame bit for bit.
# Checks, fault test: no process dies of a signal or errs (armsim 0 or 1, controller 0, bridge
# 0); the controller sent an EMCY frame (0x081, CiA 301) unless EXPECT_EMCY=any; armsim's verdict
# is EXPECT_SUCCESS; no setpoint beyond the controller's speed and acceleration limits
# (can-check's limit_violations, from the log); a stale-input hold reported within 2 periods of
# the watchdog (can-check's stale_hold_cycles); resumption only after a ResetFault is armsim's
# (--reset-faults) and can_node's behaviour, tested on the host (tests/can, tests/armsim).
set -u
MODEL=${MODEL:-/data/model.json}
BUS=${BUS:-fd}
PACE=${PACE:-sync}
CTRL_IF=${CTRL_IF:-vcan0}
if [ -n "${BRIDGE:-}" ]; then ARM_IF=${ARM_IF:-vcan1}; else ARM_IF=${ARM_IF:-$CTRL_IF}; fi
EXPECT_SUCCESS=${EXPECT_SUCCESS:-1}
EXPECT_EMCY=${EXPECT_EMCY:-1}
LOG_IF=${LOG_IF:-$CTRL_IF}
UPDOWN_IF=${UPDOWN_IF:-$CTRL_IF}
. /data/receivers.sh  # receivers, wait_receiver
t0=$(cut -d' ' -f1 /proc/uptime)
elapsed() { awk -v a="$t0" -v b="$(cut -d' ' -f1 /proc/uptime)" 'BEGIN { printf "%.2f", b - a }'; }

# SCHED_BATCH for this shell and so for every process it starts: a woken process then waits for
# the running one to block instead of preempting it. The lockstep is unchanged (armsim sends its
# cycle's frames, then waits for the setpoint), but each of them wakes once per cycle instead of
# once per frame: an O1 episode made 35,000 context switches instead of 95,000 and QEMU took
# 35 % less CPU (docs/performance.md, "CAN tests in the VM"). Under TCG a context switch is dear.
chrt -b -p 0 $$ || echo "episode: SCHED_BATCH refused, going on without it"
# Socket buffers big enough that candump, the bridge and the two ends drop nothing while the
# emulated CPU is busy elsewhere (a dropped frame in the log looks like a protocol error).
echo 16777216 >/proc/sys/net/core/rmem_max
echo 4194304 >/proc/sys/net/core/rmem_default
# The controller's side of the bus is what the log judges: what it sent and what reached it.
before=$(receivers "$LOG_IF")
candump -L "$LOG_IF" >bus.log &
dump=$!
wait_receiver "$LOG_IF" "$before"
bridge=
bridge_rc=
if [ -n "${BRIDGE:-}" ]; then
  before=$(receivers "$ARM_IF")
  # shellcheck disable=SC2086  # BRIDGE is a list of arguments
  can_bridge "$CTRL_IF" "$ARM_IF" $BRIDGE >bridge.txt 2>&1 &
  bridge=$!
  wait_receiver "$ARM_IF" "$before"
fi
before=$(receivers "$CTRL_IF")
# SYNC gaps of 56 and 122 ms were seen under TCG right after Start, and of 1.3 s with two VMs
# and other builds on the 2-core host (the whole guest stalled: the controller's 100 ms
# heartbeat stopped too): a 5 s SYNC timeout keeps a starved emulator from looking like a lost
# bus master. No test injects a lost bus master; the node's SyncLost is tested on the host.
btdmp-controller --can "$CTRL_IF" --model "$MODEL" --bus "$BUS" --pace "$PACE" \
  --sync-timeout-us 5000000 >controller.txt 2>&1 &
ctrl=$!
wait_receiver "$CTRL_IF" "$before"  # the controller listens (its model loaded before its socket)

set -- --can "$ARM_IF" --scenario "$SCENARIO" --model "$MODEL" --bus "$BUS"
for d in ${DISTURB:-}; do set -- "$@" --disturb "$d"; done
# shellcheck disable=SC2086  # a list of arguments
set -- "$@" ${ARMSIM_ARGS:-}
flood=
if [ -n "${FLOOD:-}" ]; then
  # shellcheck disable=SC2086
  cangen "$ARM_IF" $FLOOD >/dev/null 2>&1 &
  flood=$!
fi
if [ -n "${UPDOWN:-}" ]; then
  updown_at=${UPDOWN%% *}
  updown_for=${UPDOWN##* }
  # candump -n exits after N frames of its filter: armsim's SYNCs, seen on its own interface.
  before=$(receivers "$ARM_IF")
  (candump -n "$updown_at" "$ARM_IF,080:7FF" >/dev/null; ip link set "$UPDOWN_IF" down
   sleep "$updown_for"; ip link set "$UPDOWN_IF" up) &
  wait_receiver "$ARM_IF" "$before"
fi
echo "episode: btdmp armsim $* (at $(elapsed) s)"
btdmp armsim "$@" >armsim.txt 2>&1
arm_rc=$?
echo "episode: armsim exited $arm_rc after $(elapsed) s"
tail -n 20 armsim.txt
[ -n "$flood" ] && kill -INT "$flood" 2>/dev/null
sleep 0.1  # the setpoint answering armsim's last SYNC is on the bus
kill -TERM "$ctrl"
wait "$ctrl"
ctrl_rc=$?
tail -n 20 controller.txt
if [ -n "$bridge" ]; then
  kill -TERM "$bridge"
  wait "$bridge"
  bridge_rc=$?
  cat bridge.txt
fi
sleep 0.2  # the controller's last status frame is in the log
kill -INT "$dump"
wait "$dump" 2>/dev/null
echo "episode: $(wc -l <bus.log) frames logged, $(elapsed) s"
printf 'ctrl_rc=%s\narm_rc=%s\nbridge_rc=%s\n' "$ctrl_rc" "$arm_rc" "$bridge_rc" >codes.txt
