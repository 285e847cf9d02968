# One CppUTest binary per library; see cmake/JumptrackTesting.cmake.
# Every TEST_GROUP of tests/**/*.cpp is in the GROUPS / LONG_GROUPS of its binary (a group not
# listed would never run). A plain script: runs on the build machine in cross builds too.
add_test(NAME jt_check_groups
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_groups.sh ${CMAKE_SOURCE_DIR})
set_tests_properties(jt_check_groups PROPERTIES LABELS "unit;lint")
add_subdirectory(core)
add_subdirectory(hal)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/host_sim/CMakeLists.txt)
  add_subdirectory(host_sim)
endif()
if(JT_BUILD_TOOLS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/recording/CMakeLists.txt)
  add_subdirectory(recording)
endif()
if(JT_BUILD_TOOLS)
  add_subdirectory(app)
  if(NOT CMAKE_CROSSCOMPILING)
    add_subdirectory(cli)
    add_subdirectory(install)   # cmake --install + a find_package(jumptrack) consumer
  endif()
endif()
