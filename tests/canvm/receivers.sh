# Sourced by the VM scripts (tests/canvm/canvm.cmake puts it in the guest as
# /data/receivers.sh). wait_receiver IFACE BEFORE waits until IFACE has more CAN receivers
# (bound sockets) than BEFORE: a fixed sleep is either slow or, on a loaded host, too short.
# Every receive list counts: a socket with kernel filters (the controller, armsim) is not in
# rcvlist_all.
receivers() { cat /proc/net/can/rcvlist_* | grep -c "^ *$1 "; }
wait_receiver() {
  n=0
  while [ "$(receivers "$1")" -le "$2" ]; do
    n=$((n + 1))
    [ $n -le 400 ] || { echo "FAIL: nothing bound to $1 within 20 s"; return 1; }
    sleep 0.05
  done
}
