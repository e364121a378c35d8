# btdmp armsim, can-check and replay (docs/can.md): the arm's end of the CAN protocol over the
# ODE plant, the transports it runs on, the candump log reader and the checks on a log.
add_library(btdmp_armsim STATIC
  src/arm.cpp
  src/loopback.cpp
  src/candump.cpp
  src/transports.cpp
)
add_library(btdmp::armsim ALIAS btdmp_armsim)
target_include_directories(btdmp_armsim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                           ${PROJECT_SOURCE_DIR}/targets/can)
target_link_libraries(btdmp_armsim PUBLIC btdmp_sim btdmp::runtime PRIVATE btdmp::socketcan btdmp_warnings)
