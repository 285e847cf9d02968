# firmware: the jumptrack program. jt_app holds configuration, the per-sample pipeline,
# evaluation and the use cases (one function per subcommand, use_cases.hpp; tested in tests/app);
# the executable adds the command line, which only parses options, calls them and prints.
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)

add_library(jt_app STATIC
  src/config.cpp
  src/pipeline.cpp
  src/eval.cpp
  src/dataset_metrics.cpp
  src/segment_summary.cpp
  src/calibration_file.cpp
  src/live_calibration.cpp
  src/sample_source.cpp
  src/run_loop.cpp
  src/board_files.cpp
  src/json.cpp
  src/use_cases/filter.cpp
  src/use_cases/sim.cpp
  src/use_cases/import_export.cpp
  src/use_cases/eval.cpp
  src/use_cases/calibrate.cpp
  src/use_cases/allan.cpp
  src/use_cases/run.cpp
)
target_include_directories(jt_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
find_package(Threads REQUIRED)
target_link_libraries(jt_app PUBLIC jt_core jt_hal jt_recording jt_host_sim Threads::Threads PRIVATE tomlplusplus::tomlplusplus)
target_compile_definitions(jt_app PRIVATE JT_SOFTWARE_VERSION="${PROJECT_VERSION}")
jt_set_warnings(jt_app)

add_executable(jumptrack
  src/main.cpp
  src/cli/common.cpp
  src/cli/cmd_sim.cpp
  src/cli/cmd_filter.cpp
  src/cli/cmd_eval.cpp
  src/cli/cmd_export.cpp
  src/cli/cmd_segments.cpp
  src/cli/cmd_import.cpp
  src/cli/cmd_calibrate.cpp
  src/cli/cmd_allan.cpp
  src/cli/cmd_run.cpp
)
target_link_libraries(jumptrack PRIVATE jt_app jt_host_sim jt_recording CLI11::CLI11)
target_compile_definitions(jumptrack PRIVATE JT_SOFTWARE_VERSION="${PROJECT_VERSION}")
jt_set_warnings(jumptrack)
