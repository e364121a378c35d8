#!/usr/bin/env bash
# Fails when any object in the runtime archive references the heap, exceptions or RTTI.
# Runs after every build of the runtime library and again as a ctest test.
set -euo pipefail
archive=${1:?usage: check-runtime-symbols.sh libbtdmp_runtime.a}
forbidden='^(malloc|calloc|realloc|free|_Znwm|_Znam|_ZdlPv|_ZdaPv|_ZdlPvm|_ZdaPvm|_ZnwmRKSt9nothrow_t|__cxa_throw|__cxa_allocate_exception|__cxa_begin_catch|__gxx_personality_v0|_ZTI.*|_ZTV.*__class_type_info.*)$'
hits=$(nm --undefined-only --format=posix "$archive" 2>/dev/null | awk '{print $1}' | grep -E "$forbidden" | sort -u || true)
if [ -n "$hits" ]; then
  echo "runtime objects in $archive reference forbidden symbols:" >&2
  echo "$hits" | c++filt | sed 's/^/  /' >&2
  exit 1
fi
echo "runtime symbols clean: no heap, exception or RTTI references in $(basename "$archive")"
