# btdmp-controller's SocketCAN paths on a real kernel, without an arm: CAN FD open, kernel
# filters, SYNC-paced cycles, status and heartbeat out, the interface going down and up (LinkDown,
# bounded reopen, the EMCY sent once it is back), SIGTERM ending in exit 0 with the last status
# frames, the MTU-16 refusal, classic CAN on that interface, the generated-tables controller
# free-running under SCHED_FIFO with mlockall. Runs under the VM runner of the CAN tests
# (tools/canvm/run, branch vm), from the build directory:
#
#   tools/canvm/run --out out tests/linux/canvm_smoke.sh build/targets/linux/btdmp-controller \
#     build/targets/linux/btdmp-controller-combined \
#     build/targets/linux/demo_models/combined.json=/data/model.json
set -u
failures=0
check() {
  if "$@"; then echo "ok: $what"; else echo "FAIL: $what"; failures=$((failures + 1)); fi
}

# 'any': a socket bound to one interface ends at its ENETDOWN; this one keeps logging.
candump -L any >bus.log &
dump=$!
btdmp-controller --can vcan0 --model /data/model.json >ctrl.txt 2>&1 &
ctrl=$!
sleep 3  # loading the model under TCG
cansend vcan0 080#01
cansend vcan0 010#1122334455667788  # not in the receive set: the kernel filter drops it
cansend vcan0 080#02
ip link set vcan0 down
sleep 0.3
ip link set vcan0 up
sleep 1
cansend vcan0 080#03
sleep 0.2
kill -TERM $ctrl
wait $ctrl
ctrl_rc=$?
sleep 0.2
kill -INT $dump
cat ctrl.txt
what="the controller exits 0 on SIGTERM (got $ctrl_rc)" check [ "$ctrl_rc" = 0 ]
what="three SYNCs, three cycles" check grep -q "cycles 3, setpoints 0" ctrl.txt
what="the unknown id never reached the process" check grep -q "unexpected-id 0;" ctrl.txt
what="the lost interface is a fault, counted once" check grep -q "faults CAN interface down x1;.*link down 1," ctrl.txt
what="boot-up heartbeat on 0x701" check grep -q " vcan0 701#00" bus.log
# EMCY 0x081: code 0x8100 (communication), register 0x10, fault 0x44 (LinkDown), cycle 2.
what="the EMCY of the lost interface went out once it was back" check grep -q " vcan0 081#0081104402000000" bus.log
what="the last status frame reports the fault" check sh -c "grep ' vcan0 441#' bus.log | tail -n 1 | grep -q '#....44'"

ip link set vcan1 down
ip link set vcan1 mtu 16 up
timeout 20 btdmp-controller --can vcan1 --model /data/model.json >mtu16.txt 2>&1
rc=$?
cat mtu16.txt
what="CAN FD on an MTU-16 interface: exit 1 (got $rc)" check [ "$rc" = 1 ]
what="... naming the MTU" check grep -q "interface's MTU is 16 (classic CAN only)" mtu16.txt
btdmp-controller --can vcan1 --model /data/model.json --bus classic >classic.txt 2>&1 &
c2=$!
sleep 3
cansend vcan1 080#01
cansend vcan1 080#02
sleep 0.2
kill -INT $c2
wait $c2
rc=$?
cat classic.txt
what="classic CAN on vcan1: exit 0 on SIGINT (got $rc), two cycles" check sh -c "[ $rc = 0 ] && grep -q 'cycles 2,' classic.txt"

btdmp-controller-combined --can vcan0 --pace free --sched-fifo 50 --mlock >combined.txt 2>&1 &
c3=$!
sleep 1
kill -TERM $c3
wait $c3
rc=$?
cat combined.txt
what="the generated-tables controller, free-running: exit 0 (got $rc)" check [ "$rc" = 0 ]
what="... with SCHED_FIFO and locked memory granted (root in the guest)" check grep -q "memory locked, SCHED_FIFO 50" combined.txt
echo "smoke: $failures failures"
[ "$failures" = 0 ]
