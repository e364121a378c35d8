# vcan0 carries CAN FD and classic frames unchanged: what cansend sends, candump -l logs, byte for
# byte. The expected lines are the cansend arguments themselves (candump's log format is
# "(time) iface id#data" for classic and "id##<flags>data" for FD frames), independent of any
# project code.
set -eu
frames="123##1$(printf '%02X' $(seq 0 63) | tr -d '\n')
1C1##100112233445566778899AABB
12345678##0CAFE
456#DEADBEEF
7FF#
080#01"
candump -l vcan0 &
dump=$!
sleep 0.3  # candump has bound its socket
echo "$frames" | while read -r f; do cansend vcan0 "$f"; done
sleep 0.3
kill -INT $dump
wait $dump || true
log=$(ls candump-*.log)
cut -d' ' -f3 "$log" >got.txt
# The kernel marks every FD frame with CANFD_FDF (0x04, Linux >= 5.19), so the flags nibble
# of the FD lines comes back as the one sent | 4: 1 (BRS) -> 5, 0 -> 4.
echo "$frames" | sed 's/^\([0-9A-F]*\)##1/\1##5/; s/^\([0-9A-F]*\)##0/\1##4/' >want.txt
echo "log:"; cat "$log"
# Every line is on vcan0 and the frames are exactly those sent, in order.
[ "$(cut -d' ' -f2 "$log" | sort -u)" = vcan0 ] || { echo "FAIL: frames on another interface"; exit 1; }
cmp want.txt got.txt || { echo "FAIL: logged frames differ from those sent"; diff want.txt got.txt; exit 1; }
echo "PASS: $(wc -l <got.txt) frames logged byte for byte"
