# firmware: the jumptrack program. jt_app holds configuration, the streaming pipeline, the run
# loop, board files and live calibration (tested in tests/app); cli/ adds the command line.
find_package(tomlplusplus REQUIRED)

add_library(jt_app STATIC
  src/config.cpp
  src/pipeline.cpp
  src/calibration_file.cpp
  src/live_calibration.cpp
  src/sample_source.cpp
  src/run_loop.cpp
  src/board_files.cpp
)
target_include_directories(jt_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
find_package(Threads REQUIRED)
target_link_libraries(jt_app PUBLIC jt_core jt_hal jt_recording jt_analysis jt_datasets jt_host_sim Threads::Threads
                       PRIVATE tomlplusplus::tomlplusplus)
jt_set_warnings(jt_app)

add_subdirectory(cli)
