#!/bin/sh
# The paper's Tables 1 and 2 at full size (25 trials per operation, 10 per disturbance row), run
# by `btdmp experiments` on models learned here from the committed demos with the learner's
# defaults. Passes when both overall success rates reach at least the paper's: Table 1 94.67%
# (71/75), Table 2 98.33% (59/60). Usage: experiments-test.sh BTDMP DEMOS_DIR WORK_DIR
set -eu
btdmp=$1 demos=$2 work=$3
rm -rf "$work"
mkdir -p "$work"
for s in O1 O2 O3; do "$btdmp" learn "$demos/$s.csv" --out "$work/$s.json" >/dev/null; done
"$btdmp" merge "$work/O1.json" "$work/O2.json" "$work/O3.json" --out "$work/combined.json" \
  >/dev/null 2>&1
"$btdmp" experiments --single "O1=$work/O1.json" --single "O2=$work/O2.json" \
  --single "O3=$work/O3.json" --combined "$work/combined.json" --out-dir "$work" \
  --trials 25 --combined-trials 10 --seed 1 >"$work/stdout.txt"
cat "$work/stdout.txt"
t1=$(sed -n 's/^table1_success_rate //p' "$work/stdout.txt")
t2=$(sed -n 's/^table2_success_rate //p' "$work/stdout.txt")
for f in experiments.md experiments.json path_O1.svg path_O2.svg path_O3.svg success_rates.svg; do
  [ -s "$work/$f" ] || { echo "experiments-test: $f not written" >&2; exit 1; }
done
awk -v a="$t1" -v b="$t2" 'BEGIN {
  if (a == "" || b == "") { print "experiments-test: a success rate is missing"; exit 1 }
  if (a + 0 < 71 / 75 - 1e-9) { print "experiments-test: Table 1 " a " below the paper'"'"'s 94.67%"; exit 1 }
  if (b + 0 < 59 / 60 - 1e-9) { print "experiments-test: Table 2 " b " below the paper'"'"'s 98.33%"; exit 1 }
  print "experiments-test: Table 1 " a ", Table 2 " b ": at least the paper'"'"'s rates"
}'
