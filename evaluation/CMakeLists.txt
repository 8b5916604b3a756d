maskfarm_library(maskfarm_evaluation
  trajectory_io.cc
  association.cc
  alignment.cc
  trajectory_evaluation.cc
  usm.cc
  trajectory_plot.cc)
target_link_libraries(maskfarm_evaluation PUBLIC maskfarm_core Eigen3::Eigen PRIVATE ${MASKFARM_OPENCV_LIBS})
target_include_directories(maskfarm_evaluation PRIVATE ${OpenCV_INCLUDE_DIRS})
