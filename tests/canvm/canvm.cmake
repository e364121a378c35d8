# SocketCAN tests on a real Linux kernel: each test boots a Debian kernel under QEMU (TCG) with
# tools/canvm/run and runs one script of this folder inside it (docs/can.md, "Testing on a real
# kernel"). Label `can`. Each VM is one vCPU thread and there is no lock between the tests:
# `ctest -j2` runs two VMs at once, one per core. Every test runs by default.
#
# Missing QEMU or kernel is a failing test, not a skip: a CI job that shows green without having
# booted a single VM would hide that the CAN path is untested. Configure with
# -DBTDMP_CAN_VM_TESTS=OFF to leave the tests out on purpose; a runtime-only build (the quick
# check of the embedded library) leaves them out by default.
option(BTDMP_CAN_VM_TESTS "Register the CAN tests that boot a Linux kernel under QEMU"
       ${BTDMP_BUILD_TOOLS})

# The fault-injection bridge the VM tests run between vcan0 and vcan1 (a plain host build: the
# host has <linux/can.h> even where its kernel has no CAN).
add_executable(can_bridge ${CMAKE_CURRENT_LIST_DIR}/can_bridge.cpp)
target_link_libraries(can_bridge PRIVATE btdmp_warnings)

if(NOT BTDMP_CAN_VM_TESTS)
  return()
endif()

set(canvm_run ${PROJECT_SOURCE_DIR}/tools/canvm/run)
set(canvm_dir ${CMAKE_CURRENT_LIST_DIR})
set(canvm_out ${CMAKE_CURRENT_BINARY_DIR}/canvm)  # each test's /out, kept for inspection
find_program(BTDMP_QEMU_X86 qemu-system-x86_64)
file(GLOB canvm_kernels /boot/vmlinuz-*-amd64)

if(NOT BTDMP_QEMU_X86 OR NOT canvm_kernels)
  add_test(NAME "can(vm): qemu-system-x86_64 and a Debian amd64 kernel are installed"
           COMMAND sh -c "echo 'qemu-system-x86_64 or /boot/vmlinuz-*-amd64 missing: run tools/setup, then cmake again' >&2; exit 1")
  set_tests_properties("can(vm): qemu-system-x86_64 and a Debian amd64 kernel are installed"
                       PROPERTIES LABELS can)
  return()
endif()

# canvm_add_test(NAME SCRIPT [KVASER] [TIMEOUT s] [ENV NAME=VALUE...] [FILES file...]
#                [EXPECT_EXIT code] [PASS_REGEX re] [FIXTURES fixture] [COST s] [HOST_CHECK cmd...])
# runs SCRIPT in a VM; the test passes when the script exits 0 (or EXPECT_EXIT) and then, with
# HOST_CHECK, the command (with the test's out directory as its last argument and ENV in its
# environment) exits 0: judging what the VM left needs no kernel, so it runs on the host.
# COST (the expected seconds) lets ctest -j start the longest tests first on a fresh build tree.
function(canvm_add_test name script)
  cmake_parse_arguments(PARSE_ARGV 2 arg "KVASER" "TIMEOUT;EXPECT_EXIT;PASS_REGEX;FIXTURES;COST"
                        "ENV;FILES;HOST_CHECK")
  if(NOT arg_TIMEOUT)
    set(arg_TIMEOUT 90)
  endif()
  string(MAKE_C_IDENTIFIER "${name}" id)
  set(out ${canvm_out}/${id})
  set(options --timeout ${arg_TIMEOUT} --out ${out})
  if(arg_KVASER)
    list(APPEND options --kvaser)
  endif()
  foreach(e IN LISTS arg_ENV)
    list(APPEND options --env ${e})
  endforeach()
  set(test_name "can(vm): ${name}")
  # The out directory is emptied first so that a check never reads a previous run's log.
  set(command sh -c "rm -rf \"$1\" && shift && exec \"$@\"" canvm ${out}
      ${canvm_run} ${options} ${canvm_dir}/${script} ${arg_FILES})
  if(arg_HOST_CHECK)
    list(JOIN arg_HOST_CHECK "\" \"" check)
    set(command sh -c "\"$@\" || exit\nexec \"${check}\" \"${out}\"" canvm ${command})
  endif()
  if(DEFINED arg_EXPECT_EXIT)
    # Newlines, not semicolons, separate the commands: CMake would split the list at a ';'.
    set(command sh -c "\"$@\"\nrc=$?\necho \"canvm exit $rc\"\n[ $rc = ${arg_EXPECT_EXIT} ]" canvm
        ${command})
  endif()
  add_test(NAME "${test_name}" COMMAND ${command})
  # The ctest timeout stays above the VM's own, so the runner reports why it stopped.
  math(EXPR ctest_timeout "${arg_TIMEOUT} + 30")
  # The runner's cache (base initramfs, uncompressed kernel) in the build tree, not in $HOME.
  set_tests_properties("${test_name}" PROPERTIES LABELS can TIMEOUT ${ctest_timeout}
                       ENVIRONMENT "CANVM_CACHE=${PROJECT_BINARY_DIR}/canvm-cache")
  if(arg_HOST_CHECK AND arg_ENV)
    set_property(TEST "${test_name}" APPEND PROPERTY ENVIRONMENT ${arg_ENV})
  endif()
  if(arg_COST)
    set_tests_properties("${test_name}" PROPERTIES COST ${arg_COST})
  endif()
  if(arg_FIXTURES)
    set_tests_properties("${test_name}" PROPERTIES FIXTURES_REQUIRED ${arg_FIXTURES})
  endif()
  if(arg_PASS_REGEX)
    set_tests_properties("${test_name}" PROPERTIES PASS_REGULAR_EXPRESSION "${arg_PASS_REGEX}")
  endif()
