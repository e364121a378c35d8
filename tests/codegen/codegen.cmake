# Codegen tests beyond the Catch2 sources (included from tests/CMakeLists.txt, after
# btdmp_add_test_suite(codegen_tests ...)):
#   - the test model, learned in the build from a synthetic demo, compiled into codegen_tests
#     with btdmp_add_model (so the suite runs the real generated tables);
#   - a float build of the same tables and of the runtime (float_driver), which the equivalence
#     test runs;
#   - the generated tables and the runtime compiled for Cortex-M4F when arm-none-eabi-g++ exists;
#   - the install + find_package(btdmp) consumer test (tests/package).
set(codegen_dir ${CMAKE_CURRENT_BINARY_DIR}/codegen)
set(codegen_model ${codegen_dir}/eq_model.json)

add_executable(codegen_make_test_model codegen/support/make_test_model.cpp)
target_link_libraries(codegen_make_test_model PRIVATE btdmp::extras btdmp_warnings)
add_custom_command(
  OUTPUT ${codegen_model}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${codegen_dir}
  COMMAND codegen_make_test_model ${codegen_model}
  DEPENDS codegen_make_test_model
  COMMENT "Learning the codegen test model from a synthetic demo"
  VERBATIM)

btdmp_add_model(codegen_tests NAME eq MODEL ${codegen_model})
target_include_directories(codegen_tests PRIVATE codegen/support)
target_compile_definitions(codegen_tests PRIVATE
  BTDMP_CODEGEN_TEST_MODEL="${codegen_model}"
  BTDMP_CODEGEN_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/codegen"
  BTDMP_CODEGEN_SCRATCH="${codegen_dir}/scratch"
  # test_identifiers.cpp compiles a generated header with the build's compiler.
  BTDMP_CODEGEN_CXX="${CMAKE_CXX_COMPILER}"
  BTDMP_CODEGEN_RUNTIME_INCLUDE="${PROJECT_SOURCE_DIR}/runtime/include")
set(codegen_generated ${CMAKE_CURRENT_BINARY_DIR}/btdmp_models/eq)

# The float build: btdmp::runtime_f32 and the same generated .cpp (regenerated into a separate
# folder so that no two targets share one custom command).
if(BTDMP_REAL STREQUAL "double")
  set(float_dir ${codegen_dir}/float)
  add_custom_command(  # a stamp and byproducts, as btdmp_add_model does
    OUTPUT ${float_dir}/eq_model.stamp
    BYPRODUCTS ${float_dir}/eq_model.hpp ${float_dir}/eq_model.cpp
    COMMAND btdmp_codegen ${codegen_model} --name eq --out-dir ${float_dir} --quiet
    COMMAND ${CMAKE_COMMAND} -E touch ${float_dir}/eq_model.stamp
    DEPENDS ${codegen_model} btdmp_codegen
    COMMENT "btdmp-codegen: eq tables for the float driver"
    VERBATIM)
  add_executable(codegen_float_driver codegen/support/float_driver.cpp ${float_dir}/eq_model.cpp
                                      ${float_dir}/eq_model.stamp)
  target_include_directories(codegen_float_driver PRIVATE ${float_dir} codegen/support)
  target_compile_options(codegen_float_driver PRIVATE -fno-exceptions -fno-rtti)
  target_link_libraries(codegen_float_driver PRIVATE btdmp::runtime_f32 btdmp_warnings)
  add_dependencies(codegen_tests codegen_float_driver)
  target_compile_definitions(codegen_tests PRIVATE
    BTDMP_CODEGEN_FLOAT_DRIVER="$<TARGET_FILE:codegen_float_driver>")
endif()

find_program(BTDMP_ARM_CXX arm-none-eabi-g++)
if(BTDMP_ARM_CXX)
  add_test(NAME "codegen: generated tables and runtime build for Cortex-M4F (arm-none-eabi-g++)"
           COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/codegen/arm-build.sh ${BTDMP_ARM_CXX}
                   ${PROJECT_SOURCE_DIR}/runtime/include ${codegen_generated}
                   ${CMAKE_CURRENT_SOURCE_DIR}/codegen/support/arm_main.cpp
                   ${codegen_dir}/arm ${BTDMP_RUNTIME_SOURCE_PATHS})
else()
  message(STATUS "arm-none-eabi-g++ not found: the Cortex-M4F codegen test is skipped")
endif()

add_test(NAME "codegen: installed package builds and rebuilds a find_package(btdmp) consumer"
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/package/run-package-test.sh ${CMAKE_COMMAND}
                 ${PROJECT_BINARY_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/package/consumer
                 ${CMAKE_CURRENT_BINARY_DIR}/package-test)
set_tests_properties(
  "codegen: installed package builds and rebuilds a find_package(btdmp) consumer"
  PROPERTIES TIMEOUT 1800)

add_test(NAME "package: btdmp vendored with add_subdirectory builds the runtime alone"
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/package/run-subproject-test.sh ${CMAKE_COMMAND}
                 ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/package/subproject
                 ${CMAKE_CURRENT_BINARY_DIR}/subproject-test)
# btdmp-codegen rewrites only what changed, also when the build reruns it (the model touched).
add_test(NAME "codegen: btdmp-codegen rewrites no file whose tables did not change"
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/codegen/unchanged-test.sh
                 $<TARGET_FILE:btdmp_codegen> ${codegen_model} ${codegen_dir}/unchanged
                 ${CMAKE_COMMAND} ${PROJECT_BINARY_DIR} ${codegen_model} ${codegen_generated})
set_tests_properties("codegen: btdmp-codegen rewrites no file whose tables did not change"
                     PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE)
# btdmp-codegen's argument errors: one line naming the problem, exit code 1.
function(btdmp_add_codegen_error_test what message)
  add_test(NAME "codegen: btdmp-codegen rejects ${what}"
           COMMAND sh -c "\"$0\" \"$@\" 2>&1; echo \"exit $?\"" $<TARGET_FILE:btdmp_codegen> ${ARGN})
  set_tests_properties("codegen: btdmp-codegen rejects ${what}" PROPERTIES
                       PASS_REGULAR_EXPRESSION "^btdmp-codegen: error: ${message}[^\n]*\nexit 1\n$")
endfunction()
btdmp_add_codegen_error_test("no model" "the model.json argument is required")
btdmp_add_codegen_error_test("a missing model" "model '/nonexistent.json': no such file"
                             /nonexistent.json --name m --out-dir x)
btdmp_add_codegen_error_test("a missing --out-dir" "--out-dir is required" ${codegen_model} --name m)
btdmp_add_codegen_error_test("an unknown option" "unknown option '--bogus'" ${codegen_model} --bogus)
btdmp_add_codegen_error_test("a bad --real" "bad --real 'quad'" ${codegen_model} --name m
                             --out-dir x --real quad)
btdmp_add_codegen_error_test("a bad --trace" "bad --trace '70000'" ${codegen_model} --name m
                             --out-dir x --trace 70000)
