# Sources of the BT stage of the learner (issue 4): dataset D -> CART -> equations ->
# minimisation -> behaviour tree -> pruning; evaluation and model merging. The renderings
# (terminal, BT.CPP XML, DOT) live in codegen/ beside the XML importer.
set(BTDMP_LEARN_BT_SOURCES
  ${CMAKE_CURRENT_SOURCE_DIR}/src/bt_tree.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/dataset.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/cart.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/sop.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/minimize.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/cover.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/bt_eval.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/bt_build.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/bt_learn.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/model_bt.cpp
)
