# cmake --install of this build into a temporary prefix, then a find_package(jumptrack)
# consumer built and run against it (native only: tests/CMakeLists.txt adds this directory
# only when not cross-compiling).
add_test(NAME jumptrack_install
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh ${CMAKE_BINARY_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/consumer
          ${CMAKE_COMMAND} ${CMAKE_CXX_COMPILER} $<TARGET_FILE:jumptrack> "${CMAKE_CROSSCOMPILING}")
set_tests_properties(jumptrack_install PROPERTIES LABELS "long;install" SKIP_RETURN_CODE 77 TIMEOUT 300)
