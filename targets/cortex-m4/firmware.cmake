# The cross build of the firmware (included from CMakeLists.txt when CMAKE_CROSSCOMPILING).
set(BTDMP_FIRMWARE_BOARD "mps2-an386" CACHE STRING "Board: stm32f446re (bxCAN) or mps2-an386 (QEMU, SLCAN over UART0)")
set_property(CACHE BTDMP_FIRMWARE_BOARD PROPERTY STRINGS stm32f446re mps2-an386)
set(BTDMP_FIRMWARE_MODEL "${PROJECT_SOURCE_DIR}/tests/codegen/data/base_model.json" CACHE FILEPATH
    "model.json whose generated tables firmware.elf runs")
# The trace is for a debugger to read (nothing sends it over the bus): none by default. A tick of
# the learned scoop tree pushes 2-18 events, up to 27 at a switch, so 16 events hold about one
# tick, and each costs RAM (8 B) and its push in the cycle (docs/porting.md has the cost).
set(BTDMP_FIRMWARE_TRACE 0 CACHE STRING "Trace ring-buffer events on the target (8 bytes each)")
set(BTDMP_FIRMWARE_REPLAY "" CACHE FILEPATH
    "Optional: recorded inputs as C++ (tools/size-report makes it) for selftest_replay.elf")
# The controller's watchdog and end hold: btdmp sim's defaults for the ideal sensor profile (a
# 15 Hz camera: 66,666 us; 100 ms end hold), so that an armsim episode runs the same controller.
set(BTDMP_FIRMWARE_WATCHDOG_US 66666 CACHE STRING "rt::Config::watchdog_us")
set(BTDMP_FIRMWARE_END_HOLD_US 100000 CACHE STRING "rt::Config::end_hold_us")
set(BTDMP_FIRMWARE_PACING "sync" CACHE STRING "Control loop pacing: sync (SYNC frames) or systick (1 kHz)")
set_property(CACHE BTDMP_FIRMWARE_PACING PROPERTY STRINGS sync systick)
if(NOT BTDMP_FIRMWARE_BOARD MATCHES "^(stm32f446re|mps2-an386)$")
  message(FATAL_ERROR "BTDMP_FIRMWARE_BOARD must be stm32f446re or mps2-an386, not '${BTDMP_FIRMWARE_BOARD}'")
endif()
if(NOT BTDMP_FIRMWARE_PACING MATCHES "^(sync|systick)$")
  message(FATAL_ERROR "BTDMP_FIRMWARE_PACING must be sync or systick, not '${BTDMP_FIRMWARE_PACING}'")
endif()
if(NOT BTDMP_CODEGEN_EXECUTABLE)
  message(FATAL_ERROR "cortex-m4: a cross build cannot run a target btdmp-codegen; set "
                      "BTDMP_CODEGEN_EXECUTABLE to a host one (tools/build build, then "
                      "build/codegen/btdmp-codegen: the presets' default)")
endif()
if(NOT EXISTS "${BTDMP_CODEGEN_EXECUTABLE}")
  message(FATAL_ERROR "cortex-m4: BTDMP_CODEGEN_EXECUTABLE '${BTDMP_CODEGEN_EXECUTABLE}' does "
                      "not exist (build the host tools first: tools/build build)")
endif()

# run_reference is a host program; the cross build has no use for it.
set_target_properties(run_reference PROPERTIES EXCLUDE_FROM_ALL ON)

set(fw_dir ${CMAKE_CURRENT_LIST_DIR})
set(fw_check ${fw_dir}/check-firmware.sh)
# fw_period_us: the board's control period, 1e6 / kBoardCycleHz of src/board_*.cpp (500 Hz on
# both: classic CAN's rate on bxCAN, and QEMU's SLCAN link, docs/porting.md), which the generated
# DMP start constants are for (docs/codegen.md): change the two together.
if(BTDMP_FIRMWARE_BOARD STREQUAL "stm32f446re")
  set(fw_ld ${fw_dir}/boards/stm32f446re.ld)
  set(fw_board_sources src/board_stm32f446.cpp src/bxcan_port.cpp src/systick.cpp)
  set(fw_period_us 2000)
else()
  set(fw_ld ${fw_dir}/boards/mps2-an386.ld)
  set(fw_board_sources src/board_mps2.cpp src/slcan_port.cpp src/systick.cpp)
  set(fw_period_us 2000)
endif()

# Startup and the cycle marks: every ELF's base.
add_library(btdmp_fw_base OBJECT src/startup.cpp src/cycle_meter.cpp)
target_include_directories(btdmp_fw_base PUBLIC ${fw_dir}/src)
target_link_libraries(btdmp_fw_base PRIVATE btdmp_warnings)

