# btdmp_add_model(<target> NAME <name> MODEL <model.json>
#                 [REAL both|double|float] [TRACE <events>] [PERIOD_US <us>] [OUT_DIR <dir>])
#
# PERIOD_US (default 1000) is the control period the generated DMP start constants are for: give
# the period the target runs (e.g. 2000 on classic CAN at 500 Hz); another period still works but
# computes the constants at each DMP start (docs/codegen.md).
# Generates <name>_model.hpp / <name>_model.cpp from <model.json> with btdmp-codegen at build
# time and compiles them into <target>. The generated header is on <target>'s include path
# (PUBLIC), and <target> links btdmp::runtime (keyword signature: PUBLIC). The command depends on
# the model file and on the codegen tool, so changing either reruns it; the tool rewrites a file
# only when its text changed, so a rerun that gives the same tables recompiles nothing.
# docs/codegen.md describes the generated files.
#
# The tool is, in this order: the cache variable BTDMP_CODEGEN_EXECUTABLE (a host btdmp-codegen,
# e.g. for a cross build), the in-tree target `btdmp_codegen`, or the installed btdmp::codegen.
include_guard(GLOBAL)

function(btdmp_add_model target)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "NAME;MODEL;REAL;TRACE;PERIOD_US;OUT_DIR" "")
  if(arg_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "btdmp_add_model: unexpected arguments: ${arg_UNPARSED_ARGUMENTS}")
  endif()
  if(NOT TARGET ${target})
    message(FATAL_ERROR "btdmp_add_model: '${target}' is not a target")
  endif()
  if(NOT arg_NAME OR NOT arg_NAME MATCHES "^[A-Za-z][A-Za-z0-9_]*$" OR arg_NAME MATCHES "__|_$")
    message(FATAL_ERROR "btdmp_add_model: NAME '${arg_NAME}' must match [A-Za-z][A-Za-z0-9_]* "
                        "without '__' or a trailing '_'")
  endif()
  if(NOT arg_MODEL)
    message(FATAL_ERROR "btdmp_add_model: MODEL <model.json> is required")
  endif()
  if(NOT arg_REAL)
    set(arg_REAL both)
  endif()
  if(NOT arg_REAL MATCHES "^(both|double|float)$")
    message(FATAL_ERROR "btdmp_add_model: REAL must be both, double or float, not '${arg_REAL}'")
  endif()
  set(tool_args "")
  if(DEFINED arg_TRACE)
    set(tool_args --trace ${arg_TRACE})
  endif()
  if(DEFINED arg_PERIOD_US)
    list(APPEND tool_args --period-us ${arg_PERIOD_US})
  endif()
  if(NOT arg_OUT_DIR)
    set(arg_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR}/btdmp_models/${arg_NAME})
  endif()
  get_filename_component(model ${arg_MODEL} ABSOLUTE BASE_DIR ${CMAKE_CURRENT_SOURCE_DIR})

  if(BTDMP_CODEGEN_EXECUTABLE)
    set(tool ${BTDMP_CODEGEN_EXECUTABLE})
  elseif(TARGET btdmp_codegen)
    set(tool btdmp_codegen)
  elseif(TARGET btdmp::codegen)
    set(tool btdmp::codegen)
  else()
    message(FATAL_ERROR "btdmp_add_model: no btdmp-codegen tool (build it in-tree, "
                        "find_package(btdmp), or set BTDMP_CODEGEN_EXECUTABLE)")
  endif()

  set(header ${arg_OUT_DIR}/${arg_NAME}_model.hpp)
  set(source ${arg_OUT_DIR}/${arg_NAME}_model.cpp)
  # The stamp records that the command ran; the tables are byproducts the tool may leave as they
  # were (same text), so a rerun recompiles nothing and the next build does not rerun it.
  set(stamp ${arg_OUT_DIR}/${arg_NAME}_model.stamp)
  add_custom_command(
    OUTPUT ${stamp}
    BYPRODUCTS ${header} ${source}
    COMMAND ${tool} ${model} --name ${arg_NAME} --out-dir ${arg_OUT_DIR}
            --real ${arg_REAL} ${tool_args} --quiet
    COMMAND ${CMAKE_COMMAND} -E touch ${stamp}
    DEPENDS ${model} ${tool}
    COMMENT "btdmp-codegen: ${arg_NAME}_model.{hpp,cpp} from ${arg_MODEL}"
    VERBATIM)
  target_sources(${target} PRIVATE ${source} ${header} ${stamp})
  target_include_directories(${target} PUBLIC $<BUILD_INTERFACE:${arg_OUT_DIR}>)
  target_link_libraries(${target} PUBLIC btdmp::runtime)
endfunction()
