cmake_minimum_required(VERSION 3.18)
project(maskfarm VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(MASKFARM_BUILD_TESTS "Build the Catch2 test suite" ON)
option(MASKFARM_BUILD_BENCH "Build the benchmarks in bench/" ON)

add_compile_options(-Wall -Wextra -Wpedantic)

find_package(Boost 1.74 REQUIRED COMPONENTS program_options)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(TBB REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs features2d calib3d)
# What the libraries link. Not imgcodecs: only the plugin of core/image_file.h links it (that
# header says why).
set(MASKFARM_OPENCV_LIBS opencv_core opencv_imgproc opencv_features2d opencv_calib3d)

# Every module is a library with a small public header; includes are written
# "module/header.h" relative to the repository root.
function(maskfarm_library name)
  add_library(${name} ${ARGN})
  target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR})
endfunction()

add_subdirectory(core)
add_subdirectory(sampler)
add_subdirectory(aggregator)
add_subdirectory(evaluation)
add_subdirectory(synth)
add_subdirectory(dataset)
add_subdirectory(orbvo)
add_subdirectory(slam_runner)
add_subdirectory(db)
add_subdirectory(annotator)
add_subdirectory(results)
add_subdirectory(cli)

if(MASKFARM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(MASKFARM_BUILD_BENCH)
  add_subdirectory(bench)
endif()

# The module graph of the README's layout table: each library links only these project libraries
# (tests/layout_test.cc checks the same of the includes).
function(maskfarm_allow_links target)
  get_target_property(links ${target} LINK_LIBRARIES)
  foreach(link IN LISTS links)
    if(link MATCHES "^maskfarm_" AND NOT link IN_LIST ARGN)
      message(FATAL_ERROR "${target} links ${link}, which the layout does not allow")
    endif()
  endforeach()
endfunction()
maskfarm_allow_links(maskfarm_core)
maskfarm_allow_links(maskfarm_sampler maskfarm_core)
maskfarm_allow_links(maskfarm_aggregator maskfarm_core)
maskfarm_allow_links(maskfarm_db maskfarm_core)
maskfarm_allow_links(maskfarm_evaluation maskfarm_core)
maskfarm_allow_links(maskfarm_synth maskfarm_core)
maskfarm_allow_links(maskfarm_dataset maskfarm_core maskfarm_evaluation)
maskfarm_allow_links(maskfarm_orbvo maskfarm_core maskfarm_dataset)
maskfarm_allow_links(maskfarm_slam_runner maskfarm_core maskfarm_evaluation maskfarm_dataset maskfarm_orbvo)
maskfarm_allow_links(maskfarm_results maskfarm_core maskfarm_db maskfarm_dataset maskfarm_sampler
                     maskfarm_aggregator maskfarm_annotator)
maskfarm_allow_links(maskfarm_annotator maskfarm_core maskfarm_sampler maskfarm_aggregator maskfarm_db
                     maskfarm_evaluation maskfarm_dataset maskfarm_orbvo maskfarm_slam_runner)
