# One CppUTest binary per library, registered with plain add_test so that
# CMAKE_CROSSCOMPILING_EMULATOR (qemu-aarch64) is honoured; CppUTest's own
# discovery helper runs binaries without the emulator.
#
# jt_add_cpputest(NAME <name> SOURCES <files...> LIBS <targets...>
#                 [LONG_GROUPS <group...>] [NOT_EMULATED_GROUPS <group...>])
# Each CppUTest TEST_GROUP is one CTest test (-sg <group>), so failures are
# reported per group. Groups listed in LONG_GROUPS get the CTest label "long"
# (the sanitizer and qemu passes run `ctest -LE long`). NOT_EMULATED_GROUPS are
# unit groups labelled "not_emulated" too: double-precision host code (the
# simulator's kinematics, the seed comparison) that runs 35-40x slower under
# qemu and whose arithmetic the host and sanitizer passes already check; the
# aarch64 pass skips them (docs/building.md#running-the-tests-under-qemu).
function(jt_add_cpputest)
  cmake_parse_arguments(T "" "NAME" "SOURCES;LIBS;GROUPS;LONG_GROUPS;NOT_EMULATED_GROUPS" ${ARGN})
  # find_library rather than pkg-config: it follows CMAKE_LIBRARY_ARCHITECTURE
  # in the cross toolchain files and finds the arm64 copy from multiarch.
  find_library(JT_CPPUTEST_LIB CppUTest REQUIRED)
  find_path(JT_CPPUTEST_INCLUDE CppUTest/TestHarness.h REQUIRED)
  add_executable(${T_NAME} ${CMAKE_SOURCE_DIR}/tests/support/cpputest_main.cpp
    ${CMAKE_SOURCE_DIR}/tests/support/shared_data.cpp ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE ${T_LIBS} ${JT_CPPUTEST_LIB})
  target_include_directories(${T_NAME} SYSTEM PRIVATE ${JT_CPPUTEST_INCLUDE})
  target_include_directories(${T_NAME} PRIVATE ${CMAKE_SOURCE_DIR}/tests/support)
  # Note: CppUTest's TestHarness.h defines `new` as a macro (leak detection): include it
  # after every standard and project header in a test file.
  target_compile_definitions(${T_NAME} PRIVATE
    JT_SHARED_DATA_DIR="${CMAKE_SOURCE_DIR}/../shared/data")
  jt_set_warnings(${T_NAME})
  jt_test_sanitizers(${T_NAME})
  # One ctest test per group, with the labels of its list.
  foreach(list_labels IN ITEMS "GROUPS|unit" "NOT_EMULATED_GROUPS|unit;not_emulated" "LONG_GROUPS|long")
    string(REPLACE "|" ";" pair "${list_labels}")
    list(POP_FRONT pair list_name)
    foreach(group IN LISTS T_${list_name})
      add_test(NAME ${T_NAME}.${group} COMMAND ${T_NAME} -sg ${group} -v)
      set_tests_properties(${T_NAME}.${group} PROPERTIES LABELS "${pair};${T_NAME}" SKIP_RETURN_CODE 77)
    endforeach()
  endforeach()
endfunction()
