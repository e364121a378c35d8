# libFuzzer targets (tools/fuzz builds and runs them in their own Clang build tree). They compile
# the sources they exercise directly (instrumented for coverage), so that they do not depend on
# the rest of the learner; the runtime's are its one list, BTDMP_RUNTIME_SOURCE_PATHS.
option(BTDMP_FUZZ "Build the libFuzzer targets (needs Clang)" OFF)
if(NOT BTDMP_FUZZ)
  return()
endif()
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(WARNING "BTDMP_FUZZ needs Clang (-DCMAKE_CXX_COMPILER=clang++-14); fuzz targets skipped")
  return()
endif()

set(fuzz_flags -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)

# fuzz/demo_csv: the demonstration CSV reader, trajectory split, fit and rollout.
add_executable(fuzz_demo_csv demo_csv.cpp
  ${PROJECT_SOURCE_DIR}/offline/src/demo.cpp
  ${PROJECT_SOURCE_DIR}/offline/src/resample.cpp
  ${PROJECT_SOURCE_DIR}/offline/src/dmp_fit.cpp
  ${BTDMP_RUNTIME_SOURCE_PATHS})
set_target_properties(fuzz_demo_csv PROPERTIES OUTPUT_NAME demo_csv)
target_include_directories(fuzz_demo_csv PRIVATE
  ${PROJECT_SOURCE_DIR}/offline/include ${PROJECT_SOURCE_DIR}/runtime/include)
target_link_libraries(fuzz_demo_csv PRIVATE Eigen3::Eigen btdmp_warnings)
target_compile_options(fuzz_demo_csv PRIVATE ${fuzz_flags})
target_link_options(fuzz_demo_csv PRIVATE ${fuzz_flags})

# fuzz/bt_import and fuzz/model_json: the BT.CPP v4 XML importer, and model.json loading with code
# generation (codegen issue). Seeds: fuzz/seeds/<target> and tests/codegen/bad_xml, bad_model.
find_package(tinyxml2 REQUIRED)
set(fuzz_codegen_sources
  ${PROJECT_SOURCE_DIR}/codegen/src/flatten.cpp
  ${PROJECT_SOURCE_DIR}/codegen/src/write_tables.cpp
  ${PROJECT_SOURCE_DIR}/codegen/src/bt_import.cpp
  ${PROJECT_SOURCE_DIR}/offline/src/model.cpp
  ${PROJECT_SOURCE_DIR}/offline/src/bt_tree.cpp
  ${PROJECT_SOURCE_DIR}/codegen/src/bt_export.cpp
  ${BTDMP_RUNTIME_SOURCE_PATHS})
foreach(target bt_import model_json)
  add_executable(fuzz_${target} fuzz_${target}.cpp ${fuzz_codegen_sources})
  set_target_properties(fuzz_${target} PROPERTIES OUTPUT_NAME ${target})
  target_include_directories(fuzz_${target} PRIVATE ${PROJECT_SOURCE_DIR}/codegen/include
    ${PROJECT_SOURCE_DIR}/offline/include ${PROJECT_SOURCE_DIR}/runtime/include)
  target_compile_definitions(fuzz_${target} PRIVATE
    BTDMP_FUZZ_DATA="${PROJECT_SOURCE_DIR}/tests/codegen/data")
  target_link_libraries(fuzz_${target} PRIVATE Eigen3::Eigen nlohmann_json::nlohmann_json
                                               tinyxml2::tinyxml2 btdmp_warnings)
  target_compile_options(fuzz_${target} PRIVATE ${fuzz_flags})
  target_link_options(fuzz_${target} PRIVATE ${fuzz_flags})
endforeach()
