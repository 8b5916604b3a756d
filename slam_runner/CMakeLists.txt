maskfarm_library(maskfarm_slam_runner
  feature_cache.cc
  feature_selection.cc
  pnp_ransac.cc
  orbvo_map.cc
  orbvo.cc
  slam_backend.cc
  masked_view.cc
  guarded_process.cc
  command_backend.cc
  server_backend.cc)
target_link_libraries(maskfarm_slam_runner
  PUBLIC maskfarm_core maskfarm_dataset maskfarm_evaluation Eigen3::Eigen ${MASKFARM_OPENCV_LIBS}
  PRIVATE TBB::tbb nlohmann_json::nlohmann_json)
target_include_directories(maskfarm_slam_runner PUBLIC ${OpenCV_INCLUDE_DIRS})
