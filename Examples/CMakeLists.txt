# Example programs (built into build/bin/). Each subdirectory adds its own.
foreach(d offline eval live)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${d}/CMakeLists.txt)
    add_subdirectory(${d})
  endif()
endforeach()
