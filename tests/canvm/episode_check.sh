#!/bin/sh
# episode_check.sh BTDMP MODEL OUT: judges, on the host, an episode that tests/canvm/episode.sh
# ran in the CAN VM. OUT is the guest's /out (bus.log, armsim.txt, codes.txt, ...), BTDMP the
# host's btdmp, MODEL the model the controller ran. The environment is the episode's (BUS,
# FAULT, EXPECT_SUCCESS, EXPECT_EMCY, WATCHDOG_CYCLES; episode.sh lists the checks). The decoder
# and the replay need no kernel, so they run here after the VM has stopped instead of under TCG.
set -u
btdmp=$1 model=$2 out=$3
BUS=${BUS:-fd}
EXPECT_SUCCESS=${EXPECT_SUCCESS:-1}
EXPECT_EMCY=${EXPECT_EMCY:-1}
cd "$out" || { echo "FAIL: no episode output in $out"; exit 1; }
[ -f codes.txt ] || { echo "FAIL: the episode did not finish (no codes.txt in $out)"; exit 1; }
ctrl_rc= arm_rc= bridge_rc=
. ./codes.txt
failures=0
check() {
  if "$@"; then echo "ok: $what"; else echo "FAIL: $what"; failures=$((failures + 1)); fi
}
field() { sed -n "s/^$1 \([0-9]*\)$/\1/p" check.txt | tail -n 1; }  # a "name N" line of can-check
"$btdmp" can-check bus.log --bus "$BUS" >check.txt 2>&1
check_rc=$?
cat check.txt
if [ -z "${FAULT:-}" ]; then
  # The controller ran with --sync-timeout-us 5000000 (episode.sh): the replay on the log's clock too.
  "$btdmp" replay bus.log --model "$model" --bus "$BUS" --sync-timeout-us 5000000 >replay.txt 2>&1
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
  [ -n "$bridge_rc" ] && what="the bridge exits 0 (got $bridge_rc)" check [ "$bridge_rc" = 0 ]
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
echo "episode check: $failures failures"
[ "$failures" = 0 ]
