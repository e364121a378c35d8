# btdmp_add_controller(<target> MODEL <model.json> [NAME <model name>] [REAL both|double|float])
#
# An executable <target>: btdmp-controller (docs/can.md, "The Linux controller") with the model
# linked in as generated tables (btdmp_add_model), which is what a user deploys: no JSON loader,
# no learner, storage sized by the generated capacity. It takes btdmp-controller's options except
# --model. NAME is the generated tables' name (default: <target> with '-' as '_').
include_guard(GLOBAL)
set(BTDMP_CONTROLLER_MAIN_IN ${CMAKE_CURRENT_LIST_DIR}/src/generated_main.cpp.in
    CACHE INTERNAL "btdmp_add_controller's main")

function(btdmp_add_controller target)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "MODEL;NAME;REAL" "")
  if(arg_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "btdmp_add_controller: unexpected arguments: ${arg_UNPARSED_ARGUMENTS}")
  endif()
  if(NOT arg_MODEL)
    message(FATAL_ERROR "btdmp_add_controller: MODEL <model.json> is required")
  endif()
  if(NOT arg_NAME)
    string(REPLACE "-" "_" arg_NAME ${target})
  endif()
  if(NOT arg_REAL)
    set(arg_REAL both)
  endif()
  set(TARGET ${target})
  set(MODEL_NAME ${arg_NAME})
  set(main ${CMAKE_CURRENT_BINARY_DIR}/${target}_main.cpp)
  configure_file(${BTDMP_CONTROLLER_MAIN_IN} ${main} @ONLY)
  add_executable(${target} ${main})
  btdmp_add_model(${target} NAME ${arg_NAME} MODEL ${arg_MODEL} REAL ${arg_REAL})
  target_link_libraries(${target} PRIVATE btdmp_linux_controller btdmp_warnings)
endfunction()
