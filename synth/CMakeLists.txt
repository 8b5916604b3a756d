maskfarm_library(maskfarm_synth
  texture.cc
  scene.cc
  scenarios.cc
  renderer.cc
  sequence_writer.cc
  euroc_layout.cc)
target_link_libraries(maskfarm_synth
  PUBLIC maskfarm_core Eigen3::Eigen ${MASKFARM_OPENCV_LIBS}
  PRIVATE TBB::tbb nlohmann_json::nlohmann_json)
target_include_directories(maskfarm_synth PUBLIC ${OpenCV_INCLUDE_DIRS})
