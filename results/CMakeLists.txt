# Reading an annotation back: the summaries `status` shows, the label files `export` writes, the
# report's tables and pictures.
maskfarm_library(maskfarm_results
  results.cc
  label_export.cc
  training_frames.cc
  report.cc)
target_link_libraries(maskfarm_results
  PUBLIC maskfarm_db maskfarm_annotator
  PRIVATE maskfarm_core maskfarm_dataset maskfarm_sampler maskfarm_aggregator ${MASKFARM_OPENCV_LIBS} nlohmann_json::nlohmann_json)
target_include_directories(maskfarm_results PRIVATE ${OpenCV_INCLUDE_DIRS})
