include(GoogleTest)

# Shared test helpers: #include "common/..." (every target under tests/).
include_directories(${PROJECT_SOURCE_DIR}/tests)

# Ground-truth data shared with the project (read-only); tests that need it skip when absent.
get_filename_component(DYMSLAM_SHARED_DATA "${PROJECT_SOURCE_DIR}/../shared/data" ABSOLUTE)

# dymslam_add_test(NAME SOURCES... LIBS lib...)
function(dymslam_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    DYMSLAM_SHARED_DATA="${DYMSLAM_SHARED_DATA}"
    DYMSLAM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    DYMSLAM_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endfunction()

foreach(m ${DYMSLAM_MODULES})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${m}/CMakeLists.txt)
    add_subdirectory(${m})
  endif()
endforeach()
add_subdirectory(fuzz)
