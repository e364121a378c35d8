# Sources of the DMP stage of the learner (issue 3): demos, DTW, fitting, grid search,
# segmentation, model.json. (Synthetic demos, the LASA benchmark and SVG plots: offline/extras.)
set(BTDMP_LEARN_DMP_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/src/demo.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/resample.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/dtw.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/dmp_fit.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/grid.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/smooth.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/learn.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/model.cpp
)
# The DTW kernel's point costs vectorise only when sqrt need not set errno (inputs are >= 0).
set_source_files_properties(${CMAKE_CURRENT_LIST_DIR}/src/dtw.cpp PROPERTIES COMPILE_OPTIONS -fno-math-errno)
