# orbvo, the embedded SLAM: ORB-SLAM2's parts, each in the file named after the part it mirrors
# (orbvo/orbvo.h lists them). It reads sequences (dataset) and gives RunResults (core).
maskfarm_library(maskfarm_orbvo
  options.cc
  camera.cc
  orbslam2_extractor.cc
  orbslam2_keypoints.cc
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
  pose_optimization.cc
  pose_estimation.cc
  triangulation.cc
  initialization.cc
  local_bundle_adjustment.cc
  local_mapping.cc
  tracking.cc
  shared_prefixes.cc
  orbvo.cc)
target_link_libraries(maskfarm_orbvo
  PUBLIC maskfarm_core maskfarm_dataset Eigen3::Eigen ${MASKFARM_OPENCV_LIBS}
  PRIVATE TBB::tbb)
target_include_directories(maskfarm_orbvo PUBLIC ${OpenCV_INCLUDE_DIRS})

# Descriptor distances are popcounts (orbvo/hamming.h), the inner loop of every search. Debian's
# x86-64 baseline has no popcount instruction, so the compiler calls a library routine for each;
# the instruction is in every x86-64 CPU since 2008. Integer arithmetic only: runs give the same
# results with or without it. Turn off for a CPU without it (-DMASKFARM_POPCNT=OFF).
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  option(MASKFARM_POPCNT "Use the x86-64 popcnt instruction for descriptor distances" ON)
  if(MASKFARM_POPCNT)
    target_compile_options(maskfarm_orbvo PRIVATE -mpopcnt)
  endif()
endif()
