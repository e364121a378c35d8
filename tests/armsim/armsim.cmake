# tests/armsim: btdmp armsim over the loopback, the candump reader, can-check and replay
# (docs/can.md), and the three commands end to end on a log the CLI records.
find_package(Threads REQUIRED)
btdmp_add_test_suite(armsim_tests armsim btdmp_armsim Threads::Threads)
target_compile_definitions(armsim_tests PRIVATE BTDMP_DEMOS_DIR="${PROJECT_SOURCE_DIR}/tools/demos")
add_test(NAME "armsim: btdmp armsim --loopback --log, then can-check and replay on the log"
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/armsim/cli-test.sh $<TARGET_FILE:btdmp>
                 ${PROJECT_SOURCE_DIR}/tools/demos)
