# Targets: host-sim glue now; linux/ SocketCAN daemon and cortex-m4/ firmware come with the CAN work.
add_executable(run_reference host-sim/run_reference.cpp)
target_link_libraries(run_reference PRIVATE btdmp_reference_model btdmp_warnings)
