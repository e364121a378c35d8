find_package(Catch2 2 REQUIRED)
include(Catch)

# One Catch2 executable per module; every tests/<module>/test_*.cpp belongs to it.
add_library(btdmp_catch_main STATIC catch_main.cpp)
target_link_libraries(btdmp_catch_main PUBLIC Catch2::Catch2)

# Hand-written reference model (stands in for generated tables in runtime tests).
add_library(btdmp_reference_model STATIC support/reference_model.cpp)
target_include_directories(btdmp_reference_model PUBLIC support)
target_link_libraries(btdmp_reference_model PUBLIC btdmp::runtime PRIVATE btdmp_warnings)

function(btdmp_add_test_suite name folder)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/test_*.cpp)
  if(NOT sources)
    message(FATAL_ERROR "tests/${folder} holds no test_*.cpp")
  endif()
  add_executable(${name} ${sources})
  target_link_libraries(${name} PRIVATE btdmp_catch_main btdmp_warnings ${ARGN})
  catch_discover_tests(${name} TEST_PREFIX "${folder}: ")
endfunction()

btdmp_add_test_suite(runtime_tests runtime btdmp::runtime btdmp_reference_model)
# Its own executable: it replaces the global allocator to count what the runtime allocates
# (which the sanitizers' own allocator forbids).
if(NOT BTDMP_SANITIZE)
  btdmp_add_test_suite(alloc_tests alloc btdmp::runtime btdmp_reference_model)
endif()

add_test(NAME "runtime: objects reference no heap, exception or RTTI symbol"
         COMMAND ${CMAKE_SOURCE_DIR}/cmake/check-runtime-symbols.sh $<TARGET_FILE:btdmp_runtime>)
if(BTDMP_SANITIZE)
  set_tests_properties("runtime: objects reference no heap, exception or RTTI symbol"
                       PROPERTIES DISABLED TRUE)
endif()

if(NOT BTDMP_RUNTIME_ONLY)
  btdmp_add_test_suite(offline_tests offline btdmp::learn)
  btdmp_add_test_suite(codegen_tests codegen btdmp::gen)
  include(${CMAKE_CURRENT_SOURCE_DIR}/codegen/codegen.cmake)  # generated test tables, float and Cortex-M4F builds, package test
  btdmp_add_test_suite(plant_tests plant btdmp_plant)
endif()