endfunction()

# The runner itself: exit codes and failure reports.
canvm_add_test("the runner returns the script's exit code" exit_code.sh TIMEOUT 60
               EXPECT_EXIT 7)
canvm_add_test("the runner stops a hung VM at its timeout and says so" hang.sh TIMEOUT 10
               EXPECT_EXIT 3 PASS_REGEX "canvm: the VM timed out after 10 s[^\n]*\ncanvm exit 3")
canvm_add_test("the runner reports a guest kernel panic" panic.sh TIMEOUT 60
               EXPECT_EXIT 3 PASS_REGEX "canvm: the guest kernel panicked[^\n]*\ncanvm exit 3")
canvm_add_test("the runner fails a VM that stops without the exit marker" no_marker.sh TIMEOUT 60
               EXPECT_EXIT 3 PASS_REGEX "without the script's exit marker[^\n]*\ncanvm exit 3")
# The kernel's CAN stack, with can-utils only.
canvm_add_test("vcan0 carries CAN FD and classic frames byte for byte" vcan_roundtrip.sh)
canvm_add_test("two kvaser_pci cards at 1 Mbit/s carry frames can0 -> can1" kvaser.sh KVASER)
# The fault-injection bridge, each rule against frames written out by hand.
canvm_add_test("can_bridge forwards both ways and drops, corrupts, replays, shortens as told"
               bridge.sh TIMEOUT 150
               FILES $<TARGET_FILE:can_bridge> ${canvm_dir}/receivers.sh=/data/receivers.sh)

# The project's own binaries from here on: the models they run, learned on the host from the
# committed demonstrations as tools/demo does (about a second).
if(NOT TARGET btdmp)
  return()
endif()
set(canvm_models ${canvm_out}/models)
add_test(NAME "can(vm): learn the episode models"
         COMMAND sh -c "set -e
mkdir -p \"$1\"
for s in O1 O2 O3; do \"$0\" learn \"$2/$s.csv\" --out \"$1/$s.json\" >/dev/null; done
\"$0\" merge \"$1/O1.json\" \"$1/O2.json\" \"$1/O3.json\" --out \"$1/combined.json\" >/dev/null
\"$0\" sim \"$1/O1.json\" --scenario O1 --trials 1 --seed 1 | grep 'successes; tracking error' | sed 's/; [0-9]* ms CPU per trial//' >\"$1/O1-sim.txt\""
                 $<TARGET_FILE:btdmp> ${canvm_models} ${PROJECT_SOURCE_DIR}/tools/demos)
set_tests_properties("can(vm): learn the episode models" PROPERTIES LABELS can
                     FIXTURES_SETUP canvm_models)
canvm_add_test("btdmp (dynamically linked) runs in the guest as on the host" btdmp_sim.sh
               FIXTURES canvm_models
               FILES $<TARGET_FILE:btdmp> ${canvm_models}/O1.json=/data/model.json
                     ${canvm_models}/O1-sim.txt=/data/expected.txt)

# Episodes and fault tests: btdmp-controller and btdmp armsim as two processes in the guest
# (episode.sh documents the checks). They switch on when the Linux target is merged.
if(NOT TARGET btdmp-controller)
  return()
