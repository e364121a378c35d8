# The simulator (btdmp::sim): the runtime controller, linked in-process, driving the ODE plant.
add_library(btdmp_sim STATIC src/sim.cpp)
add_library(btdmp::sim ALIAS btdmp_sim)
target_include_directories(btdmp_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(btdmp_sim PUBLIC btdmp_plant btdmp::gen btdmp::learn btdmp::runtime
                      PRIVATE btdmp_warnings)
