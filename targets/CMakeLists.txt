# Targets: the hand-written reference model and the host-sim glue; linux/ (SocketCAN daemon) and
# cortex-m4/ (firmware) come with the CAN work.

# The reference model: hand-written tables (a Fallback of 3 Sequences over 7-D pose DMPs) that
# the runtime tests, the benchmarks and the instruction counts run, one per runtime variant.
foreach(variant f64 f32)
  add_library(btdmp_reference_model_${variant} STATIC reference/reference_model.cpp)
  target_include_directories(btdmp_reference_model_${variant} PUBLIC
                             $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/reference>)
  target_link_libraries(btdmp_reference_model_${variant} PUBLIC btdmp::runtime_${variant}
                        PRIVATE btdmp_warnings)
  target_compile_options(btdmp_reference_model_${variant} PRIVATE -fno-exceptions -fno-rtti)
endforeach()
if(BTDMP_REAL STREQUAL "float")
  add_library(btdmp_reference_model ALIAS btdmp_reference_model_f32)
else()
  add_library(btdmp_reference_model ALIAS btdmp_reference_model_f64)
endif()

add_executable(run_reference host-sim/run_reference.cpp)
target_link_libraries(run_reference PRIVATE btdmp_reference_model btdmp_warnings)
if(BTDMP_BUILD_TESTS)
  # The reference scene ends with the root's Success (run_reference exits 1 otherwise).
  add_test(NAME "host-sim: the reference model's scripted scene ends in Success" COMMAND run_reference)
endif()

if(CMAKE_SYSTEM_NAME STREQUAL "Linux" AND NOT CMAKE_CROSSCOMPILING)  # the SocketCAN controller
  add_subdirectory(linux)
endif()
if(BTDMP_BUILD_FIRMWARE)
  add_subdirectory(cortex-m4)  # firmware: cross build, or its QEMU tests from a host build
endif()
