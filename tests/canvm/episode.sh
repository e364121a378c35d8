# One episode over SocketCAN: btdmp-controller and btdmp armsim as two processes, the bus logged
# with candump, the log judged by btdmp can-check. With FAULT set, the two sit on either side of
# can_bridge (or a flood, or an interface going down) and the fault checks apply instead.
#
# Environment (tests/canvm/canvm.cmake sets it per test):
#   SCENARIO   O1|O2|O3                 MODEL   the model in the guest (default /data/model.json)
#   BUS        fd|classic (default fd)  PACE    sync|free (default sync)
#   CTRL_IF    the controller's interface (default vcan0)
#   ARM_IF     armsim's (default: CTRL_IF; vcan1 when BRIDGE is set)
#   DISTURB    armsim --disturb values, space-separated (e.g. "S1-occupied@1.0")
#   BRIDGE     can_bridge arguments between CTRL_IF and ARM_IF (e.g. "--rule drop:any:0.1")
#   FLOOD      cangen arguments run on ARM_IF during the episode (e.g. "-g 0 -I r -L r")
#   UPDOWN     "T D": take UPDOWN_IF (default CTRL_IF) down at T s after armsim starts, for D s
#   LOG_IF     the interface candump logs (default CTRL_IF)
#   ARMSIM_ARGS more armsim arguments (e.g. "--reset-faults": the arm's supervisor sends
#              ResetFault 50 cycles after a reported fault)
#   WATCHDOG_CYCLES the controller's watchdog in periods (btdmp-controller's default, 10)
#   FAULT      set: a fault test (below); EXPECT_SUCCESS 1 (default), 0 or any; EXPECT_EMCY 1
#              (default) or any
# Checks, clean episode: armsim exits 0 printing "success 1" last; the controller exits 0 on
# SIGTERM; can-check of the log exits 0 and reports 0 E2E errors, 0 invalid frames, 0 missing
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
failures=0
check() {
  if "$@"; then echo "ok: $what"; else echo "FAIL: $what"; failures=$((failures + 1)); fi
}
field() { sed -n "s/^$1 \([0-9]*\)$/\1/p" check.txt | tail -n 1; }  # a "name N" line of can-check
t0=$(cut -d' ' -f1 /proc/uptime)
elapsed() { awk -v a="$t0" -v b="$(cut -d' ' -f1 /proc/uptime)" 'BEGIN { printf "%.2f", b - a }'; }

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
if [ -n "${BRIDGE:-}" ]; then
  before=$(receivers "$ARM_IF")
  # shellcheck disable=SC2086  # BRIDGE is a list of arguments
  can_bridge "$CTRL_IF" "$ARM_IF" $BRIDGE >bridge.txt 2>&1 &
  bridge=$!
  wait_receiver "$ARM_IF" "$before"
fi
before=$(receivers "$CTRL_IF")
# SYNC gaps of 56 and 122 ms were seen under TCG right after Start: a 1 s SYNC timeout keeps a
# slow emulator from looking like a lost bus master.
btdmp-controller --can "$CTRL_IF" --model "$MODEL" --bus "$BUS" --pace "$PACE" \
  --sync-timeout-us 1000000 >controller.txt 2>&1 &
ctrl=$!
wait_receiver "$CTRL_IF" "$before"  # the controller listens before the arm sends Start
sleep 0.2  # and has loaded its model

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
  (sleep "$updown_at"; ip link set "$UPDOWN_IF" down; sleep "$updown_for"; ip link set "$UPDOWN_IF" up) &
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
echo "episode: $(wc -l <bus.log) frames logged"
btdmp can-check bus.log --bus "$BUS" >check.txt 2>&1
check_rc=$?
cat check.txt
if [ -z "${FAULT:-}" ]; then
  btdmp replay bus.log --model "$MODEL" --bus "$BUS" >replay.txt 2>&1
  replay_rc=$?
  cat replay.txt
fi

verdict=$(tail -n 1 armsim.txt)
what="the controller exits 0 after SIGTERM (got $ctrl_rc)" check [ "$ctrl_rc" = 0 ]
if [ -z "${FAULT:-}" ]; then
  what="armsim exits 0 (got $arm_rc)" check [ "$arm_rc" = 0 ]
  what="armsim's last line is 'success 1' (got '$verdict')" check [ "$verdict" = "success 1" ]
  what="can-check exits 0 (got $check_rc)" check [ "$check_rc" = 0 ]
  for f in e2e_errors invalid_frames missing_setpoints; do
    what="can-check: $f 0 (got '$(field $f)')" check [ "$(field $f)" = 0 ]
  done
  what="can-check: frames, SYNCs and setpoints present" check [ "$(field frames)" -gt 0 -a "$(field sync)" -gt 0 ]
  what="can-check: one setpoint per SYNC ($(field setpoints) setpoints, $(field sync) SYNCs)" \
    check [ "$(field setpoints)" = "$(field sync)" ]
  what="btdmp replay reproduces the controller's setpoints bit for bit ($(tail -n 1 replay.txt))" \
    check [ "$replay_rc" = 0 ]
else
  what="armsim ends with a verdict, not a crash (exit $arm_rc)" check [ "$arm_rc" = 0 -o "$arm_rc" = 1 ]
  [ -n "$bridge" ] && what="the bridge exits 0 (got $bridge_rc)" check [ "$bridge_rc" = 0 ]
  what="can-check ran to the end (exit $check_rc; signals are >= 128)" check [ "$check_rc" -lt 128 ]
  what="can-check: limit_violations 0 (got '$(field limit_violations)')" \
    check [ "$(field limit_violations)" = 0 ]
  stale=$(sed -n 's/^stale_hold_cycles \(-*[0-9]*\)$/\1/p' check.txt)
  wd=${WATCHDOG_CYCLES:-10}
  if [ -n "$stale" ] && [ "$stale" -ge 0 ]; then
    what="stale-input hold within 2 periods of the watchdog ($stale periods, watchdog $wd)" \
      check [ "$stale" -ge "$wd" -a "$stale" -le $((wd + 2)) ]
  fi
  [ "$EXPECT_EMCY" = 1 ] && what="the controller sent an EMCY frame (0x081)" check grep -q ' 081#' bus.log
  case $EXPECT_SUCCESS in
    1 | 0) what="armsim's verdict is 'success $EXPECT_SUCCESS' (got '$verdict')" \
             check [ "$verdict" = "success $EXPECT_SUCCESS" ] ;;
  esac
fi
echo "episode: $failures failures, $(elapsed) s"
[ "$failures" = 0 ]
