# The jumptrack command line: parses arguments, calls the firmware library, prints.
find_package(CLI11 REQUIRED)
add_executable(jumptrack
  main.cpp
  common.cpp
  cmd_sim.cpp
  cmd_filter.cpp
  cmd_eval.cpp
  cmd_export.cpp
  cmd_segments.cpp
  cmd_jumps.cpp
  cmd_import.cpp
  cmd_calibrate.cpp
  cmd_allan.cpp
  cmd_run.cpp
)
target_link_libraries(jumptrack PRIVATE jt_app jt_host_sim jt_recording CLI11::CLI11)
target_compile_definitions(jumptrack PRIVATE JT_SOFTWARE_VERSION="${PROJECT_VERSION}")
jt_set_warnings(jumptrack)
# The program stays at BUILD/firmware/jumptrack, where the docs and scripts look for it.
set_target_properties(jumptrack PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/firmware)
# A unity build in two halves (one per core): CLI11 2.1 is header-only and each unit that includes
# it compiles its validators and their std::function code again, about 5 s of the 7.5 s of each
# of these 12 units. Measured (docs/building.md#build-time): 95 s of CPU as 12 units, 22 s as 2.
# The files' anonymous namespaces share a unit: keep their names distinct (the same signature
# twice is a compile error, the same name with other parameters an overload). scripts/lint.sh
# checks each file on its own, with its unit's command.
set_target_properties(jumptrack PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 6)
