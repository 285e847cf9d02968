# firmware: the jumptrack program as a library (jt_app): configuration, the streaming pipeline,
# the run loop, board files, live calibration and the use cases (one function per subcommand,
# use_cases.hpp; tested in tests/app). cli/ adds the command line, which only parses options,
# calls them and prints.
find_package(tomlplusplus REQUIRED)

add_library(jt_app STATIC
  src/config.cpp
  src/pipeline.cpp
  src/calibration_file.cpp
  src/live_calibration.cpp
  src/sample_source.cpp
  src/run_loop.cpp
  src/board_files.cpp
  src/use_cases/filter.cpp
  src/use_cases/sim.cpp
  src/use_cases/import_export.cpp
  src/use_cases/eval.cpp
  src/use_cases/calibrate.cpp
  src/use_cases/allan.cpp
  src/use_cases/run.cpp
  src/use_cases/jumps.cpp
)
target_include_directories(jt_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
find_package(Threads REQUIRED)
target_link_libraries(jt_app PUBLIC jt_core jt_hal jt_recording jt_analysis jt_datasets jt_host_sim Threads::Threads
                       PRIVATE tomlplusplus::tomlplusplus)
target_compile_definitions(jt_app PRIVATE JT_SOFTWARE_VERSION="${PROJECT_VERSION}")
jt_set_warnings(jt_app)

add_subdirectory(cli)
