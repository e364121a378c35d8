# Never ends: the runner must stop the VM at --timeout and say so (exit 3).
echo "hanging"
while :; do sleep 60; done
