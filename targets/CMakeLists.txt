# Targets: host-sim glue now; linux/ SocketCAN daemon and cortex-m4/ firmware come with the CAN work.
add_executable(run_reference host-sim/run_reference.cpp)
target_link_libraries(run_reference PRIVATE btdmp_reference_model btdmp_warnings)
# The reference scene ends with the root's Success (run_reference exits 1 otherwise).
add_test(NAME "host-sim: the reference model's scripted scene ends in Success" COMMAND run_reference)
