# orbvo, the embedded SLAM: ORB-SLAM2's parts, each in the file named after the part it mirrors
# (orbvo/orbvo.h lists them). It reads sequences (dataset) and gives RunResults (core).
maskfarm_library(maskfarm_orbvo
  options.cc
  camera.cc
  frame_pool.cc
  stereo_matching.cc
  feature_cache.cc
  feature_selection.cc
  frame.cc
  map_point.cc
  keyframe.cc
  local_map.cc
  orb_matcher.cc
  pnp_ransac.cc
  pose_estimation.cc
  triangulation.cc
  initialization.cc
  local_mapping.cc
  tracking.cc
  orbvo.cc)
target_link_libraries(maskfarm_orbvo
  PUBLIC maskfarm_core maskfarm_dataset Eigen3::Eigen ${MASKFARM_OPENCV_LIBS}
  PRIVATE TBB::tbb)
target_include_directories(maskfarm_orbvo PUBLIC ${OpenCV_INCLUDE_DIRS})
