find_package(benchmark REQUIRED)

# Runtime cost: the reference workload as a benchmark and as a driver for callgrind.
add_executable(bench_cycle bench_cycle.cpp)
target_link_libraries(bench_cycle PRIVATE btdmp_reference_model benchmark::benchmark btdmp_warnings)
add_executable(cycle_driver cycle_driver.cpp)
target_link_libraries(cycle_driver PRIVATE btdmp_reference_model btdmp_warnings)
