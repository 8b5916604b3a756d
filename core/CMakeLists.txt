# The vocabulary every module shares (the temporal mask, run statuses) and a few helpers that
# would otherwise be written once per module. It links no other project library.
maskfarm_library(maskfarm_core
  temporal_mask.cc
  statistics.cc
  atomic_file.cc
  content_hash.cc
  usable_cpus.cc
  image_file.cc)
target_link_libraries(maskfarm_core PUBLIC opencv_core Eigen3::Eigen PRIVATE nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS})
target_include_directories(maskfarm_core PUBLIC ${OpenCV_INCLUDE_DIRS})

# OpenCV's image codecs, loaded by core/image_file.cc on first use (its header says why).
add_library(maskfarm_imgcodecs MODULE image_codecs_plugin.cc)
target_link_libraries(maskfarm_imgcodecs PRIVATE opencv_core opencv_imgcodecs)
target_include_directories(maskfarm_imgcodecs PRIVATE ${OpenCV_INCLUDE_DIRS})
set_target_properties(maskfarm_imgcodecs PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}
                                                    CXX_VISIBILITY_PRESET hidden)
add_dependencies(maskfarm_core maskfarm_imgcodecs)
