# Crashes the guest kernel (sysrq 'c'): the runner must say the kernel panicked (exit 3).
echo 1 >/proc/sys/kernel/sysrq
echo c >/proc/sysrq-trigger
