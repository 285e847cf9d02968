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
