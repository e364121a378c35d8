# The Linux target (docs/can.md, "The Linux controller"): a SocketCAN library, the controller
# daemon btdmp-controller (model from JSON), and btdmp_add_controller() for a daemon built around
# generated tables, which is what a user deploys.

# SocketCAN CAN_RAW: open, filters, error frames, frame conversion (also used by btdmp armsim).
add_library(btdmp_socketcan STATIC src/socketcan.cpp)
add_library(btdmp::socketcan ALIAS btdmp_socketcan)
target_include_directories(btdmp_socketcan PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(btdmp_socketcan PUBLIC btdmp::runtime PRIVATE btdmp_warnings)

# What tests/linux links (the test suite is registered from tests/CMakeLists.txt).
add_library(btdmp_linux_test_deps INTERFACE)
target_link_libraries(btdmp_linux_test_deps INTERFACE btdmp_socketcan)