endif()
set(canvm_bins $<TARGET_FILE:btdmp> $<TARGET_FILE:btdmp-controller> $<TARGET_FILE:can_bridge>)
# The episodes are paced by SYNC (bus time), so load only stretches them: 60-130 s of wall time
# each under TCG on a loaded 2-core machine (two timed out at 120 s while four builds shared it).
# The VM's timeout is a hang guard, not a pace: 300 s.
function(canvm_add_episode name model)
  canvm_add_test("${name}" episode.sh TIMEOUT 300 FIXTURES canvm_models COST 50
                 FILES ${canvm_bins} ${canvm_dir}/receivers.sh=/data/receivers.sh
                       ${canvm_models}/${model}.json=/data/model.json
                 HOST_CHECK ${canvm_dir}/episode_check.sh $<TARGET_FILE:btdmp>
                            ${canvm_models}/${model}.json ${ARGN})
endfunction()
foreach(s O1 O2 O3)
  canvm_add_episode("episode ${s} on vcan0 (CAN FD, SYNC): succeeds, log clean" ${s}
                    ENV SCENARIO=${s})
endforeach()
canvm_add_episode("episode combined model, O1 with S1-occupied@1.0 (Table 2): succeeds, log clean"
                  combined ENV SCENARIO=O1 DISTURB=S1-occupied@1.0 COST 70)
canvm_add_episode("episode O1 through two kvaser_pci cards (classic CAN, 1 Mbit/s)" O1 KVASER
                  ENV SCENARIO=O1 BUS=classic CTRL_IF=can0 ARM_IF=can1)
# Faults between the two processes (can_bridge vcan0 <-> vcan1, the bridge's clock starting at
# the Start command 0x181 and counting 1 ms per SYNC: bus time; FeedbackFd is 0x302), each its
# own test. Under 10 % loss a lost SYNC or setpoint costs armsim its setpoint timeout of wall
# time: 5 ms, not the default 2 s (which the controller's 1 s SYNC timeout would take for a lost
# bus master); the median answer under TCG is 0.3 ms, and one later than 5 ms is a lost cycle,
# which is what the test injects anyway. The loss starts with the first cycle after Start
# (@1: armsim's Start has no retry, a lost Start or answer would be a refusal), and the answer
# to Start keeps its own 2 s (--start-timeout-ms).
function(canvm_add_fault name)
  canvm_add_episode("fault: ${name}" O1 ENV SCENARIO=O1 FAULT=1 ${ARGN})
endfunction()
canvm_add_fault("10 % random frame loss (under the watchdog: succeeds without reset)"
                "BRIDGE=--seed 1 --clock-from 0x181 --sync-clock-us 1000 --rule drop:any:0.1@1+1000000"
                EXPECT_EMCY=any "ARMSIM_ARGS=--setpoint-timeout-ms 5 --start-timeout-ms 2000"
                COST 90)
canvm_add_fault("20 ms feedback blackout at 2 s: holds at the watchdog, succeeds after reset"
                "BRIDGE=--clock-from 0x181 --sync-clock-us 1000 --rule drop:0x302@2000+20" ARMSIM_ARGS=--reset-faults)
canvm_add_fault("corrupted feedback CRCs for 100 ms: holds, succeeds after reset"
                "BRIDGE=--clock-from 0x181 --sync-clock-us 1000 --rule corrupt:0x302@2000+100" ARMSIM_ARGS=--reset-faults)
canvm_add_fault("stale, replayed feedback alive counters for 100 ms: holds, succeeds after reset"
                "BRIDGE=--clock-from 0x181 --sync-clock-us 1000 --rule replay:0x302@2000+100" ARMSIM_ARGS=--reset-faults)
canvm_add_fault("wrong feedback lengths for 100 ms: holds, succeeds after reset"
                "BRIDGE=--clock-from 0x181 --sync-clock-us 1000 --rule length:0x302@2000+100" ARMSIM_ARGS=--reset-faults)
# The flood: cangen bursts of 5 frames every millisecond (one wake-up per burst, not per frame:
# under TCG the wake-ups, not the frames, were what cost), 5000 frames/s as the 0.2 ms gap before.
canvm_add_fault("a flood of an unknown id (0x010), 5 frames every 1 ms"
                "FLOOD=-I 010 -L 8 -D r -g 1 -c 5" EXPECT_EMCY=any COST 90)
canvm_add_fault("the controller's interface down for 50 ms at 3 s (bus time): holds, succeeds after reset"
                "BRIDGE=--seed 1" "UPDOWN=3000 0.05" LOG_IF=vcan1 ARM_IF=vcan1
                ARMSIM_ARGS=--reset-faults)
