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

# Every module is a library with a small public header; includes are written
# "module/header.h" relative to the repository root.
function(maskfarm_library name)
  add_library(${name} ${ARGN})
  target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR})
endfunction()

add_subdirectory(sampler)
add_subdirectory(aggregator)
add_subdirectory(evaluation)
add_subdirectory(synth)
add_subdirectory(dataset)
add_subdirectory(slam_runner)
add_subdirectory(db)
add_subdirectory(annotator)

if(MASKFARM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(MASKFARM_BUILD_BENCH)
  add_subdirectory(bench)
endif()
