# Sources of the BT stage of the learner (issue 4): dataset D -> CART -> equations ->
# minimisation -> behaviour tree -> pruning; evaluation, export and model merging.
# tinyxml2 writes the BehaviorTree.CPP XML (bt_export.cpp).
find_package(tinyxml2 REQUIRED)
set(BTDMP_LEARN_BT_SOURCES
  ${CMAKE_CURRENT_SOURCE_DIR}/src/bt_tree.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/dataset.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/cart.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/sop.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/minimize.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/bt_eval.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/bt_build.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/bt_learn.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/bt_export.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/model_bt.cpp
)
