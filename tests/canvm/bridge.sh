# can_bridge between vcan0 and vcan1, each rule checked with can-utils against frames whose
# expected form is written out here by hand: the bridge forwards both ways unchanged, drops,
# corrupts, replays and shortens exactly what its rules name, its seeded random drop is
# repeatable, its report counts what was observed, and it survives its interface going down.
set -u
failures=0
check() {  # check WHAT COMMAND...: runs COMMAND, records a failure with WHAT
  if "$@"; then echo "ok: $what"; else echo "FAIL: $what"; failures=$((failures + 1)); fi
}
. /data/receivers.sh  # receivers, wait_receiver
bridge=
start_bridge() {  # start_bridge CASE ARGS...
  case_name=$1
  shift
  before=$(receivers vcan1)
  can_bridge vcan0 vcan1 "$@" >"bridge-$case_name.txt" 2>&1 &
  bridge=$!
  wait_receiver vcan1 "$before"  # vcan1 is bound after vcan0
}
stop_bridge() {
  kill -TERM "$bridge"
  wait "$bridge"
  bridge_rc=$?
  cat "bridge-$case_name.txt"
  what="$case_name: bridge exits 0 on SIGTERM" check [ "$bridge_rc" = 0 ]
}
dump_start() {  # dump_start IFACE FILE
  before=$(receivers "$1")
  candump -L "$1" >"$2" &
  dump=$!
  wait_receiver "$1" "$before"
}
dump_stop() { sleep 0.3; kill -INT "$dump"; wait "$dump" 2>/dev/null; }
frames_of() { cut -d' ' -f3 "$1"; }  # the id#data column of a candump -L log
send_all() {  # send_all IFACE FRAME...: in order, from one canplayer (a cansend each is slow)
  iface=$1
  shift
  for f in "$@"; do echo "(0.000000) $iface $f"; done >send.log
  canplayer -t -I send.log
}
same() { [ "$1" = "$2" ] || { printf 'want:\n%s\ngot:\n%s\n' "$1" "$2"; return 1; }; }
reported() {  # reported CASE RULE: the "applied" count the bridge printed for RULE
  sed -n "s/^can_bridge: rule $2 matched [0-9]* applied \([0-9]*\)$/\1/p" "bridge-$1.txt"
}

# 1. No rules: both directions unchanged (the kernel adds CANFD_FDF, flags 1 -> 5).
start_bridge plain
dump_start vcan1 plain-b.log
send_all vcan0 123#11223344 1C1##100112233445566778899AABB 12345678#AA
dump_stop
dump_start vcan0 plain-a.log
send_all vcan1 302##2000102030405060708090A0B0C0D0E0F10111213 700#05
dump_stop
stop_bridge
what="plain: vcan0 -> vcan1 unchanged" check same "123#11223344
1C1##500112233445566778899AABB
12345678#AA" "$(frames_of plain-b.log)"
what="plain: vcan1 -> vcan0 unchanged" check same "302##6000102030405060708090A0B0C0D0E0F10111213
700#05" "$(frames_of plain-a.log)"

# 2. drop:0x302 (probability 1) drops exactly that id, in either direction.
start_bridge drop --rule drop:0x302
dump_start vcan1 drop.log
send_all vcan0 301#01 302#02 303#03 302#04 12345678#05 302#06 7FF#07
dump_stop
stop_bridge
what="drop: only 0x302 is gone" check same "301#01
303#03
12345678#05
7FF#07" "$(frames_of drop.log)"
what="drop: the report counts 3 drops" check same 3 "$(reported drop drop:0x302)"

# 3. drop:any:0.1, seeded: about 10 % of 500 frames (binomial: 50 +- 5 sigma = 16..84), the
# report matches what is missing, the same seed drops the same frames, another seed others.
lossy() {  # lossy CASE SEED
  start_bridge "$1" --seed "$2" --rule drop:any:0.1
  dump_start vcan1 "$1.log"
  cangen vcan0 -I 200 -L 8 -D i -g 1 -n 500
  dump_stop
  stop_bridge
}
lossy lossy1 42
lossy lossy2 42
lossy lossy3 43
got=$(wc -l <lossy1.log)
dropped=$((500 - got))
what="lossy: $dropped of 500 dropped, within 16..84" check [ "$dropped" -ge 16 -a "$dropped" -le 84 ]
what="lossy: the report says $dropped" check same "$dropped" "$(reported lossy1 drop:any:0.1)"
what="lossy: the same seed drops the same frames" check same "$(frames_of lossy1.log)" "$(frames_of lossy2.log)"
what="lossy: another seed drops other frames" check [ "$(frames_of lossy1.log)" != "$(frames_of lossy3.log)" ]

