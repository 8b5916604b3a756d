# orbslam2_server: ORB-SLAM2 as a maskfarm SLAM server. GPLv3 (COPYING), like the ORB-SLAM2 it
# links; a project of its own, never part of maskfarm's build:
#   cmake -S adapters/orbslam2 -B BUILD -DORB_SLAM2_ROOT=DEST && cmake --build BUILD
# DEST: the kit's build folder (../shared/orbslam2/build.sh DEST), or an ORB-SLAM2 checkout
# built with its build.sh (then Pangolin is found as installed, or with -DPangolin_DIR).
cmake_minimum_required(VERSION 3.16)
project(maskfarm_orbslam2_adapter CXX)

set(ORB_SLAM2_ROOT "$ENV{MASKFARM_ORBSLAM2}" CACHE PATH "the kit's build folder or an ORB-SLAM2 checkout")
if(EXISTS "${ORB_SLAM2_ROOT}/src/ORB_SLAM2/include/System.h")  # the kit's layout
  set(ORB_SLAM2_SOURCE "${ORB_SLAM2_ROOT}/src/ORB_SLAM2")
  list(APPEND CMAKE_PREFIX_PATH "${ORB_SLAM2_ROOT}/pangolin")
elseif(EXISTS "${ORB_SLAM2_ROOT}/include/System.h")  # a checkout
  set(ORB_SLAM2_SOURCE "${ORB_SLAM2_ROOT}")
else()
  message(FATAL_ERROR "ORB_SLAM2_ROOT='${ORB_SLAM2_ROOT}': neither the kit's build folder nor an ORB-SLAM2 checkout (no include/System.h)")
endif()
find_library(ORB_SLAM2_LIBRARY ORB_SLAM2 PATHS "${ORB_SLAM2_SOURCE}/lib" NO_DEFAULT_PATH REQUIRED)

find_package(OpenCV 4 REQUIRED COMPONENTS core imgcodecs)
find_package(Eigen3 3.1.0 REQUIRED)
find_package(Pangolin REQUIRED)

add_executable(orbslam2_server orbslam2_server.cc)
# As ORB-SLAM2 is built (its CMakeLists: C++14, -O3 -march=native): Eigen's fixed-size members
# must have the alignment the library was compiled with.
set_target_properties(orbslam2_server PROPERTIES CXX_STANDARD 14 CXX_STANDARD_REQUIRED ON)
target_compile_options(orbslam2_server PRIVATE -O3 -march=native -Wall -Wextra)
target_include_directories(orbslam2_server SYSTEM PRIVATE
  "${ORB_SLAM2_SOURCE}" "${ORB_SLAM2_SOURCE}/include" ${EIGEN3_INCLUDE_DIR} ${Pangolin_INCLUDE_DIRS})
target_link_libraries(orbslam2_server PRIVATE "${ORB_SLAM2_LIBRARY}" ${OpenCV_LIBS} ${Pangolin_LIBRARIES}
  "${ORB_SLAM2_SOURCE}/Thirdparty/DBoW2/lib/libDBoW2.so" "${ORB_SLAM2_SOURCE}/Thirdparty/g2o/lib/libg2o.so")
set_target_properties(orbslam2_server PROPERTIES BUILD_RPATH "${ORB_SLAM2_SOURCE}/lib")
