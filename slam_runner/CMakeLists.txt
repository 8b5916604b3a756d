# The SLAM backends the farm runs: the embedded orbvo, and external SLAMs as commands, servers and
# guarded processes over masked views of the sequence.
maskfarm_library(maskfarm_slam_runner
  slam_backend.cc
  orbvo_backend.cc
  masked_view.cc
  guarded_process.cc
  command_backend.cc
  server_backend.cc)
target_link_libraries(maskfarm_slam_runner
  PUBLIC maskfarm_core maskfarm_dataset maskfarm_evaluation maskfarm_orbvo Eigen3::Eigen ${MASKFARM_OPENCV_LIBS}
  PRIVATE nlohmann_json::nlohmann_json)
target_include_directories(maskfarm_slam_runner PUBLIC ${OpenCV_INCLUDE_DIRS})
