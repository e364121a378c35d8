# Two emulated kvaser_pci (SJA1000) cards on one QEMU can-bus: frames sent on can0 arrive on can1
# through the real sja1000 driver, and the bit rate the runner set with ip link is in force.
set -eu
for i in can0 can1; do
  ip -d link show $i | tee link-$i.txt
  grep -q 'bitrate 1000000 ' link-$i.txt || { echo "FAIL: $i not at 1 Mbit/s"; exit 1; }
  grep -q 'state ERROR-ACTIVE' link-$i.txt || { echo "FAIL: $i not error-active"; exit 1; }
done
candump -l can1 &
dump=$!
sleep 0.3
frames="123#11223344
7FF#0102030405060708
12345678#AA
000#"
echo "$frames" | while read -r f; do cansend can0 "$f"; done
sleep 0.5
kill -INT $dump
wait $dump || true
log=$(ls candump-*.log)
cat "$log"
cut -d' ' -f3 "$log" >got.txt
echo "$frames" >want.txt
[ "$(cut -d' ' -f2 "$log" | sort -u)" = can1 ] || { echo "FAIL: frames not on can1"; exit 1; }
cmp want.txt got.txt || { echo "FAIL: can1 did not receive what can0 sent"; diff want.txt got.txt; exit 1; }
# The sender counted them as transmitted on the wire (the SJA1000's TX-complete interrupts).
tx=$(ip -s link show can0 | awk '/TX:/ { getline; print $2 }')
[ "$tx" = 4 ] || { echo "FAIL: can0 reports $tx frames sent, want 4"; exit 1; }
echo "PASS: 4 frames can0 -> can1 at 1 Mbit/s"
