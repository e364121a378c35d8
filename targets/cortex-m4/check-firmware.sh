#!/usr/bin/env bash
# Post-link check of a firmware ELF: fails when the linked image contains the heap (malloc, free,
# operator new/delete), exception or RTTI machinery, software double-precision helpers
# (__aeabi_d*, conversions to and from double), 64-bit division helpers, or the thread pointer
# (picolibc's TLS errno, which the startup code does not set up).
#   check-firmware.sh [--setup-uses-double] NM ELF...
# --setup-uses-double (selftest_reference only) allows the soft-double helpers: the hand-written
# reference model computes its tables in double at start-up (test support, not firmware); its
# control cycle is the same runtime code that firmware.elf links, which is checked strictly.
# With --gc-sections, whatever is linked is reachable from the vector table, i.e. from the reset
# handler, the control loop or a fault handler; the check covers all of it. It fails closed: an
# unreadable file, a failing nm, or an image without Reset_Handler is an error, never "clean".
set -euo pipefail
allow_double=0
if [ "${1:-}" = "--setup-uses-double" ]; then
  allow_double=1
  shift
fi
nm=${1:?usage: check-firmware.sh NM ELF...}
shift
[ $# -gt 0 ] || { echo "check-firmware: no ELF given" >&2; exit 2; }
heap='malloc|calloc|realloc|free|aligned_alloc|posix_memalign|_Zn[wa][mj].*|_Zd[la]Pv.*'
eh='__cxa_throw|__cxa_allocate_exception|__cxa_begin_catch|__cxa_rethrow|__gxx_personality_v0|_ZSt[0-9]+__throw_.*|_Unwind_.*|__aeabi_unwind_cpp_pr[0-9]'
rtti='_ZTI.*|_ZTS.*|__dynamic_cast'
soft_double='__aeabi_d[a-z0-9]+|__aeabi_[fil]2d|__aeabi_ul2d|__aeabi_[lu]l2f|__aeabi_f2[u]?lz|__(add|sub|mul|div)df3|__extendsfdf2|__truncdfsf2'
div64='__aeabi_[u]?ldivmod|__u?divdi3|__u?moddi3|__udivmoddi4'
tls='__aeabi_read_tp|_set_tls|__tls_base'
forbidden="^($heap|$eh|$rtti|$soft_double|$div64|$tls)\$"
[ "$allow_double" = 0 ] || forbidden="^($heap|$eh|$rtti|$div64|$tls)\$"
for elf in "$@"; do
  [ -r "$elf" ] || { echo "check-firmware: cannot read $elf" >&2; exit 2; }
  if ! all=$("$nm" --format=posix "$elf"); then
    echo "check-firmware: $nm failed on $elf" >&2
    exit 2
  fi
  names=$(awk '{ print $1 }' <<<"$all")
  grep -qx 'Reset_Handler' <<<"$names" ||
    { echo "check-firmware: $elf has no Reset_Handler: not a firmware image" >&2; exit 2; }
  hits=$(grep -E "$forbidden" <<<"$names" | sort -u || true)
  if [ -n "$hits" ]; then
    echo "check-firmware: $elf links forbidden symbols:" >&2
    echo "$hits" | c++filt | sed 's/^/  /' >&2
    exit 1
  fi
  echo "check-firmware: $(basename "$elf") clean (no heap, exceptions, RTTI, soft double, 64-bit division, TLS)"
done
