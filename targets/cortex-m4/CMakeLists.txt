# Cortex-M4F firmware (docs/porting.md). Two halves:
# - a cross build (cmake --preset cortex-m4 / cortex-m4-qemu; cmake/toolchains/cortex-m4.cmake)
#   builds firmware.elf for BTDMP_FIRMWARE_BOARD with the model BTDMP_FIRMWARE_MODEL names, and on
#   mps2-an386 the QEMU self-tests; every ELF passes check-firmware.sh after linking;
# - a host build with the tools builds the QEMU firmware as an external project (its tables made
#   by the in-tree btdmp-codegen) and registers the QEMU tests with ctest.
if(CMAKE_CROSSCOMPILING)
  include(${CMAKE_CURRENT_LIST_DIR}/firmware.cmake)
else()
  include(${CMAKE_CURRENT_LIST_DIR}/host.cmake)
endif()
