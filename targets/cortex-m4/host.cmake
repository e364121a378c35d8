# From a host build with the tools and tests: the QEMU firmware as an external cross build (its
# tables from this build's btdmp-codegen), and the ctests that run it in qemu-system-arm.
find_program(BTDMP_ARM_GXX arm-none-eabi-g++)
find_program(BTDMP_QEMU_ARM qemu-system-arm)
if(NOT (BTDMP_BUILD_TOOLS AND BTDMP_BUILD_TESTS))
  return()
endif()
if(NOT BTDMP_ARM_GXX OR NOT BTDMP_QEMU_ARM)
  message(STATUS "cortex-m4: arm-none-eabi-g++ or qemu-system-arm missing (tools/setup): "
                 "the QEMU firmware tests are skipped")
  return()
endif()
include(ExternalProject)
set(btdmp_fw_qemu_dir ${CMAKE_CURRENT_BINARY_DIR}/qemu)

# With btdmp armsim (tools/armsim): the single models O1-O3 and the combined model learned from
# tools/demos in this build, one firmware image each (firmware_o1.elf, ...), and one armsim
# episode per image in QEMU over SLCAN.
set(btdmp_fw_extra "")
set(btdmp_fw_armsim OFF)
if(EXISTS ${PROJECT_SOURCE_DIR}/tools/armsim)
  set(btdmp_fw_armsim ON)
  set(models_dir ${CMAKE_CURRENT_BINARY_DIR}/models)
  set(model_files "")
  foreach(op O1 O2 O3)
    string(TOLOWER ${op} name)
    add_custom_command(
      OUTPUT ${models_dir}/${op}.json
      COMMAND ${CMAKE_COMMAND} -E make_directory ${models_dir}
      COMMAND $<TARGET_FILE:btdmp> learn ${PROJECT_SOURCE_DIR}/tools/demos/${op}.csv
              --out ${models_dir}/${op}.json
      DEPENDS btdmp ${PROJECT_SOURCE_DIR}/tools/demos/${op}.csv
      COMMENT "Learning ${op} for the firmware episodes"
      VERBATIM)
    list(APPEND model_files ${models_dir}/${op}.json)
    string(APPEND btdmp_fw_extra "${name}=${models_dir}/${op}.json,")
  endforeach()
  add_custom_command(
    OUTPUT ${models_dir}/combined.json
    COMMAND $<TARGET_FILE:btdmp> merge ${model_files} --out ${models_dir}/combined.json
    DEPENDS btdmp ${model_files}
    COMMENT "Merging O1-O3 into the combined model for the firmware episodes"
    VERBATIM)
  string(APPEND btdmp_fw_extra "combined=${models_dir}/combined.json")
  add_custom_target(btdmp_firmware_models DEPENDS ${model_files} ${models_dir}/combined.json)
endif()
set(btdmp_fw_launcher "")
if(CMAKE_CXX_COMPILER_LAUNCHER)
  set(btdmp_fw_launcher -DCMAKE_CXX_COMPILER_LAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER})
endif()
# BUILD_ALWAYS: the sub-build's own dependency scan decides what is out of date.
ExternalProject_Add(btdmp_firmware_qemu
  SOURCE_DIR ${PROJECT_SOURCE_DIR}
  BINARY_DIR ${btdmp_fw_qemu_dir}
  CMAKE_ARGS --toolchain ${PROJECT_SOURCE_DIR}/cmake/toolchains/cortex-m4.cmake
             -DCMAKE_BUILD_TYPE=Release -DBTDMP_FIRMWARE_BOARD=mps2-an386
             -DBTDMP_CODEGEN_EXECUTABLE=$<TARGET_FILE:btdmp_codegen> ${btdmp_fw_launcher}
             -DBTDMP_FIRMWARE_EXTRA_MODELS=${btdmp_fw_extra}
  INSTALL_COMMAND ""
  BUILD_ALWAYS ON)
