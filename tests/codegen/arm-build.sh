#!/bin/sh
# Builds the generated tables and the runtime for Cortex-M4F with arm-none-eabi-g++ and picolibc,
# warning-free under -Wall -Wextra -Werror -fno-exceptions -fno-rtti, needing only the runtime's
# include folder: the float tables (-DBTDMP_REAL_FLOAT) are compiled and linked with
# the runtime into an ELF (arm_main.cpp validates the model and plays it); the double tables are
# compiled too (software double on the M4F, but they must build).
# The runtime's sources come from CMake (BTDMP_RUNTIME_SOURCE_PATHS, runtime/CMakeLists.txt): the
# one list the host variants compile too.
#   usage: arm-build.sh CXX RUNTIME_INCLUDE GENERATED_DIR ARM_MAIN WORK_DIR RUNTIME_SOURCE...
set -eu
cxx=$1 runtime_include=$2 generated=$3 main=$4 work=$5
shift 5
[ $# -gt 0 ] || { echo "arm-build: no runtime source given" >&2; exit 2; }
mkdir -p "$work"
cpu="-mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16 --specs=picolibc.specs"
flags="-std=c++20 -O2 -Wall -Wextra -Werror -Wshadow -fno-exceptions -fno-rtti"
inc="-I$runtime_include -I$generated"
objs=""
for src in "$@" "$generated"/eq_model.cpp "$main"; do
  obj="$work/$(basename "$src" .cpp).o"
  # shellcheck disable=SC2086
  "$cxx" $cpu $flags -DBTDMP_REAL_FLOAT -Wdouble-promotion $inc -c "$src" -o "$obj"
  objs="$objs $obj"
done
# The float runtime and tables call no software double and no 64-bit division helper: the M4F's
# FPU is single precision and it has no 64-bit divide (nm fails closed: no output is an error).
nm_tool="$(dirname "$cxx")/arm-none-eabi-nm"
[ -x "$nm_tool" ] || nm_tool=arm-none-eabi-nm
for obj in $objs; do
  case "$obj" in */arm_main.o) continue ;; esac
  undefined=$("$nm_tool" -u "$obj") || { echo "arm-build: $nm_tool failed on $obj" >&2; exit 1; }
  helpers=$(echo "$undefined" | grep -E '__aeabi_(d[a-z0-9]+|[lu]l?div(mod)?|f2[a-z]*l|l2f|ul2f)$' || true)
  if [ -n "$helpers" ]; then
    echo "arm-build: $(basename "$obj") calls software double or 64-bit division: $helpers" >&2
    exit 1
  fi
done
# shellcheck disable=SC2086
"$cxx" $cpu $flags $inc -c "$generated"/eq_model.cpp -o "$work/eq_model_double.o"
# shellcheck disable=SC2086
"$cxx" $cpu -Wl,--gc-sections --oslib=semihost --crt0=hosted $objs -o "$work/eq_arm.elf" -lm
arm-none-eabi-size "$work/eq_arm.elf" 2>/dev/null || true
echo "arm-build: eq tables + runtime built for Cortex-M4F: $work/eq_arm.elf"