# btdmp_fw_link(<target>): the board's linker script, a map file, the post-link check.
function(btdmp_fw_link target)
  cmake_parse_arguments(PARSE_ARGV 1 arg "SETUP_USES_DOUBLE" "" "")
  set(check_flags "")
  if(arg_SETUP_USES_DOUBLE)
    set(check_flags --setup-uses-double)
  endif()
  set_target_properties(${target} PROPERTIES SUFFIX ".elf")
  target_link_libraries(${target} PRIVATE btdmp_fw_base btdmp_warnings)
  target_link_options(${target} PRIVATE -T${fw_ld} -L${fw_dir}/boards
                      -Wl,-Map=$<TARGET_FILE_DIR:${target}>/${target}.map)
  set_property(TARGET ${target} APPEND PROPERTY LINK_DEPENDS ${fw_ld} ${fw_dir}/boards/sections.ld)
  add_custom_command(TARGET ${target} POST_BUILD
    COMMAND ${fw_check} ${check_flags} ${CMAKE_NM} $<TARGET_FILE:${target}>
    COMMENT "Checking ${target}.elf: no heap, exceptions, RTTI, soft double or 64-bit division"
    VERBATIM)
endfunction()

# btdmp_fw_firmware(<target> <model.json>): the controller firmware for one model.
function(btdmp_fw_firmware target model)
  add_executable(${target} src/firmware.cpp ${fw_board_sources})
  btdmp_add_model(${target} NAME fw MODEL ${model} REAL float TRACE ${BTDMP_FIRMWARE_TRACE}
                  PERIOD_US ${fw_period_us} OUT_DIR ${CMAKE_CURRENT_BINARY_DIR}/btdmp_models/${target})
  target_compile_definitions(${target} PRIVATE
                             BTDMP_FW_WATCHDOG_US=${BTDMP_FIRMWARE_WATCHDOG_US}u
                             BTDMP_FW_END_HOLD_US=${BTDMP_FIRMWARE_END_HOLD_US}u)
  if(BTDMP_FIRMWARE_PACING STREQUAL "systick")
    target_compile_definitions(${target} PRIVATE BTDMP_FW_PACING_SYSTICK)
  endif()
  btdmp_fw_link(${target})
endfunction()

btdmp_fw_firmware(firmware ${BTDMP_FIRMWARE_MODEL})
# More images from one build (the runtime is compiled once): "name=model.json,name=..." gives
# firmware_<name>.elf each (the host build's QEMU episodes use it).
set(BTDMP_FIRMWARE_EXTRA_MODELS "" CACHE STRING "Extra firmware images: name=model.json,...")
string(REPLACE "," ";" fw_extra "${BTDMP_FIRMWARE_EXTRA_MODELS}")
foreach(entry IN LISTS fw_extra)
  if(NOT entry MATCHES "^([a-z0-9_]+)=(.+)$")
    message(FATAL_ERROR "BTDMP_FIRMWARE_EXTRA_MODELS: '${entry}' is not name=model.json")
  endif()
  btdmp_fw_firmware(firmware_${CMAKE_MATCH_1} ${CMAKE_MATCH_2})
endforeach()

if(BTDMP_FIRMWARE_BOARD STREQUAL "mps2-an386")
  # The fault path: the same firmware, faulting on purpose after its first poll.
  btdmp_fw_firmware(firmware_fault_test ${BTDMP_FIRMWARE_MODEL})
  target_compile_definitions(firmware_fault_test PRIVATE BTDMP_FW_INJECT_FAULT)
  add_executable(selftest_reference src/selftest_reference.cpp src/semihost.cpp)
  target_link_libraries(selftest_reference PRIVATE btdmp_reference_model_f32)
  btdmp_fw_link(selftest_reference SETUP_USES_DOUBLE)
  if(BTDMP_FIRMWARE_REPLAY)
    add_executable(selftest_replay src/selftest_replay.cpp src/semihost.cpp ${BTDMP_FIRMWARE_REPLAY})
    # The recordings are of the host simulator at 1 kHz.
    btdmp_add_model(selftest_replay NAME fw MODEL ${BTDMP_FIRMWARE_MODEL} REAL float
                    TRACE ${BTDMP_FIRMWARE_TRACE} PERIOD_US 1000 OUT_DIR ${CMAKE_CURRENT_BINARY_DIR}/replay_model)
    btdmp_fw_link(selftest_replay)
  endif()
endif()

if(BTDMP_FIRMWARE_BOARD STREQUAL "stm32f446re")
  # NUCLEO-F446RE over its ST-LINK/V2-1 (openocd's board file); not run by any test.
  find_program(BTDMP_OPENOCD openocd)
  if(BTDMP_OPENOCD)
    add_custom_target(flash
      COMMAND ${BTDMP_OPENOCD} -f board/st_nucleo_f4.cfg
              -c "program $<TARGET_FILE:firmware> verify reset exit"
      DEPENDS firmware
      COMMENT "Flashing firmware.elf to a NUCLEO-F446RE with openocd"
      VERBATIM)
  else()
    add_custom_target(flash
      COMMAND ${CMAKE_COMMAND} -E echo "flash: openocd not found (apt-get install openocd)"
      COMMAND ${CMAKE_COMMAND} -E false
      VERBATIM)
  endif()
endif()
