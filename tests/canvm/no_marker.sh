# Powers the VM off before /init prints its exit marker: the runner must not take that for
# success (exit 3, "without the script's exit marker").
poweroff -f