# 4. corrupt: exactly one byte of exactly the named id changes, XOR 0xFF (the last byte by
# default: where the E2E CRC sits; byte 0 when asked).
start_bridge corrupt --rule corrupt:0x1C1 --rule corrupt:0x123:0
dump_start vcan1 corrupt.log
send_all vcan0 1C1##100112233445566778899AABB 123#11223344 124#11223344 1C1##1A5
dump_stop
stop_bridge
what="corrupt: one byte of 0x1C1 and 0x123 flipped, 0x124 untouched" check same "1C1##500112233445566778899AA44
123#EE223344
124#11223344
1C1##55A" "$(frames_of corrupt.log)"

# 5. replay: every frame of the id after the first is the first again (a frozen alive counter).
start_bridge replay --rule replay:0x302
dump_start vcan0 replay.log
send_all vcan1 302#0001 302#0002 301#0003 302#0004
dump_stop
stop_bridge
what="replay: 0x302 repeats its first frame, 0x301 passes" check same "302#0001
302#0001
301#0003
302#0001" "$(frames_of replay.log)"

# 6. length: FD 12 -> 8 bytes (the next valid length down), classic 4 -> 6 zero-padded, 0x124 kept.
start_bridge length --rule length:0x1C1 --rule length:0x123:6
dump_start vcan1 length.log
send_all vcan0 1C1##100112233445566778899AABB 123#11223344 124#11223344
dump_stop
stop_bridge
what="length: 0x1C1 shortened to 8, 0x123 padded to 6" check same "1C1##50011223344556677
123#112233440000
124#11223344" "$(frames_of length.log)"

# 7. A blackout window on the bridge's clock started by the first 0x181 (the Start command):
# 0x302 is dropped from 1 s to 3 s; frames at ~0 s and ~4 s pass, the one at ~2 s does not.
start_bridge blackout --clock-from 0x181 --rule drop:0x302@1000+2000
dump_start vcan1 blackout.log
send_all vcan0 181#01 302#01
sleep 2
cansend vcan0 302#02
sleep 2
cansend vcan0 302#03
dump_stop
stop_bridge
what="blackout: only the frame inside the window is gone" check same "181#01
302#01
302#03" "$(frames_of blackout.log)"

# 8. vcan1 going down and up: the bridge counts the errors, keeps running, and forwards again.
start_bridge updown
dump_start vcan1 updown.log
cansend vcan0 123#01
ip link set vcan1 down
cansend vcan0 123#02
sleep 0.3
ip link set vcan1 up
sleep 0.3
kill -INT "$dump"
wait "$dump" 2>/dev/null
dump_start vcan1 updown2.log
cansend vcan0 123#03
dump_stop
what="updown: the bridge is alive after vcan1 came back" check kill -0 "$bridge"
stop_bridge
what="updown: forwarded before and after" check same "123#01
123#03" "$(cat updown.log updown2.log | cut -d' ' -f3)"
what="updown: the lost write is counted" check grep -q 'tx_errors [1-9]' bridge-updown.txt

# 9. Bad input: one line naming the problem, exit 2.
can_bridge vcan0 vcan1 --rule drop:0x302:1.5 2>bad.txt
rc=$?
cat bad.txt
what="bad probability: exit 2 naming it" check same "2 can_bridge: error: bad probability '1.5' (want 0..1)" "$rc $(cat bad.txt)"
can_bridge vcan0 nosuch0 2>bad.txt
rc=$?
what="unknown interface: exit 2 naming it" check same "2 can_bridge: error: no interface 'nosuch0'" "$rc $(cat bad.txt)"

echo "bridge: $failures failures"
[ "$failures" = 0 ]
