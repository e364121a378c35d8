#!/usr/bin/env bash
# Fails when any object in a runtime archive references the heap, exceptions (a throw of its own,
# or libstdc++'s std::__throw_* helpers behind a checked access such as std::array::at) or RTTI.
#   check-runtime-symbols.sh NM ARCHIVE...
# Runs after every build of each runtime variant and again as a ctest test. It fails closed: a
# missing or unreadable archive, an nm that fails, or an archive with no symbols at all is an
# error, never "clean".
set -euo pipefail
nm=${1:?usage: check-runtime-symbols.sh NM ARCHIVE...}
shift
[ $# -gt 0 ] || { echo "check-runtime-symbols: no archive given" >&2; exit 2; }
forbidden='^(malloc|calloc|realloc|free|aligned_alloc|posix_memalign|_Zn[wa][mj].*|_Zd[la]Pv.*|__cxa_throw|__cxa_allocate_exception|__cxa_begin_catch|__cxa_rethrow|__gxx_personality_v0|_ZSt[0-9]+__throw_.*|_ZTI.*|_ZTS.*|_ZTV.*__class_type_info.*|__dynamic_cast)$'
for archive in "$@"; do
  [ -r "$archive" ] || { echo "check-runtime-symbols: cannot read $archive" >&2; exit 2; }
  if ! all=$("$nm" --format=posix "$archive"); then
    echo "check-runtime-symbols: $nm failed on $archive" >&2
    exit 2
  fi
  [ -n "$all" ] || { echo "check-runtime-symbols: $nm listed no symbol in $archive" >&2; exit 2; }
  hits=$(awk '$2 == "U" { print $1 }' <<<"$all" | grep -E "$forbidden" | sort -u || true)
  if [ -n "$hits" ]; then
    echo "runtime objects in $archive reference forbidden symbols:" >&2
    echo "$hits" | c++filt | sed 's/^/  /' >&2
    exit 1
  fi
  echo "runtime symbols clean: no heap, exception or RTTI references in $(basename "$archive")"
done
