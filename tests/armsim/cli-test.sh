#!/bin/sh
# btdmp armsim, can-check and replay from the command line: exit codes, the last lines they
# print, a replay of armsim's own log, and the errors on bad input.
set -u
btdmp=$1
demos=$2
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

"$btdmp" learn "$demos/O1.csv" -o "$dir/O1.json" > /dev/null || fail "learn"
"$btdmp" learn "$demos/O2.csv" -o "$dir/O2.json" > /dev/null || fail "learn"
"$btdmp" armsim --loopback --scenario O1 --model "$dir/O1.json" --time-limit 2 \
  --log "$dir/o1.log" > "$dir/out" 2>&1
code=$?
# 2 s is too short for O1: the trial times out, which is a failure (exit 1), judged as sim does.
[ $code -eq 1 ] || fail "armsim exit $code"
[ "$(tail -n 1 "$dir/out")" = "success 0" ] || fail "armsim's last line: $(tail -n 1 "$dir/out")"
grep -q "timeout" "$dir/out" || fail "no timeout reason"
"$btdmp" armsim --loopback --scenario O1 --model "$dir/O1.json" --log "$dir/o1.log" > "$dir/out"
[ $? -eq 0 ] || fail "armsim O1 failed: $(cat "$dir/out")"
[ "$(tail -n 1 "$dir/out")" = "success 1" ] || fail "armsim's last line"
grep -q "^missing_setpoints 0$" "$dir/out" || fail "armsim missed setpoints"

"$btdmp" can-check "$dir/o1.log" > "$dir/check" || fail "can-check: $(cat "$dir/check")"
for line in "e2e_errors 0" "invalid_frames 0" "missing_setpoints 0"; do
  grep -q "^$line$" "$dir/check" || fail "can-check lacks '$line'"
done
cycles=$(sed -n 's/^cycles //p' "$dir/out")
grep -q "^sync $cycles$" "$dir/check" || fail "can-check's sync is not armsim's $cycles cycles"
grep -q "^setpoints $cycles$" "$dir/check" || fail "can-check's setpoints"

"$btdmp" replay "$dir/o1.log" --model "$dir/O1.json" > "$dir/replay" || fail "replay: $(cat "$dir/replay")"
[ "$(tail -n 1 "$dir/replay")" = "mismatches 0" ] || fail "replay's last line"
grep -q "^replayed_setpoints $cycles$" "$dir/replay" || fail "replayed_setpoints"
# Another model: its Start is refused, nothing is replayed: failure.
"$btdmp" replay "$dir/o1.log" --model "$dir/O2.json" > /dev/null 2>&1
[ $? -eq 1 ] || fail "replay with another model did not fail"
# A 60 ms gap between two SYNCs (every stamp from line 1001 on moved later): above the default
# SYNC timeout (50 ms, btdmp-controller's) the replayed node holds and its setpoints differ from
# then on; with the timeout the controller would have run with (100 ms) they are all the same.
awk 'NR > 1000 { t = substr($1, 2, length($1) - 2) + 0.06; $1 = sprintf("(%017.6f)", t) } { print }' \
  "$dir/o1.log" > "$dir/gap.log"
"$btdmp" replay "$dir/gap.log" --model "$dir/O1.json" > "$dir/replay" 2>&1
[ $? -eq 1 ] || fail "replay over a 60 ms SYNC gap did not fail: $(cat "$dir/replay")"
"$btdmp" replay "$dir/gap.log" --model "$dir/O1.json" --sync-timeout-us 100000 > "$dir/replay" ||
  fail "replay --sync-timeout-us 100000 over the gap: $(cat "$dir/replay")"
[ "$(tail -n 1 "$dir/replay")" = "mismatches 0" ] || fail "replay over the gap: mismatches"
# The log checked as classic CAN: every FD frame is invalid.
"$btdmp" can-check "$dir/o1.log" --bus classic > /dev/null 2>&1
[ $? -eq 1 ] || fail "can-check --bus classic on an FD log did not fail"

# Bad input: exit 2 and one line naming the problem.
"$btdmp" armsim --loopback --scenario O4 --model "$dir/O1.json" > /dev/null 2> "$dir/err"
[ $? -eq 2 ] || fail "armsim O4 exit"
grep -q "unknown scenario 'O4'" "$dir/err" || fail "armsim O4 message: $(cat "$dir/err")"
"$btdmp" armsim --scenario O1 --model "$dir/O1.json" > /dev/null 2> "$dir/err"
[ $? -eq 2 ] || fail "armsim without transport"
grep -q "exactly one of" "$dir/err" || fail "transport message"
echo "(1.0) x 1#" > "$dir/bad.log"
"$btdmp" can-check "$dir/bad.log" > /dev/null 2> "$dir/err"
[ $? -eq 2 ] || fail "can-check bad log exit"
grep -q "bad.log:1: " "$dir/err" || fail "can-check bad log message: $(cat "$dir/err")"
echo "armsim CLI: ok"
