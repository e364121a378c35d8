# The embedded runtime: no heap, no exceptions, no RTTI, nothing but the C++ freestanding-friendly
# subset (docs/design.md). Two variants from one definition, btdmp::runtime_f64 (double, host) and
# btdmp::runtime_f32 (float, the Cortex-M4F's FPU); btdmp::runtime is the one BTDMP_REAL names.
# cmake/check-runtime-symbols.sh checks each variant's objects for heap, exception and RTTI
# symbols after every build (and again as a test).
set(BTDMP_RUNTIME_SOURCES
  src/model.cpp
  src/bt.cpp
  src/dmp.cpp
  src/dmp_basis.cpp
  src/dmp_transition.cpp
  src/dmp_so3.cpp
  src/safety.cpp
  src/controller.cpp
  src/debounce.cpp
  src/can_codec.cpp
  src/can_e2e.cpp
  src/can_node.cpp
  src/slcan.cpp
)
# The same list with absolute paths, for the builds of the runtime outside these two targets (the
# Cortex-M4F codegen test's arm-none-eabi build, the fuzz targets' instrumented build).
list(TRANSFORM BTDMP_RUNTIME_SOURCES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/
     OUTPUT_VARIABLE btdmp_runtime_source_paths)
set(BTDMP_RUNTIME_SOURCE_PATHS "${btdmp_runtime_source_paths}" CACHE INTERNAL
    "the runtime's sources, absolute: the one list every build of the runtime compiles")
file(GLOB_RECURSE btdmp_runtime_headers CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/include/btdmp/rt/*.hpp)
set(BTDMP_SYMBOL_CHECK ${CMAKE_CURRENT_LIST_DIR}/../cmake/check-runtime-symbols.sh
    CACHE INTERNAL "the runtime's symbol gate")

# btdmp_add_runtime(<target> double|float): one variant of the runtime library.
function(btdmp_add_runtime target real)
  add_library(${target} STATIC ${BTDMP_RUNTIME_SOURCES})
  target_sources(${target} PUBLIC FILE_SET HEADERS BASE_DIRS include FILES ${btdmp_runtime_headers})
  target_compile_features(${target} PUBLIC cxx_std_20)
  if(real STREQUAL "float")
    target_compile_definitions(${target} PUBLIC BTDMP_REAL_FLOAT)
  endif()
  target_compile_options(${target} PRIVATE -fno-exceptions -fno-rtti -Wdouble-promotion)
  target_link_libraries(${target} PRIVATE $<BUILD_INTERFACE:btdmp_warnings>)
  if(NOT BTDMP_SANITIZE)  # the sanitizers' runtimes reference the heap by design
    add_custom_command(TARGET ${target} POST_BUILD
      COMMAND ${BTDMP_SYMBOL_CHECK} ${CMAKE_NM} $<TARGET_FILE:${target}>
      COMMENT "Checking ${target} for heap, exception and RTTI symbols"
      VERBATIM)
  endif()
endfunction()

btdmp_add_runtime(btdmp_runtime_f64 double)
btdmp_add_runtime(btdmp_runtime_f32 float)
add_library(btdmp::runtime_f64 ALIAS btdmp_runtime_f64)
add_library(btdmp::runtime_f32 ALIAS btdmp_runtime_f32)

add_library(btdmp_runtime INTERFACE)
if(BTDMP_REAL STREQUAL "float")
  target_link_libraries(btdmp_runtime INTERFACE btdmp_runtime_f32)
else()
  target_link_libraries(btdmp_runtime INTERFACE btdmp_runtime_f64)
endif()
add_library(btdmp::runtime ALIAS btdmp_runtime)
