# btdmp armsim, can-check and replay (docs/can.md): the arm's end of the CAN protocol over the
# ODE plant, the transports it runs on, the candump log reader and the checks on a log.
add_library(btdmp_armsim STATIC
  src/arm.cpp
  src/loopback.cpp
  src/candump.cpp
  src/transports.cpp
  src/check.cpp
  src/replay.cpp
)
add_library(btdmp::armsim ALIAS btdmp_armsim)
target_include_directories(btdmp_armsim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                           ${PROJECT_SOURCE_DIR}/targets/can)
target_link_libraries(btdmp_armsim PUBLIC btdmp_sim btdmp::runtime PRIVATE btdmp::socketcan btdmp_warnings)

# The DBC, embedded (can-check works where the source tree is not, e.g. in the CAN VM).
set(dbc_file ${PROJECT_SOURCE_DIR}/targets/can/btdmp.dbc)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${dbc_file})
file(READ ${dbc_file} BTDMP_DBC_TEXT)
configure_file(src/dbc_text.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/btdmp/armsim/dbc_text.hpp
               @ONLY)
target_include_directories(btdmp_armsim PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
