# The btdmp command-line tool: main.cpp registers the subcommands that each cmd_*.cpp defines.
add_subdirectory(plant)
add_subdirectory(sim)
add_subdirectory(experiments)
add_subdirectory(armsim)
file(GLOB cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/btdmp/*.cpp)
add_executable(btdmp ${cli_sources})
target_link_libraries(btdmp PRIVATE btdmp::learn btdmp::extras btdmp::gen btdmp_plant btdmp_sim btdmp::experiments btdmp::armsim CLI11::CLI11 btdmp_warnings)
