find_package(Catch2 2 REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)  # the tests' reference integrators, not the runtime
include(Catch)

add_library(btdmp_catch_main STATIC catch_main.cpp)
target_link_libraries(btdmp_catch_main PUBLIC Catch2::Catch2)

# One Catch2 executable per module; every tests/<module>/test_*.cpp belongs to it.
function(btdmp_add_test_suite name folder)
  cmake_parse_arguments(PARSE_ARGV 2 arg "" "PREFIX" "")
  if(NOT arg_PREFIX)
    set(arg_PREFIX ${folder})
  endif()
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/test_*.cpp)
  if(NOT sources)
    message(FATAL_ERROR "tests/${folder} holds no test_*.cpp")
  endif()
  add_executable(${name} ${sources})
  target_link_libraries(${name} PRIVATE btdmp_catch_main btdmp_warnings ${arg_UNPARSED_ARGUMENTS})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)  # test helpers
  catch_discover_tests(${name} TEST_PREFIX "${arg_PREFIX}: ")
endfunction()

# The runtime's tests run on both variants: double (as the host uses it) and float (as the
# Cortex-M4F does), each against its own build of the runtime.
btdmp_add_test_suite(runtime_tests runtime btdmp::runtime_f64 btdmp_reference_model_f64
                     Eigen3::Eigen)
btdmp_add_test_suite(runtime_tests_f32 runtime btdmp::runtime_f32 btdmp_reference_model_f32
                     Eigen3::Eigen PREFIX "runtime(float)")
# Its own executable: it replaces the global allocator to count what the runtime allocates
# (which the sanitizers' own allocator forbids).
if(NOT BTDMP_SANITIZE)
  btdmp_add_test_suite(alloc_tests alloc btdmp::runtime_f64 btdmp_reference_model_f64)
endif()

# The CAN protocol codec, checked against the DBC that describes the bus, on both variants.
foreach(variant f64 f32)
  set(suite can_tests_${variant})
  set(prefix "can")
  if(variant STREQUAL "f32")
    set(prefix "can(float)")
  endif()
  btdmp_add_test_suite(${suite} can btdmp::runtime_${variant} btdmp_reference_model_${variant}
                       PREFIX ${prefix})
  target_include_directories(${suite} PRIVATE ${PROJECT_SOURCE_DIR}/targets/can)  # dbc.hpp
  target_compile_definitions(${suite} PRIVATE
                             BTDMP_CAN_DBC="${PROJECT_SOURCE_DIR}/targets/can/btdmp.dbc")
endforeach()

if(TARGET btdmp_linux_test_deps)  # the Linux controller (targets/linux): SocketCAN, loop, options
  btdmp_add_test_suite(linux_tests linux btdmp_linux_test_deps)
endif()

# The symbol gate on every runtime variant, and proof that it fails closed.
add_test(NAME "runtime: objects reference no heap, exception or RTTI symbol"
         COMMAND ${BTDMP_SYMBOL_CHECK} ${CMAKE_NM} $<TARGET_FILE:btdmp_runtime_f64>
                 $<TARGET_FILE:btdmp_runtime_f32>)
add_test(NAME "runtime: the symbol gate fails on an archive it cannot read"
         COMMAND ${BTDMP_SYMBOL_CHECK} ${CMAKE_NM} ${CMAKE_CURRENT_BINARY_DIR}/no-such-archive.a)
add_test(NAME "runtime: the symbol gate fails when nm fails"
         COMMAND ${BTDMP_SYMBOL_CHECK} false $<TARGET_FILE:btdmp_runtime_f64>)
add_test(NAME "runtime: the symbol gate finds a heap reference"
         COMMAND ${BTDMP_SYMBOL_CHECK} ${CMAKE_NM} $<TARGET_FILE:btdmp_gate_probe>)
add_test(NAME "runtime: the symbol gate finds a libstdc++ throw helper"
         COMMAND ${BTDMP_SYMBOL_CHECK} ${CMAKE_NM} $<TARGET_FILE:btdmp_gate_probe_throw>)
