# The Linux target (docs/can.md, "The Linux controller"): a SocketCAN library, the controller
# daemon btdmp-controller (model from JSON), and btdmp_add_controller() for a daemon built around
# generated tables, which is what a user deploys.

# A project that vendors btdmp (add_subdirectory) builds these only when it uses them.
if(NOT PROJECT_IS_TOP_LEVEL)
  set_property(DIRECTORY PROPERTY EXCLUDE_FROM_ALL ON)
endif()

# SocketCAN CAN_RAW: open, filters, error frames, frame conversion (also used by btdmp armsim).
add_library(btdmp_socketcan STATIC src/socketcan.cpp)
add_library(btdmp::socketcan ALIAS btdmp_socketcan)
target_include_directories(btdmp_socketcan PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(btdmp_socketcan PUBLIC btdmp::runtime PRIVATE btdmp_warnings)

# The daemon without its model: options, the loop's decisions (session), the OS loop (daemon).
add_library(btdmp_linux_controller STATIC src/options.cpp src/session.cpp src/daemon.cpp)
target_link_libraries(btdmp_linux_controller PUBLIC btdmp_socketcan PRIVATE btdmp_warnings)

# What tests/linux links (the suite is registered from tests/CMakeLists.txt): the session tests
# run the hand-written reference model behind a scripted bus.
add_library(btdmp_linux_test_deps INTERFACE)
target_link_libraries(btdmp_linux_test_deps INTERFACE btdmp_linux_controller btdmp_reference_model)

include(BtdmpController.cmake)  # btdmp_add_controller()

if(BTDMP_BUILD_TOOLS)
  # btdmp-controller: the model from model.json, through the host path btdmp sim uses.
  add_library(btdmp_linux_json_model STATIC src/json_model.cpp)
  target_link_libraries(btdmp_linux_json_model PUBLIC btdmp_linux_controller
                        PRIVATE btdmp::gen btdmp::learn btdmp_warnings)
  # (Target name = file name: tests/canvm looks for the target btdmp-controller.)
  add_executable(btdmp-controller src/main.cpp)
  target_link_libraries(btdmp-controller PRIVATE btdmp_linux_json_model btdmp_warnings)
  target_link_libraries(btdmp_linux_test_deps INTERFACE btdmp_linux_json_model)
  target_compile_definitions(btdmp_linux_test_deps INTERFACE
    BTDMP_LINUX_REACH_MODEL="${PROJECT_SOURCE_DIR}/tests/package/consumer/model.json")
  if(BTDMP_BUILD_TESTS)
    # The program's argument errors: exactly one line naming the problem, then exit code 2 (1
    # when the interface cannot be opened: this host has no AF_CAN, a CAN host no such device).
    function(btdmp_add_controller_error_test program what code message)
      add_test(NAME "linux: ${program} rejects ${what}"
               COMMAND sh -c "\"$0\" \"$@\" 2>&1; echo \"exit $?\"" $<TARGET_FILE:${program}> ${ARGN})
      set_tests_properties("linux: ${program} rejects ${what}" PROPERTIES PASS_REGULAR_EXPRESSION
                           "^btdmp-controller: error: ${message}[^\n]*\nexit ${code}\n$")
    endfunction()
    set(reach ${PROJECT_SOURCE_DIR}/tests/package/consumer/model.json)
    btdmp_add_controller_error_test(btdmp-controller "a missing model" 2
                                    "model missing.json: cannot open file" --can vcan0 --model missing.json)
    btdmp_add_controller_error_test(btdmp-controller "a missing model, without --can" 2
                                    "model missing.json: cannot open file" --model missing.json)
    btdmp_add_controller_error_test(btdmp-controller "no --model" 2 "--model MODEL.json is required"
                                    --can vcan0)
    btdmp_add_controller_error_test(btdmp-controller "no --can" 2 "--can IFACE is required"
                                    --model ${reach})
    btdmp_add_controller_error_test(btdmp-controller "an unknown --bus" 2 "unknown --bus 'xl'"
                                    --can vcan0 --model ${reach} --bus xl)
    btdmp_add_controller_error_test(btdmp-controller "an unknown option" 2 "unknown option '--fast'"
                                    --can vcan0 --model ${reach} --fast)
    btdmp_add_controller_error_test(btdmp-controller "a node id out of range" 2 "bad --node '64'"
                                    --can vcan0 --model ${reach} --node 64)
    btdmp_add_controller_error_test(btdmp-controller "an interface it cannot open" 1 "nosuchcan0: "
                                    --can nosuchcan0 --model ${reach})
  endif()

  # The deployed form, built in the tree: the combined policy of tools/demos (O1, O2 and O3
  # learned and merged, as tools/demo does) linked into btdmp-controller-combined. Deferred to the
  # end of the top-level directory: btdmp_add_model needs the btdmp_codegen target, which
  # codegen/ defines after targets/ (so the targets below live in the top-level directory).
  # (EVAL: a deferred call's arguments would be expanded only when it runs, in that directory.)
  cmake_language(EVAL CODE "cmake_language(DEFER DIRECTORY [[${PROJECT_SOURCE_DIR}]] CALL \
                 btdmp_linux_demo_controller [[${CMAKE_CURRENT_BINARY_DIR}]])")
endif()

function(btdmp_linux_demo_controller bin_dir)
  set(demo_dir ${bin_dir}/demo_models)
  set(demo_models "")
  foreach(op O1 O2 O3)
    add_custom_command(
      OUTPUT ${demo_dir}/${op}.json
      COMMAND ${CMAKE_COMMAND} -E make_directory ${demo_dir}
      COMMAND btdmp learn ${PROJECT_SOURCE_DIR}/tools/demos/${op}.csv --out ${demo_dir}/${op}.json
      DEPENDS btdmp ${PROJECT_SOURCE_DIR}/tools/demos/${op}.csv
      COMMENT "Learning ${op} from tools/demos/${op}.csv"
      VERBATIM)
    list(APPEND demo_models ${demo_dir}/${op}.json)
  endforeach()
  add_custom_command(
    OUTPUT ${demo_dir}/combined.json
    COMMAND btdmp merge ${demo_models} --out ${demo_dir}/combined.json
    DEPENDS btdmp ${demo_models}
    COMMENT "Merging O1, O2, O3 into the combined policy"
    VERBATIM)
  btdmp_add_controller(btdmp-controller-combined MODEL ${demo_dir}/combined.json NAME combined)
  set_target_properties(btdmp-controller-combined PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${bin_dir})
  if(BTDMP_BUILD_TESTS)
    btdmp_add_controller_error_test(btdmp-controller-combined "--model" 2
                                    "--model: this controller has its model built in"
                                    --can vcan0 --model x.json)
    btdmp_add_controller_error_test(btdmp-controller-combined "no --can" 2 "--can IFACE is required")
    btdmp_add_controller_error_test(btdmp-controller-combined "an interface it cannot open" 1
                                    "nosuchcan0: " --can nosuchcan0)
  endif()
endfunction()
