# Cortex-M4F (STM32F4, QEMU mps2-an386) with arm-none-eabi-gcc and picolibc: hard-float single
# precision FPU, no exceptions, no RTTI, every function and object in its own section so that
# --gc-sections drops what the control loop does not reach. The root CMakeLists sees
# CMAKE_CROSSCOMPILING and builds the runtime only, with float as btdmp::runtime's scalar.
#   cmake --preset cortex-m4   (CMakePresets.json), or -DCMAKE_TOOLCHAIN_FILE=<this file>
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR arm)
set(CMAKE_C_COMPILER arm-none-eabi-gcc)
set(CMAKE_CXX_COMPILER arm-none-eabi-g++)
set(CMAKE_ASM_COMPILER arm-none-eabi-gcc)
find_program(CMAKE_NM arm-none-eabi-nm REQUIRED)
find_program(CMAKE_OBJCOPY arm-none-eabi-objcopy)
find_program(CMAKE_SIZE arm-none-eabi-size)
# No host executables can run while CMake probes the compiler: probe with a static library.
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)

set(btdmp_m4_cpu "-mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16")
# picolibc's release build: its default build prefers size, so memset, memcpy and memcmp are byte
# loops (4 instructions a byte: clearing the 276-byte safety state at the first cycle cost about
# 1,100 instructions); the release build's are word-wise (docs/porting.md).
set(CMAKE_C_FLAGS_INIT
    "${btdmp_m4_cpu} --specs=picolibc.specs --picolibc-buildtype=release -ffunction-sections -fdata-sections")
set(CMAKE_CXX_FLAGS_INIT
    "${CMAKE_C_FLAGS_INIT} -fno-exceptions -fno-rtti -fno-threadsafe-statics -fno-use-cxa-atexit")
set(CMAKE_ASM_FLAGS_INIT "${btdmp_m4_cpu}")
# The firmware brings its own startup code and linker script (targets/cortex-m4/).
set(CMAKE_EXE_LINKER_FLAGS_INIT "-nostartfiles -Wl,--gc-sections")

set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)