set_tests_properties("runtime: the symbol gate fails on an archive it cannot read"
                     "runtime: the symbol gate fails when nm fails" PROPERTIES WILL_FAIL TRUE)
# The probes must fail for the reason they are there for: the gate names the symbol.
set_tests_properties("runtime: the symbol gate finds a heap reference" PROPERTIES
                     PASS_REGULAR_EXPRESSION "reference forbidden symbols:[^\n]*\n  malloc")
set_tests_properties("runtime: the symbol gate finds a libstdc++ throw helper" PROPERTIES
                     PASS_REGULAR_EXPRESSION "reference forbidden symbols:[^\n]*\n  std::__throw_out_of_range_fmt")
# Archives that call malloc, and libstdc++'s throw helper (built as the runtime is, without
# exceptions): the gate must reject both.
add_library(btdmp_gate_probe STATIC support/gate_probe.cpp)
add_library(btdmp_gate_probe_throw STATIC support/gate_probe_throw.cpp)
target_compile_options(btdmp_gate_probe_throw PRIVATE -fno-exceptions -fno-rtti)
if(BTDMP_SANITIZE)
  set_tests_properties("runtime: objects reference no heap, exception or RTTI symbol"
                       PROPERTIES DISABLED TRUE)
endif()

if(BTDMP_BUILD_TOOLS)
  # plant: test_so3_conventions; extras: plots, LASA and synthetic demos
  btdmp_add_test_suite(offline_tests offline btdmp::learn btdmp::plant btdmp::extras)
  btdmp_add_test_suite(codegen_tests codegen btdmp::gen)
  include(${CMAKE_CURRENT_SOURCE_DIR}/codegen/codegen.cmake)  # generated test tables, float and Cortex-M4F builds, package test
  btdmp_add_test_suite(plant_tests plant btdmp_plant)
  btdmp_add_test_suite(sim_tests sim btdmp_sim)
  include(${CMAKE_CURRENT_SOURCE_DIR}/armsim/armsim.cmake)  # btdmp armsim, can-check, replay
  target_compile_definitions(sim_tests PRIVATE BTDMP_DEMOS_DIR="${PROJECT_SOURCE_DIR}/tools/demos")
  # btdmp sim's input errors: exactly one line naming the problem, then exit code 1.
  function(btdmp_add_sim_error_test what message)
    add_test(NAME "sim: btdmp sim rejects ${what}"
             COMMAND sh -c "\"$0\" sim \"$@\" 2>&1; echo \"exit $?\"" $<TARGET_FILE:btdmp> ${ARGN})
    set_tests_properties("sim: btdmp sim rejects ${what}" PROPERTIES
                         PASS_REGULAR_EXPRESSION "^btdmp: error: ${message}[^\n]*\nexit 1\n$")
  endfunction()
  btdmp_add_sim_error_test("a missing model" "/nonexistent.json" /nonexistent.json --scenario O1)
  btdmp_add_sim_error_test("an unknown scenario" "unknown scenario 'O4'" x.json --scenario O4)
  btdmp_add_sim_error_test("a malformed disturbance" "bad --disturb 'OBS@soon'"
                           x.json --scenario O1 --disturb OBS@soon)
  # An explicit --end-hold is checked (the default, from the model and profile, is not given).
  btdmp_add_sim_error_test("an end hold above 10 s" "--end-hold must be between 0 and 10 s"
                           x.json --scenario O1 --end-hold 11)
  include(${CMAKE_CURRENT_SOURCE_DIR}/sim/experiments.cmake)  # btdmp experiments: Tables 1, 2; bad input
endif()
include(${CMAKE_CURRENT_SOURCE_DIR}/canvm/canvm.cmake)  # SocketCAN tests in a QEMU-booted kernel (label can)
btdmp_add_test_suite(cortex_m4_tests cortex-m4 btdmp::runtime_f32 btdmp_reference_model_f32
                     PREFIX "cortex-m4")  # bxCAN vs a simulated register block; node status
