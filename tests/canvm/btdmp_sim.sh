# A dynamically linked project binary (btdmp: libode, libstdc++, ...) runs in the guest with the
# libraries the runner copied, and computes there what it computed on the host: the O1 trial's
# result line (CPU times removed; the host's is /data/expected.txt, written by the fixture).
set -eu
btdmp sim /data/model.json --scenario O1 --trials 1 --seed 1 >sim.txt
cat sim.txt
grep 'successes; tracking error' sim.txt | sed 's/; [0-9]* ms CPU per trial//' >got.txt
cmp /data/expected.txt got.txt || { echo "FAIL: the guest's result differs from the host's"; cat /data/expected.txt; exit 1; }
grep -qx 'success_rate 1' sim.txt || { echo "FAIL: no success_rate 1"; exit 1; }
echo "PASS: btdmp sim gives the host's result in the guest"
