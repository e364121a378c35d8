cmake_minimum_required(VERSION 3.25)
# Our Release flags (-O2) replace CMake's -O3 only through the rules override that project()
# reads (cmake/BtdmpFlags.cmake); only when btdmp is the top-level project: a consumer's flags
# are the consumer's.
if(CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
  set(CMAKE_USER_MAKE_RULES_OVERRIDE ${CMAKE_CURRENT_SOURCE_DIR}/cmake/BtdmpFlags.cmake)
endif()
project(btdmp VERSION 0.1.0 LANGUAGES CXX)

if(PROJECT_IS_TOP_LEVEL)
  set(CMAKE_CXX_STANDARD 20)
  set(CMAKE_CXX_STANDARD_REQUIRED ON)
  set(CMAKE_CXX_EXTENSIONS OFF)
  set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
  if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
  endif()
endif()

# The scalar of btdmp::runtime (both btdmp::runtime_f32 and btdmp::runtime_f64 are always built).
# Cross builds target an MCU whose FPU is single precision: float by default there.
if(CMAKE_CROSSCOMPILING)
  set(btdmp_default_real float)
else()
  set(btdmp_default_real double)
endif()
set(BTDMP_REAL "${btdmp_default_real}" CACHE STRING "Scalar of btdmp::runtime: double or float")
set_property(CACHE BTDMP_REAL PROPERTY STRINGS double float)
if(NOT BTDMP_REAL MATCHES "^(double|float)$")
  message(FATAL_ERROR "BTDMP_REAL must be 'double' or 'float', not '${BTDMP_REAL}'")
endif()

# What to build besides the runtime. A consumer (add_subdirectory / FetchContent) or a cross build
# gets the runtime and btdmp_add_model() only, unless it asks for more.
if(PROJECT_IS_TOP_LEVEL AND NOT CMAKE_CROSSCOMPILING)
  set(btdmp_default_extras ON)
else()
  set(btdmp_default_extras OFF)
endif()
option(BTDMP_BUILD_TOOLS "Build the learner, codegen, the plant and the btdmp CLI" ${btdmp_default_extras})
option(BTDMP_BUILD_TESTS "Build the test suites (and register them with ctest)" ${btdmp_default_extras})
option(BTDMP_BUILD_BENCH "Build the benchmarks (Google Benchmark)" ${btdmp_default_extras})
# The emulated episodes (CAN VM, Cortex-M4F in QEMU) take about a minute each under TCG: by
# default ctest runs one of each kind (O1 on CAN FD and classic, the blackout and loss faults, O1
# on the M4F); ON adds the rest (O2, O3, the combined model, every fault; docs/can.md).
option(BTDMP_FULL_EMULATION "Register every emulated episode and fault test" OFF)
option(BTDMP_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
# Kept for scripts that still pass it: the runtime, its tests and benchmarks only.
option(BTDMP_RUNTIME_ONLY "Same as -DBTDMP_BUILD_TOOLS=OFF" OFF)
if(BTDMP_RUNTIME_ONLY)
  set(BTDMP_BUILD_TOOLS OFF)
endif()

include(cmake/BtdmpWarnings.cmake)
include(cmake/BtdmpModel.cmake)  # btdmp_add_model(): generated model tables
if(BTDMP_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

if(BTDMP_BUILD_TESTS AND PROJECT_IS_TOP_LEVEL)
  enable_testing()
endif()
add_subdirectory(runtime)
add_subdirectory(targets)
if(BTDMP_BUILD_TOOLS)
  find_package(Eigen3 3.4 REQUIRED NO_MODULE)
  find_package(Threads REQUIRED)
  find_package(nlohmann_json 3.10 REQUIRED)
  find_package(CLI11 REQUIRED)
  add_subdirectory(offline)
  add_subdirectory(codegen)
  add_subdirectory(tools)
  add_subdirectory(fuzz)
endif()
if(BTDMP_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(BTDMP_BUILD_BENCH)
  add_subdirectory(bench)
endif()
include(cmake/BtdmpInstall.cmake)  # install + export: find_package(btdmp)
