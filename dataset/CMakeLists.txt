maskfarm_library(maskfarm_dataset
  sequence.cc
  sequence_reader.cc
  tum_reader.cc
  kitti_reader.cc
  euroc_reader.cc
  stereo_rectification.cc
  semantic_masks.cc
  palette_png.cc
  sequence_check.cc
  frame_image.cc)
target_link_libraries(maskfarm_dataset
  PUBLIC maskfarm_core maskfarm_evaluation ${MASKFARM_OPENCV_LIBS}
  PRIVATE nlohmann_json::nlohmann_json TBB::tbb)
target_include_directories(maskfarm_dataset PUBLIC ${OpenCV_INCLUDE_DIRS})
