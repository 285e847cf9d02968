# One CppUTest binary per library; see cmake/JumptrackTesting.cmake.
add_subdirectory(core)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/host_sim/CMakeLists.txt)
  add_subdirectory(host_sim)
endif()
if(JT_BUILD_TOOLS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/recording/CMakeLists.txt)
  add_subdirectory(recording)
endif()