# btdmp_codegen is defined later (codegen/ comes after targets/): a plain target dependency.
add_dependencies(btdmp_firmware_qemu btdmp_codegen)
if(btdmp_fw_armsim)
  add_dependencies(btdmp_firmware_qemu btdmp_firmware_models)
  # btdmp_add_firmware_episode(<title> <image> <model> armsim args...): armsim's exit code (0 =
  # the trial succeeded as it judges it) is the test's. All four run by default, serially (armsim waits for each setpoint with a wall-time timeout):
  # about 2-3 minutes together (docs/porting.md).
  function(btdmp_add_firmware_episode title image model)
    add_test(NAME "cortex-m4: ${title}"
             COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/qemu-episode.sh ${BTDMP_QEMU_ARM}
                     ${btdmp_fw_qemu_dir}/targets/cortex-m4/${image}.elf $<TARGET_FILE:btdmp>
                     --model ${model} ${ARGN})
    set_tests_properties("cortex-m4: ${title}" PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE)
  endfunction()
  foreach(op O1 O2 O3)
    string(TOLOWER ${op} name)
    btdmp_add_firmware_episode("${op} on the M4F in QEMU against btdmp armsim over SLCAN"
                               firmware_${name} ${models_dir}/${op}.json --scenario ${op})
  endforeach()
  btdmp_add_firmware_episode("combined model, O1 + OBS -> O3 (Table 2) on the M4F in QEMU"
                             firmware_combined ${models_dir}/combined.json --scenario O1
                             --disturb OBS@1.5)
endif()

set(btdmp_qemu_args -M mps2-an386 -nographic -monitor none -serial none -icount shift=0
    -semihosting-config enable=on,target=native)
add_test(NAME "cortex-m4: the reference scene on the M4F in QEMU ends in Success, actions in order"
         COMMAND ${BTDMP_QEMU_ARM} ${btdmp_qemu_args}
                 -kernel ${btdmp_fw_qemu_dir}/targets/cortex-m4/selftest_reference.elf)
add_test(NAME "cortex-m4: firmware images pass the post-link symbol check"
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check-firmware.sh arm-none-eabi-nm
                 ${btdmp_fw_qemu_dir}/targets/cortex-m4/firmware.elf)
add_test(NAME "cortex-m4: the post-link check fails on soft double (the reference self-test without its exemption)"
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check-firmware.sh arm-none-eabi-nm
                 ${btdmp_fw_qemu_dir}/targets/cortex-m4/selftest_reference.elf)
add_test(NAME "cortex-m4: the post-link check fails when nm fails"
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check-firmware.sh false
                 ${btdmp_fw_qemu_dir}/targets/cortex-m4/firmware.elf)
set_tests_properties("cortex-m4: the post-link check fails on soft double (the reference self-test without its exemption)"
                     "cortex-m4: the post-link check fails when nm fails"
                     PROPERTIES WILL_FAIL TRUE)
# The fault handler's report on UART0 (SLCAN): the controller's EMCY, 0x080 + node 1, code
# 0xFF00 (device-specific, little endian), error register 0x01, fault 0x46
# (NodeFault::TargetFault), at cycle 0. QEMU keeps running the halted core: timeout ends it,
# the regular expression decides.
add_test(NAME "cortex-m4: a HardFault holds the node and reports TargetFault (EMCY) over SLCAN"
         COMMAND timeout 10 ${BTDMP_QEMU_ARM} -M mps2-an386 -nographic -monitor none
                 -serial stdio -kernel ${btdmp_fw_qemu_dir}/targets/cortex-m4/firmware_fault_test.elf)
set_tests_properties("cortex-m4: a HardFault holds the node and reports TargetFault (EMCY) over SLCAN"
                     PROPERTIES PASS_REGULAR_EXPRESSION "t081800FF014600000000\r" TIMEOUT 30)
set_tests_properties("cortex-m4: the reference scene on the M4F in QEMU ends in Success, actions in order"
                     PROPERTIES TIMEOUT 120 PASS_REGULAR_EXPRESSION "selftest: pass")
