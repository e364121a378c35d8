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
  INSTALL_COMMAND ""
  BUILD_ALWAYS ON)
# btdmp_codegen is defined later (codegen/ comes after targets/): a plain target dependency.
add_dependencies(btdmp_firmware_qemu btdmp_codegen)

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
set_tests_properties("cortex-m4: the reference scene on the M4F in QEMU ends in Success, actions in order"
                     PROPERTIES TIMEOUT 120 PASS_REGULAR_EXPRESSION "selftest: pass")
