cmake_minimum_required(VERSION 3.16)
project(DymSLAM VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(DYMSLAM_BUILD_TESTS "Build the unit tests" ON)
option(DYMSLAM_TSAN "Build with ThreadSanitizer (for the queue/pipeline stress tests)" OFF)
option(DYMSLAM_NATIVE "Optimise for the build machine's CPU (-march=native)" OFF)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

add_compile_options(-Wall -Wextra -Wno-unused-parameter)
if(DYMSLAM_NATIVE)
  add_compile_options(-march=native)
endif()
if(DYMSLAM_TSAN)
  add_compile_options(-fsanitize=thread -g -O1)
  add_link_options(-fsanitize=thread)
endif()

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

find_package(Threads REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs features2d calib3d)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Ceres 2 REQUIRED)
# PCL only for the dense module (voxel filtering, outlier removal); keep it out of other modules.
find_package(PCL 1.10 REQUIRED COMPONENTS common filters)
find_path(READERWRITERQUEUE_INCLUDE_DIR readerwriterqueue/readerwriterqueue.h REQUIRED)

# Module libraries, each in src/<module>/ with its headers in include/dymslam/<module>/.
# The dependency graph between them is the architecture:
#   core <- io, trajectory, pipeline <- output, eval, tracking <- system <- capture, Examples
set(DYMSLAM_MODULES core io trajectory pipeline output eval tracking mapping segmentation dense system capture)
foreach(m ${DYMSLAM_MODULES})
  if(EXISTS ${PROJECT_SOURCE_DIR}/src/${m}/CMakeLists.txt)
    add_subdirectory(src/${m})
  endif()
endforeach()
add_subdirectory(Examples)

if(DYMSLAM_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
