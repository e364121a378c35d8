# Code generation (btdmp::gen): model.json -> C++ tables, BT.CPP XML and DOT. Issue: codegen.
find_package(tinyxml2 REQUIRED)
add_library(btdmp_gen STATIC
  src/flatten.cpp
  src/write_tables.cpp
  src/bt_import.cpp
)
add_library(btdmp::gen ALIAS btdmp_gen)
target_include_directories(btdmp_gen PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(btdmp_gen PUBLIC btdmp::learn PRIVATE tinyxml2::tinyxml2 btdmp_warnings)
